// `npm run bench -- --retarget [--character pip] [--seconds 12] [--json FILE]`: what perceptual
// retargeting (seed 001) costs. The generated performance plays on the fake webcam into the live page
// with a stylised mesh character; phases alternate landmarker-only, the character in geometric mode,
// in perceptual mode and in regressed mode (seed 002's rig regressor; round by round, one page, so
// load drift hits each alike). Reports the
// retrieval in the tracking worker (retargetMs) and the shared expression network in the canonical
// worker (expressionMs), median / p95, against the issue's bar (feature + retrieval ≤ 2 ms median),
// and full-pipeline throughput with the perceptual character against landmarker-only (≥ 0.95),
// with the landmarker's own time per frame, the main thread's drawing and the cores each kind of Chromium
// process used beside it (what the gap is made of: software WebGL draws in the GPU process); and for
// regressed mode its retarget stage (retrieval + regressor, ≤ 2 ms) and throughput ratio (≥ 0.9).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ensureChromium, fakeCameraFlags, launchChromium } from './chromium.mjs';
import { ROOT, run, setupApp } from './setup.mjs';
import { startAppServer } from './appServer.mjs';
import { chromiumCpuSeconds, coresBetween } from './processCpu.mjs';

// Issue 13's bars (seed 001) and issue 14's for the light regressor (seed 002; PnP is not in the rig yet).
const BAR = { featureAndRetrievalMedianMs: 2, throughputRatio: 0.95, regressedMedianMs: 2, regressedThroughputRatio: 0.9 };

