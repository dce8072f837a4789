// `npm run bench -- --face-model [--seconds 12] [--json FILE]`: the semantic face's cost. The
// generated performance plays on the fake webcam into the live page with the "Semantic face" mesh
// character; phases alternate landmarker-only / full pipeline (A/B/A/B) in one run. Reports the
// face model's per-frame ms in its worker (landmark model + decoder: median / p95; bar ≤ 3 ms
// median), the round trip seen by the main thread, full-with-semantic-face throughput against
// landmarker-only (bar ≥ 0.9) beside the face-mesh character's in the same run, and the same page
// with the model on the main thread: the worker-or-not comparison. Phases interleave round by round.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ensureChromium, fakeCameraFlags, launchChromium } from './chromium.mjs';
import { ROOT, run, setupApp } from './setup.mjs';
import { startAppServer } from './appServer.mjs';

const BAR = { modelMedianMs: 3, throughputRatio: 0.9 };

export async function benchFaceModel({ phaseSeconds = 12, jsonOut = null, rounds = 3 } = {}) {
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
    const showMesh = async (id) => {
      await page.getByLabel('Mesh character').selectOption(id);
      await page.waitForSelector(`[data-testid="mesh-character"][data-character="${id}"][data-mesh="ready"]`, { timeout: 60000 });
    };
    const phase = async (mode, mesh, thread) => {
      if (thread) {
        // A new semantic face character picks the thread up: show another one, switch, come back.
        await showMesh('face-mesh');
        await page.evaluate((t) => window.mimicFaceModel.setThread(t), thread);
      }
      if (mesh) await showMesh(mesh);
      await page.evaluate((m) => window.mimic.setPipelineMode(m), mode);
      await sleep(1500);
      await page.evaluate(() => {
        window.mimic.resetStats();
        window.mimicFaceModel.resetStats();
      });
      await sleep(phaseSeconds * 1000);
      return { mode, mesh, ...(await page.evaluate(() => ({ ...window.mimic.stats(), face: window.mimicFaceModel.stats(), thread: window.mimicFaceModel.thread() }))) };
    };
    await page.goto(`${server.url}/`);
    await showMesh('semantic-face');
    await page.getByTestId('start-camera').click();
    await page.waitForFunction(() => window.mimic?.firstFaceMs() != null, null, { timeout: 60000 });
    await sleep(2000);
    // Round by round in one page, so load drift hits every variant alike: landmarker only, full with
    // the face-mesh character (reference), full with the semantic face in its worker, and on the main thread.
    const plan = [['landmarksOnly', null, null, 'worker'], ['full', 'face-mesh', null, 'worker'], ['full', 'semantic-face', 'worker', 'worker'], ['full', 'semantic-face', 'main', 'main']];
    const phases = [];
    for (let round = 0; round < rounds; round++) {
      for (const [mode, mesh, thread, pg] of plan) phases.push({ page: pg, ...(await phase(mode, mesh, thread)) });
    }

    const mean = (v) => v.reduce((a, b) => a + b, 0) / v.length;
    const pick = (pg, mode, mesh) => phases.filter((p) => p.mode === mode && (mode === 'landmarksOnly' || (p.page === pg && p.mesh === mesh)));
    const fps = (list) => mean(list.map((p) => p.fps));
    const pooled = (list, stage) => {
      const s = list.map((r) => r.find((x) => x.stage === stage)).filter((x) => x && x.count > 0);
      return s.length ? { medianMs: mean(s.map((x) => x.medianMs)), p95Ms: Math.max(...s.map((x) => x.p95Ms)), frames: s.reduce((a, x) => a + x.count, 0) } : null;
    };
    const faceOf = (list) => Object.fromEntries(['normalize', 'expression', 'decode', 'model', 'roundTrip'].map((k) => [k, pooled(list.map((p) => p.face), k)]));
    const stagesOf = (list) => Object.fromEntries(['landmarks', 'worker', 'render:mesh'].map((k) => [k, pooled(list.map((p) => p.stages), k)]));
    const wLo = fps(pick('worker', 'landmarksOnly'));
    const mLo = wLo; // the same landmarker-only phases (one page)
    const semW = pick('worker', 'full', 'semantic-face');
    const semM = pick('main', 'full', 'semantic-face');
    const meshW = pick('worker', 'full', 'face-mesh');
    const report = {
      machine: { cpus: os.cpus().length, loadAverage: os.loadavg(), chromium: browser.browser()?.version() ?? 'unknown' },
      phaseSeconds,
      bar: BAR,
      worker: {
        faceModel: faceOf(semW), pipeline: stagesOf(semW), landmarkerOnlyFps: wLo, fullSemanticFaceFps: fps(semW), fullFaceMeshFps: fps(meshW),
        throughputRatio: fps(semW) / wLo, faceMeshThroughputRatio: fps(meshW) / wLo,
      },
      mainThread: { faceModel: faceOf(semM), pipeline: stagesOf(semM), landmarkerOnlyFps: mLo, fullSemanticFaceFps: fps(semM), throughputRatio: fps(semM) / mLo },
      phases: phases.map((p) => ({ page: p.page, mode: p.mode, mesh: p.mesh, thread: p.thread, fps: p.fps, framesProcessed: p.framesProcessed, droppedFrames: p.droppedFrames })),
      pageErrors: errors,
    };
    report.meetsModelBar = report.worker.faceModel.model ? report.worker.faceModel.model.medianMs <= BAR.modelMedianMs : false;
    report.meetsThroughputBar = report.worker.throughputRatio >= BAR.throughputRatio;
    const num = (v) => (Number.isFinite(v) ? v.toFixed(2) : 'n/a').padStart(9);
    const row = (name, s) => console.log(`${name.padEnd(46)}${s ? `${num(s.medianMs)}${num(s.p95Ms)}   ${s.frames}` : '      n/a'}`);
    console.log('\nSemantic face benchmark — generated performance on the fake webcam, headless Chromium');
    console.log(`${os.cpus().length} CPUs, load average ${os.loadavg().map((x) => x.toFixed(1)).join(' ')}`);
    console.log(`${''.padEnd(46)}${'median ms'.padStart(9)}${'p95 ms'.padStart(9)}   frames`);
    const w = report.worker.faceModel;
    const m = report.mainThread.faceModel;
    row('worker: landmark model', w.expression);
    row('worker: decoder', w.decode);
    row('worker: landmark model + decoder', w.model);
    row('worker: round trip post → reply (main thread)', w.roundTrip);
    row('main thread: landmark model + decoder', m.model);
    row('render mesh (main thread)', report.worker.pipeline['render:mesh']);
    row('tracking worker', report.worker.pipeline.worker);
    console.log(`\nmodel per frame ${w.model ? w.model.medianMs.toFixed(2) : 'n/a'} ms median   ${report.meetsModelBar ? 'PASS' : 'FAIL'} (≤ ${BAR.modelMedianMs} ms)`);
    console.log(`landmarker-only ${wLo.toFixed(2)} fps; full + face mesh ${report.worker.fullFaceMeshFps.toFixed(2)} fps (ratio ${report.worker.faceMeshThroughputRatio.toFixed(3)}); full + semantic face ${report.worker.fullSemanticFaceFps.toFixed(2)} fps (ratio ${report.worker.throughputRatio.toFixed(3)})   ${report.meetsThroughputBar ? 'PASS' : 'FAIL'} (≥ ${BAR.throughputRatio})`);
    console.log(`same page, model on the main thread: full + semantic face ${report.mainThread.fullSemanticFaceFps.toFixed(2)} fps (ratio ${report.mainThread.throughputRatio.toFixed(3)})`);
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
