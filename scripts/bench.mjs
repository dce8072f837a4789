// `npm run bench [-- --seconds 12 --json FILE]`: run the generated performance through the live
// page (fake webcam) in headless Chromium and print per-stage median / p95 ms per frame, frames per
// second, and the full pipeline's throughput relative to the landmarker alone, measured in the same
// run (phases alternate A/B/A/B so drift affects both). Also page-ready time after the first load.
import fs from 'node:fs';
import path from 'node:path';
import { fakeCameraFlags, launchChromium, ensureChromium } from './lib/chromium.mjs';
import { ROOT, run, setupApp } from './lib/setup.mjs';
import { startAppServer } from './lib/appServer.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const phaseSeconds = Number(opt('--seconds', '12'));
const jsonOut = opt('--json', null);
if (!(phaseSeconds > 0)) {
  console.error('--seconds must be a positive number');
  process.exit(2);
}

setupApp({ profile: 'test' });
ensureChromium();
run('node', ['scripts/fixture.mjs']);
const clip = path.join(ROOT, '.cache', 'fixtures', 'performance', 'performance.y4m');

const server = await startAppServer();
const browser = await launchChromium(fakeCameraFlags(clip), { viewport: { width: 1280, height: 900 } });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function phase(page, mode) {
  await page.evaluate((m) => window.mimic.setPipelineMode(m), mode);
  await sleep(1500); // let the mode switch settle
  await page.evaluate(() => window.mimic.resetStats());
  await sleep(phaseSeconds * 1000);
  return page.evaluate(() => window.mimic.stats());
}

try {
  const page = browser.pages()[0] ?? (await browser.newPage());
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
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
  for (const mode of ['landmarksOnly', 'full', 'landmarksOnly', 'full']) phases.push({ mode, ...(await phase(page, mode)) });
  const fpsOf = (mode) => {
    const p = phases.filter((x) => x.mode === mode);
    return p.reduce((a, b) => a + b.fps, 0) / p.length;
  };
  const landmarkerFps = fpsOf('landmarksOnly');
  const fullFps = fpsOf('full');
  // Throughput is capped by the camera's frame rate; capacity says how fast the worker could go.
  const capacityOf = (mode) => {
    const p = phases.filter((x) => x.mode === mode).map((x) => x.stages.find((st) => st.stage === 'worker')?.medianMs).filter(Number.isFinite);
    return p.length ? 1000 / (p.reduce((a, b) => a + b, 0) / p.length) : NaN;
  };
  // Stage stats: pool the two full phases (median of medians is close enough for a report; p95 max).
  const stages = {};
  for (const p of phases.filter((x) => x.mode === 'full')) {
    for (const s of p.stages) {
      const cur = stages[s.stage] ?? { stage: s.stage, medianMs: [], p95Ms: [], count: 0 };
      cur.medianMs.push(s.medianMs);
      cur.p95Ms.push(s.p95Ms);
      cur.count += s.count;
      stages[s.stage] = cur;
    }
  }
  const landmarksOnlyStages = Object.fromEntries(phases.filter((x) => x.mode === 'landmarksOnly').flatMap((p) => p.stages.map((s) => [s.stage, s])));
  const table = Object.values(stages).map((s) => ({
    stage: s.stage,
    frames: s.count,
    medianMs: s.medianMs.reduce((a, b) => a + b, 0) / s.medianMs.length,
    p95Ms: Math.max(...s.p95Ms),
  }));
  const report = {
    machine: { cpus: (await import('node:os')).cpus().length, chromium: browser.browser()?.version() ?? 'unknown' },
    phaseSeconds,
    stages: table,
    landmarksOnlyLandmarksMedianMs: landmarksOnlyStages.landmarks?.medianMs ?? null,
    landmarkerOnlyFps: landmarkerFps,
    fullPipelineFps: fullFps,
    throughputRatio: fullFps / landmarkerFps,
    landmarkerOnlyCapacityFps: capacityOf('landmarksOnly'),
    fullPipelineCapacityFps: capacityOf('full'),
    droppedFrames: phases.map((p) => p.droppedFrames),
    pageReadyColdMs: coldReadyMs,
    pageReadyWarmMs: warmReadyMs,
    pageErrors: errors,
  };
  const pad = (s, n) => String(s).padEnd(n);
  const num = (v) => (Number.isFinite(v) ? v.toFixed(2) : 'n/a').padStart(9);
  console.log('\nMimic benchmark — generated performance on the fake webcam, headless Chromium');
  console.log(`${pad('stage', 24)}${'median ms'.padStart(9)}${'p95 ms'.padStart(9)}   frames`);
  for (const s of table) console.log(`${pad(s.stage, 24)}${num(s.medianMs)}${num(s.p95Ms)}   ${s.frames}`);
  console.log(`\nlandmarker-only throughput   ${landmarkerFps.toFixed(2)} fps`);
  console.log(`full-pipeline throughput     ${fullFps.toFixed(2)} fps`);
  console.log(`ratio full / landmarker-only ${(fullFps / landmarkerFps).toFixed(3)}`);
  console.log(`worker capacity (1000 / median worker ms): landmarker-only ${report.landmarkerOnlyCapacityFps.toFixed(1)} fps, full ${report.fullPipelineCapacityFps.toFixed(1)} fps (camera delivers 30)`);
  console.log(`page ready (first face): first load ${coldReadyMs?.toFixed(0)} ms, reload ${warmReadyMs?.toFixed(0)} ms after navigation`);
  if (errors.length) console.log(`page errors: ${errors.join('; ')}`);
  if (jsonOut) {
    fs.writeFileSync(jsonOut, `${JSON.stringify(report, null, 2)}\n`);
    console.log(`wrote ${jsonOut}`);
  }
} finally {
  await browser.close();
  await server.close();
}
