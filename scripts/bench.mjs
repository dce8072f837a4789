// `npm run bench [-- --seconds 12 --json FILE --models geometry,all|geometry|all|none]`: run a generated performance (the astronaut's test1 take) through the live
// page (fake webcam) in headless Chromium and print per-stage median / p95 ms per frame, frames per
// second, and the full pipeline's throughput relative to the landmarker alone, measured in the same
// run (phases alternate A/B/A/B so drift affects both). Also page-ready time after the first load.
//
// Recognition: a custom-expression model trained from her training take (scripts/lib/benchModel.mjs,
// cached under .cache/bench/models/) is activated for extra full-pipeline phases — one with the eval's
// geometric blocks (eq5+mesh+blendshapes), one with every block (+ hog + lbp) — interleaved with the
// others round by round. For each it reports the worker's per-frame featuresMs, classifyMs (ensemble +
// HMM) and their sum (median / p95), and full+recognition throughput against landmarker-only from the
// same run, checked against the issue's bar: ≤ 2 ms median, ≥ 0.9 × landmarker-only.
// `--models geometry,all` (default) | `geometry` | `all` | `none`.
// `--face-model`: the semantic face instead (landmark model + decoder ms, throughput with it shown).
// `--retarget [--character pip]`: perceptual retargeting instead (retrieval + shared network ms, throughput).
import fs from 'node:fs';
import path from 'node:path';
import { fakeCameraFlags, launchChromium, ensureChromium } from './lib/chromium.mjs';
import { ROOT, run, setupApp } from './lib/setup.mjs';
import { startAppServer } from './lib/appServer.mjs';
import { BENCH_MODELS, ensureBenchModels } from './lib/benchModel.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const phaseSeconds = Number(opt('--seconds', '12'));
const jsonOut = opt('--json', null);
const modelKinds = String(opt('--models', 'geometry,all')).split(',').filter((k) => k && k !== 'none');
if (!(phaseSeconds > 0)) {
  console.error('--seconds must be a positive number');
  process.exit(2);
}
if (modelKinds.some((k) => !BENCH_MODELS[k])) {
  console.error(`--models: choose from ${Object.keys(BENCH_MODELS).join(', ')} (comma-separated) or none`);
  process.exit(2);
}
/** The issue's bar for recognition in the browser. */
const BAR = { recognitionMedianMs: 2, throughputRatio: 0.9 };

// `--face-model`: the semantic face's own benchmark (scripts/lib/benchFace.mjs) instead of this one.
if (args.includes('--face-model')) {
  const { benchFaceModel } = await import('./lib/benchFace.mjs');
  await benchFaceModel({ phaseSeconds, jsonOut });
  process.exit(0);
}
// `--retarget`: seed 001's perceptual retargeting (scripts/lib/benchRetarget.mjs).
if (args.includes('--retarget')) {
  const { benchRetarget } = await import('./lib/benchRetarget.mjs');
  await benchRetarget({ phaseSeconds, jsonOut, character: opt('--character', 'pip') });
  process.exit(0);
}
setupApp({ profile: 'test' });
ensureChromium();
run('node', ['scripts/fixture.mjs']);
// The astronaut's first test take plays on the fake camera; the models train on her training take.
const performerDir = path.join(ROOT, '.cache', 'fixtures', 'performers', 'astronaut');
const clip = path.join(performerDir, 'test1.y4m');
const benchModels = await ensureBenchModels(performerDir, modelKinds);

const server = await startAppServer();
const browser = await launchChromium(fakeCameraFlags(clip), { viewport: { width: 1280, height: 900 } });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// The page fetches a model from here (no 50 MB argument through the DevTools protocol).
const MODEL_URL = (kind) => `/__bench/model/${kind}.json`;
let activeModel = null;

async function setModel(page, kind) {
  if (kind === activeModel) return { ok: true, message: 'already active', labels: [] };
  const reply = await page.evaluate(
    async (url) => window.mimic.setExpressionModel(url === null ? null : await (await fetch(url)).json()),
    kind === null ? null : MODEL_URL(kind),
  );
  if (reply.ok) activeModel = kind;
  return reply;
}