export async function benchRetarget({ phaseSeconds = 12, jsonOut = null, rounds = 3, character = 'pip' } = {}) {
  setupApp({ profile: 'test' });
  ensureChromium();
  run('node', ['scripts/fixture.mjs']);
  const clip = path.join(ROOT, '.cache', 'fixtures', 'performers', 'astronaut', 'test1.y4m');
  const server = await startAppServer();
  const browser = await launchChromium(fakeCameraFlags(clip), { viewport: { width: 1280, height: 900 } });
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  try {
    const page = browser.pages()[0] ?? (await browser.newPage());
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`${server.url}/`);
    await page.getByLabel('Mesh character').selectOption(character);
    await page.waitForSelector(`[data-testid="mesh-character"][data-character="${character}"]`, { timeout: 60000 });
    await page.getByTestId('start-camera').click();
    await page.waitForFunction(() => window.mimic?.firstFaceMs() != null, null, { timeout: 60000 });
    const setMode = async (mode) => {
      await page.getByLabel('Retarget mode').selectOption(mode);
      // The picker says 'loading' until the worker answers for this mode; geometric may answer 'off'.
      const settled = mode === 'geometric' ? ':is([data-state="ready"], [data-state="off"])' : ':is([data-state="ready"], [data-state="failed"])';
      await page.waitForSelector(`[data-testid="retarget"][data-mode="${mode}"]${settled}`, { timeout: 60000 });
      const state = await page.getAttribute('[data-testid="retarget"]', 'data-state');
      if (mode !== 'geometric' && state !== 'ready') throw new Error(`${character}'s retarget pack did not load: ${await page.textContent('[data-testid="retarget"]')}`);
    };
    const phase = async (pipeline, mode) => {
      await setMode(mode);
      await page.evaluate((m) => window.mimic.setPipelineMode(m), pipeline);
      await sleep(1500);
      await page.evaluate(() => window.mimic.resetStats());
      const cpu0 = chromiumCpuSeconds();
      await sleep(phaseSeconds * 1000);
      const cores = coresBetween(cpu0, chromiumCpuSeconds(), phaseSeconds);
      const stats = await page.evaluate(() => window.mimic.stats());
      const shown = await page.getAttribute('[data-testid="mesh-character"]', 'data-retarget-mode');
      return { pipeline, mode, shown, cores, ...stats };
    };
    await sleep(2000);
    // Regressed (seed 002) runs retrieval, then the rig regressor, in the same retarget stage.
    const plan = [['landmarksOnly', 'geometric'], ['full', 'geometric'], ['full', 'perceptual'], ['full', 'regressed']];
    const phases = [];
    for (let round = 0; round < rounds; round++) for (const [p, m] of plan) phases.push(await phase(p, m));
    await setMode('geometric');

    const mean = (v) => v.reduce((a, b) => a + b, 0) / v.length;
    const pick = (pipeline, mode) => phases.filter((p) => p.pipeline === pipeline && (pipeline === 'landmarksOnly' || p.mode === mode));
    const fps = (list) => mean(list.map((p) => p.fps));
    const pooled = (list, stage) => {
      const s = list.map((p) => p.stages.find((x) => x.stage === stage)).filter((x) => x && x.count > 0);
      return s.length ? { medianMs: mean(s.map((x) => x.medianMs)), p95Ms: Math.max(...s.map((x) => x.p95Ms)), frames: s.reduce((a, x) => a + x.count, 0) } : null;
    };
    const lo = fps(pick('landmarksOnly'));
    const geo = pick('full', 'geometric');
    const per = pick('full', 'perceptual');
    const retrieval = pooled(per, 'retarget');
    const reg = pick('full', 'regressed');
    const feature = pooled(per, 'expression');
    const meta = JSON.parse(fs.readFileSync(path.join(ROOT, 'models', 'characters', `${character}.pack.json`), 'utf8'));
    const report = {
      machine: { cpus: os.cpus().length, loadAverage: os.loadavg(), chromium: browser.browser()?.version() ?? 'unknown' },
      character,
      pack: { entries: meta.entries, alpha: meta.alpha, beta: meta.beta },
      phaseSeconds,
      bar: BAR,
      retrieval,
      expressionFeature: feature,
      featureAndRetrievalMedianMs: (retrieval?.medianMs ?? NaN) + (feature?.medianMs ?? 0),
      worker: { geometric: pooled(geo, 'worker'), perceptual: pooled(per, 'worker') },
      // The main thread's drawing per result: what the full pipeline costs beside the worker (software WebGL here).
      mainThread: { renderMesh: pooled([...geo, ...per], 'render:mesh'), renderCutout: pooled([...geo, ...per], 'render:cutout'), overlay: pooled([...geo, ...per], 'overlay') },
      landmarksPerFrame: { landmarkerOnly: pooled(pick('landmarksOnly'), 'landmarks'), perceptual: pooled(per, 'landmarks') },
      // Cores each kind of Chromium process used (every Chromium on the machine: run the bench alone).
      cores: Object.fromEntries(['landmarksOnly', 'geometric', 'perceptual'].map((k) => {
        const list = k === 'landmarksOnly' ? pick('landmarksOnly') : k === 'geometric' ? geo : per;
        const types = [...new Set(list.flatMap((p) => Object.keys(p.cores)))];
        return [k, Object.fromEntries(types.map((t) => [t, mean(list.map((p) => p.cores[t] ?? 0))]))];
      })),
      landmarkerOnlyFps: lo,
      geometricFps: fps(geo),
      perceptualFps: fps(per),
      geometricRatio: fps(geo) / lo,
      perceptualRatio: fps(per) / lo,
      shownModes: [...new Set(per.map((p) => p.shown))],
      regressed: {
        retargetMs: pooled(reg, 'retarget'),
        worker: pooled(reg, 'worker'),
        fps: fps(reg),
        ratio: fps(reg) / lo,
        shownModes: [...new Set(reg.map((p) => p.shown))],
      },
      phases: phases.map((p) => ({ pipeline: p.pipeline, mode: p.mode, shown: p.shown, fps: p.fps, framesProcessed: p.framesProcessed, droppedFrames: p.droppedFrames })),
      pageErrors: errors,
    };
    report.meetsLatencyBar = report.featureAndRetrievalMedianMs <= BAR.featureAndRetrievalMedianMs;
    report.meetsThroughputBar = report.perceptualRatio >= BAR.throughputRatio;
    report.regressed.meetsLatencyBar = (report.regressed.retargetMs?.medianMs ?? Infinity) <= BAR.regressedMedianMs;
    report.regressed.meetsThroughputBar = report.regressed.ratio >= BAR.regressedThroughputRatio;
    const num = (v) => (Number.isFinite(v) ? v.toFixed(3) : 'n/a').padStart(9);
    const row = (name, s) => console.log(`${name.padEnd(52)}${s ? `${num(s.medianMs)}${num(s.p95Ms)}   ${s.frames}` : '      n/a'}`);
    console.log(`\nPerceptual retargeting benchmark — ${character} (${meta.entries} entries, α ${meta.alpha}, β ${meta.beta}), generated performance on the fake webcam`);
    console.log(`${os.cpus().length} CPUs, load average ${os.loadavg().map((x) => x.toFixed(1)).join(' ')}`);
    console.log(`${''.padEnd(52)}${'median ms'.padStart(9)}${'p95 ms'.padStart(9)}   frames`);
    row('retrieval in the tracking worker (retargetMs)', retrieval);
    row('retrieval + rig regressor, regressed (retargetMs)', report.regressed.retargetMs);
    row('shared expression network, canonical worker', feature);
    row('tracking worker per frame, geometric', report.worker.geometric);
    row('tracking worker per frame, perceptual', report.worker.perceptual);
    row('landmarker per frame, landmarker-only phases', report.landmarksPerFrame.landmarkerOnly);
    row('landmarker per frame, perceptual phases', report.landmarksPerFrame.perceptual);
    row(`main thread: draw ${character} per result`, report.mainThread.renderMesh);
    row('main thread: draw the cutout per result', report.mainThread.renderCutout);
    row('main thread: overlay per result', report.mainThread.overlay);
    const coreRow = (k) => ['renderer', 'gpu-process', 'browser', 'utility'].map((t) => `${t} ${(report.cores[k][t] ?? 0).toFixed(2)}`).join(', ');
    for (const k of ['landmarksOnly', 'geometric', 'perceptual']) console.log(`cores used, ${k.padEnd(13)}: ${coreRow(k)}`);
    console.log(`\nfeature + retrieval ${report.featureAndRetrievalMedianMs.toFixed(3)} ms median   ${report.meetsLatencyBar ? 'PASS' : 'FAIL'} (≤ ${BAR.featureAndRetrievalMedianMs} ms)`);
    console.log(`landmarker-only ${lo.toFixed(2)} fps; full + ${character} geometric ${report.geometricFps.toFixed(2)} fps (ratio ${report.geometricRatio.toFixed(3)}); perceptual ${report.perceptualFps.toFixed(2)} fps (ratio ${report.perceptualRatio.toFixed(3)})   ${report.meetsThroughputBar ? 'PASS' : 'FAIL'} (≥ ${BAR.throughputRatio})`);
    console.log(`the character showed: ${report.shownModes.join(', ')} in the perceptual phases`);
    const r = report.regressed;
    console.log(`regressed (seed 002): retrieval + regressor ${num(r.retargetMs?.medianMs ?? NaN).trim()} ms median   ${r.meetsLatencyBar ? 'PASS' : 'FAIL'} (≤ ${BAR.regressedMedianMs} ms); ${r.fps.toFixed(2)} fps (ratio ${r.ratio.toFixed(3)})   ${r.meetsThroughputBar ? 'PASS' : 'FAIL'} (≥ ${BAR.regressedThroughputRatio}); showed ${r.shownModes.join(', ')}`);
    if (errors.length) console.log(`page errors: ${errors.join('; ')}`);
    if (jsonOut) {
      fs.writeFileSync(jsonOut, `${JSON.stringify(report, null, 2)}\n`);
      console.log(`wrote ${jsonOut}`);
    }
    return report;
  } finally {
    await browser.close();
    await server.close();
  }
}