async function phase(page, mode, model = null, canonical = 'on') {
  const reply = await setModel(page, model);
  if (!reply.ok) throw new Error(`the ${model ?? 'null'} model was refused: ${reply.message}`);
  // 'off': the same full pipeline without the canonical network, to isolate its cost.
  await page.evaluate((c) => window.mimic.setCanonicalModel?.(c === 'off' ? 'off' : 'face-expression'), canonical);
  await page.evaluate((m) => window.mimic.setPipelineMode(m), mode);
  await sleep(1500); // let the mode switch settle
  await page.evaluate(() => window.mimic.resetStats());
  await sleep(phaseSeconds * 1000);
  return page.evaluate(() => ({ ...window.mimic.stats(), recognition: window.mimic.recognitionStats() }));
}

try {
  const page = browser.pages()[0] ?? (await browser.newPage());
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  for (const m of benchModels.filter((x) => !x.error)) {
    await page.route(`**${MODEL_URL(m.kind)}`, (route) => route.fulfill({ path: m.file, contentType: 'application/json' }));
  }
  await page.goto(`${server.url}/`);
  await page.getByTestId('start-camera').click();
  await page.waitForFunction(() => window.mimic?.firstFaceMs() != null, null, { timeout: 60000 });
  const coldReadyMs = await page.evaluate(() => window.mimic.firstFaceMs());
  // Second load: the camera reopens by itself (remembered), models come from the HTTP cache.
  await page.reload();
  await page.waitForFunction(() => window.mimic?.firstFaceMs() != null, null, { timeout: 60000 });
  const warmReadyMs = await page.evaluate(() => window.mimic.firstFaceMs());
  await sleep(2000);

  const phases = [];
  // A model the browser refuses (e.g. a newer model format than the app reads) is reported, not run.
  const refused = {};
  for (const m of benchModels.filter((x) => x.error)) refused[m.kind] = `no model: ${m.error}`;
  for (const m of benchModels.filter((x) => !x.error)) {
    const reply = await setModel(page, m.kind);
    if (!reply.ok) refused[m.kind] = `the page refused the model: ${reply.message}`;
  }
  await setModel(page, null);
  const runModels = benchModels.filter((m) => !refused[m.kind]);
  // Two rounds; each round: landmarker only, full, full without the canonical network, then full
  // with each model active.
  const plan = [['landmarksOnly', null], ['full', null], ['full', null, 'off'], ...runModels.map((m) => ['full', m.kind])];
  for (let round = 0; round < 2; round++) {
    for (const [mode, model, canonical = 'on'] of plan) phases.push({ mode, model, canonical, ...(await phase(page, mode, model, canonical)) });
  }
  await setModel(page, null);
  await page.evaluate(() => window.mimic.setCanonicalModel?.('face-expression'));
  const plain = (x) => x.model === null && x.canonical === 'on';
  const mean = (v) => v.reduce((a, b) => a + b, 0) / v.length;
  const fpsOf = (mode, model = null, canonical = 'on') => mean(phases.filter((x) => x.mode === mode && x.model === model && x.canonical === canonical).map((x) => x.fps));
  const landmarkerFps = fpsOf('landmarksOnly');
  const fullFps = fpsOf('full');
  // Throughput is capped by the camera's frame rate; capacity says how fast the worker could go.
  const capacityOf = (mode, model = null, canonical = 'on') => {
    const p = phases.filter((x) => x.mode === mode && x.model === model && x.canonical === canonical).map((x) => x.stages.find((st) => st.stage === 'worker')?.medianMs).filter(Number.isFinite);
    return p.length ? 1000 / (p.reduce((a, b) => a + b, 0) / p.length) : NaN;
  };
  // Stage stats: pool the two full phases (median of medians is close enough for a report; p95 max).
  const stages = {};
  for (const p of phases.filter((x) => x.mode === 'full' && plain(x))) {
    for (const s of p.stages) {
      const cur = stages[s.stage] ?? { stage: s.stage, medianMs: [], p95Ms: [], count: 0 };
      cur.medianMs.push(s.medianMs);
      cur.p95Ms.push(s.p95Ms);
      cur.count += s.count;
      stages[s.stage] = cur;
    }
  }
  const landmarksOnlyStages = Object.fromEntries(phases.filter((x) => x.mode === 'landmarksOnly' && plain(x)).flatMap((p) => p.stages.map((s) => [s.stage, s])));
  const table = Object.values(stages).map((s) => ({
    stage: s.stage,
    frames: s.count,
    medianMs: s.medianMs.reduce((a, b) => a + b, 0) / s.medianMs.length,
    p95Ms: Math.max(...s.p95Ms),
  }));
  // Recognition per model: pool its phases as above (mean of medians, max of p95s).
  const pooled = (list, stage) => {
    const s = list.map((r) => r.find((x) => x.stage === stage)).filter((x) => x && x.count > 0);
    return s.length ? { medianMs: mean(s.map((x) => x.medianMs)), p95Ms: Math.max(...s.map((x) => x.p95Ms)), frames: s.reduce((a, x) => a + x.count, 0) } : null;
  };
  const recognitionModels = benchModels.map((m) => {
    const doc = m.error ? {} : JSON.parse(fs.readFileSync(m.file, 'utf8'));
    const about = {
      model: m.kind,
      featureSchema: doc.featureSchema,
      featureCount: doc.featureCount,
      labels: doc.labels ?? [],
      svms: Object.values(doc.ensembles ?? {}).reduce((a, e) => a + (e.svms?.length ?? 0), 0),
      ...(doc.inputTransform
        ? { inputTransform: { selected: doc.inputTransform.selectedIndices?.length ?? null, components: doc.inputTransform.projection?.components?.length ?? null } }
        : {}),
      modelBytes: m.error ? 0 : fs.statSync(m.file).size,
      modelFile: path.relative(ROOT, m.file),
    };
    if (refused[m.kind]) return { ...about, refused: refused[m.kind], meetsMedianBar: false, meetsThroughputBar: false };
    const ps = phases.filter((x) => x.model === m.kind);
    const fps = fpsOf('full', m.kind);
    const total = pooled(ps.map((p) => p.recognition.stages), 'recognition');
    const workerMs = pooled(ps.map((p) => p.stages), 'worker');
    const landmarksMs = pooled(ps.map((p) => p.stages), 'landmarks');
    const capacityFps = capacityOf('full', m.kind);
    return {
      ...about,
      recognisedFrames: ps.reduce((a, p) => a + p.recognition.recognisedFrames, 0),
      features: pooled(ps.map((p) => p.recognition.stages), 'features'),
      classify: pooled(ps.map((p) => p.recognition.stages), 'classify'),
      total,
      worker: workerMs,
      fps,
      throughputRatio: fps / landmarkerFps,
      capacityFps,
      capacityRatio: capacityFps / capacityOf('landmarksOnly'),
      // Same frames, same phase: the landmarker's share of the worker's time, i.e. the capacity ratio
      // the worker would have against landmarker-only if load stayed put (other phases' drift cancels).
      inPhaseLandmarkerShare: landmarksMs && workerMs ? landmarksMs.medianMs / workerMs.medianMs : null,
      meetsMedianBar: total ? total.medianMs <= BAR.recognitionMedianMs : false,
      meetsThroughputBar: fps / landmarkerFps >= BAR.throughputRatio,
    };
  });
  const report = {
    machine: { cpus: (await import('node:os')).cpus().length, chromium: browser.browser()?.version() ?? 'unknown' },
    phaseSeconds,
    stages: table,
    landmarksOnlyLandmarksMedianMs: landmarksOnlyStages.landmarks?.medianMs ?? null,
    landmarkerOnlyFps: landmarkerFps,
    fullPipelineFps: fullFps,
    throughputRatio: fullFps / landmarkerFps,
    // The same full pipeline with the canonical network off: what the network itself costs.
    fullWithoutCanonicalFps: fpsOf('full', null, 'off'),
    throughputRatioWithoutCanonical: fpsOf('full', null, 'off') / landmarkerFps,
    fullWithoutCanonicalCapacityFps: capacityOf('full', null, 'off'),
    landmarkerOnlyCapacityFps: capacityOf('landmarksOnly'),
    fullPipelineCapacityFps: capacityOf('full'),
    droppedFrames: phases.map((p) => p.droppedFrames),
    pageReadyColdMs: coldReadyMs,
    pageReadyWarmMs: warmReadyMs,
    pageErrors: errors,
    recognition: {
      bar: { ...BAR, what: 'per-frame features + ensemble + HMM in the worker (featuresMs + classifyMs), median; full+recognition fps / landmarker-only fps' },
      models: recognitionModels,
    },
    phases: phases.map((p) => ({ mode: p.mode, model: p.model, canonical: p.canonical, fps: p.fps, framesProcessed: p.framesProcessed, droppedFrames: p.droppedFrames })),
  };
  const pad = (s, n) => String(s).padEnd(n);
  const num = (v) => (Number.isFinite(v) ? v.toFixed(2) : 'n/a').padStart(9);
  console.log('\nMimic benchmark — generated performance on the fake webcam, headless Chromium');
  console.log(`${pad('stage', 24)}${'median ms'.padStart(9)}${'p95 ms'.padStart(9)}   frames`);
  for (const s of table) console.log(`${pad(s.stage, 24)}${num(s.medianMs)}${num(s.p95Ms)}   ${s.frames}`);
  console.log(`\nlandmarker-only throughput   ${landmarkerFps.toFixed(2)} fps`);
  console.log(`full-pipeline throughput     ${fullFps.toFixed(2)} fps`);
  console.log(`ratio full / landmarker-only ${(fullFps / landmarkerFps).toFixed(3)}`);
  console.log(`full, canonical network off  ${report.fullWithoutCanonicalFps.toFixed(2)} fps, ratio ${report.throughputRatioWithoutCanonical.toFixed(3)}; capacity ${report.fullWithoutCanonicalCapacityFps.toFixed(1)} fps`);
  console.log(`worker capacity (1000 / median worker ms): landmarker-only ${report.landmarkerOnlyCapacityFps.toFixed(1)} fps, full ${report.fullPipelineCapacityFps.toFixed(1)} fps (camera delivers 30)`);
  console.log(`page ready (first face): first load ${coldReadyMs?.toFixed(0)} ms, reload ${warmReadyMs?.toFixed(0)} ms after navigation`);
  if (recognitionModels.length) {
    const mm = (s) => (s ? `${num(s.medianMs)}${num(s.p95Ms)}` : `${'n/a'.padStart(9)}${'n/a'.padStart(9)}`);
    console.log(`\nRecognition in the worker — bar: features + ensemble + HMM ≤ ${BAR.recognitionMedianMs} ms median, full+recognition ≥ ${BAR.throughputRatio} × landmarker-only`);
    console.log(`${pad('model', 36)}${'median ms'.padStart(9)}${'p95 ms'.padStart(9)}`);
    for (const r of recognitionModels) {
      const tf = r.inputTransform ? ` (selected ${r.inputTransform.selected ?? 'all'}${r.inputTransform.components ? `, PCA ${r.inputTransform.components}` : ''})` : '';
      const head = `${r.model} — ${r.featureSchema}, ${r.featureCount} features${tf}, ${r.svms} SVMs, ${r.labels.length} labels, ${(r.modelBytes / 1e6).toFixed(1)} MB`;
      if (r.refused) {
        console.log(`${head}\n  NOT RUN: ${r.refused}`);
        continue;
      }
      console.log(`${head}; ${r.recognisedFrames} frames recognised`);
      console.log(`  ${pad('features (featuresMs)', 34)}${mm(r.features)}`);
      console.log(`  ${pad('ensemble + HMM (classifyMs)', 34)}${mm(r.classify)}`);
      console.log(`  ${pad('sum per frame', 34)}${mm(r.total)}   ${r.meetsMedianBar ? 'PASS' : 'FAIL'} (≤ ${BAR.recognitionMedianMs} ms median)`);
      console.log(`  ${pad('worker (whole frame)', 34)}${mm(r.worker)}`);
      console.log(
        `  throughput ${r.fps.toFixed(2)} fps, ratio ${r.throughputRatio.toFixed(3)} × landmarker-only   ${r.meetsThroughputBar ? 'PASS' : 'FAIL'} (≥ ${BAR.throughputRatio})` +
          `; capacity ${r.capacityFps.toFixed(1)} fps = ${r.capacityRatio.toFixed(3)} × landmarker-only`,
      );
      if (r.inPhaseLandmarkerShare != null) {
        console.log(`  landmarker share of worker time in these phases ${r.inPhaseLandmarkerShare.toFixed(3)} (median landmarks / median worker: the load-independent capacity ratio)`);
      }
    }
  }
  if (errors.length) console.log(`page errors: ${errors.join('; ')}`);
  if (jsonOut) {
    fs.writeFileSync(jsonOut, `${JSON.stringify(report, null, 2)}\n`);
    console.log(`wrote ${jsonOut}`);
  }
} finally {
  await browser.close();
  await server.close();
}
