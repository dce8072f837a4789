// `npm run bench:export [-- --seconds 60 --json FILE --save DIR --only webm:fox,glb:mochi]`:
// export a synthetic take (60 s at 30 fps by default; web/src/takes/testTake.ts) to every format in
// headless Chromium through the app's own exportTake, and print per export: wall seconds, output
// size, the longest slice of export work between two yields, the longest main-thread task Chromium
// reported (PerformanceObserver 'longtask', tasks over 50 ms; 0 = none) and how many went over
// 50 ms and over 100 ms, and from Chromium's trace the longest task's own CPU time and how many
// tasks used over 100 ms of CPU (on a loaded machine wall time includes waiting for a core; see
// scripts/lib/mainThreadTrace.mjs). The issue's bar: no task blocks the UI thread for over 100 ms.
// WebM and PNG run on one cutout (fox) and one mesh character (Mochi); GLB on Mochi and Face mesh.
// Every file is checked as well (exit status 1 when a check fails): see web/src/app/benchExport.ts.
import fs from 'node:fs';
import os from 'node:os';
import { ensureChromium, launchChromium } from './lib/chromium.mjs';
import { setupApp } from './lib/setup.mjs';
import { startStaticServer } from './lib/staticServer.mjs';
import { traceMainThread } from './lib/mainThreadTrace.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const seconds = Number(opt('--seconds', '60'));
const jsonOut = opt('--json', null);
// --save DIR: also write one frame (1 s and 40 s in) per character as PNG, to look at what the video/PNG exports draw.
const saveDir = opt('--save', null);
if (!(seconds > 0)) {
  console.error('--seconds must be a positive number');
  process.exit(2);
}
const BAR_MS = 100;
const FULL_PLAN = [
  ['csv', 'fox'],
  ['json', 'fox'],
  ['glb', 'mochi'],
  ['glb', 'face-mesh'],
  ['png-zip', 'fox'],
  ['png-zip', 'mochi'],
  ['webm', 'fox'],
  ['webm', 'mochi'],
  ['webm', 'fox', '#3366aa'],
];
// --only webm:fox,glb:mochi,webm:fox:#3366aa runs just those.
const only = opt('--only', null);
const PLAN = only ? only.split(',').map((x) => x.split(':')) : FULL_PLAN;

setupApp({ profile: 'app' });
ensureChromium();
const server = await startStaticServer();
const browser = await launchChromium([], { viewport: { width: 1280, height: 900 } });
let failed = false;
try {
  const page = browser.pages()[0] ?? (await browser.newPage());
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${server.url}/bench-export.html`);
  await page.waitForFunction(() => window.benchExport?.ready === true, null, { timeout: 60000 });
  const results = [];
  for (const [format, characterId, background = 'transparent'] of PLAN) {
    const stopTrace = await traceMainThread(page);
    try {
      const r = await page.evaluate(([f, c, s, b]) => window.benchExport.run(f, c, s, b), [format, characterId, seconds, background]);
      results.push({ ...r, trace: await stopTrace() });
    } catch (e) {
      await stopTrace().catch(() => null);
      failed = true;
      results.push({ format, characterId, error: String(e.message ?? e).split('\n')[0] });
    }
    const r = results[results.length - 1];
    console.error(`[bench:export] ${format} ${characterId} ${background}: ${r.error ?? `${r.seconds.toFixed(2)} s`}`);
  }
  const pad = (s, n) => String(s).padEnd(n);
  const num = (v, d = 2) => (Number.isFinite(v) ? v.toFixed(d) : 'n/a');
  console.log(`export of a ${seconds} s × 30 fps take (${Math.round(seconds * 30)} frames), 512×512 for video/PNG, transparent unless noted; ${os.cpus().length} CPUs, Chromium ${browser.browser()?.version() ?? ''}`);
  console.log(`${pad('format', 9)}${pad('character', 11)}${pad('seconds', 9)}${pad('MB', 9)}${pad('slice ms', 10)}${pad('longtask ms', 13)}${pad('#long', 7)}${pad('#>100', 7)}${pad('cpu ms', 8)}${pad('#cpu>100', 10)}notes`);
  for (const r of results) {
    if (r.error) {
      console.log(`${pad(r.format, 9)}${pad(r.characterId, 11)}FAILED: ${r.error}`);
      continue;
    }
    const v = r.video ? `video ${num(r.video.durationS, 3)} s ${r.video.widthPx}×${r.video.heightPx}` : '';
    const bg = r.background === 'transparent' ? '' : `on ${r.background}`;
    console.log(
      `${pad(r.format, 9)}${pad(r.characterId, 11)}${pad(num(r.seconds), 9)}${pad(num(r.bytes / 1e6, 2), 9)}${pad(num(r.longestSliceMs, 1), 10)}${pad(num(r.longestTaskMs, 1), 13)}${pad(r.longTasks, 7)}${pad(r.overBar, 7)}${pad(num(r.trace.maxCpuMs, 1), 8)}${pad(r.trace.over100CpuMs, 10)}${[bg, v, ...r.notes].filter(Boolean).join('; ')}`,
    );
  }
  // Each file is also checked (web/src/app/benchExport.ts): rows, PNG count/signature, video duration, size, alpha.
  for (const r of results.filter((x) => !x.error)) {
    for (const c of r.checks) {
      if (!c.ok) failed = true;
      console.log(`  ${c.ok ? 'ok  ' : 'FAIL'} ${r.format} ${r.characterId}: ${c.what} (${c.detail})`);
    }
  }
  for (const c of ['fox', 'mochi']) {
    const r = await page.evaluate((id) => window.benchExport.cancelCheck(id), c);
    if (!r.ok) failed = true;
    console.log(`  ${r.ok ? 'ok  ' : 'FAIL'} webm ${c}: cancelled mid-way (${r.detail})`);
  }
  const ok = results.filter((r) => !r.error);
  const worst = Math.max(0, ...ok.map((r) => r.longestTaskMs));
  const worstCpu = Math.max(0, ...ok.map((r) => r.trace.maxCpuMs));
  console.log(`longest main-thread task over all exports: ${num(worst, 1)} ms wall, ${num(worstCpu, 1)} ms CPU (bar: ${BAR_MS} ms) → wall ${worst <= BAR_MS ? 'meets' : 'MISSES'}, CPU ${worstCpu <= BAR_MS ? 'meets' : 'MISSES'} the bar; load average ${os.loadavg().map((l) => l.toFixed(1)).join(' ')} on ${os.cpus().length} CPUs`);
  if (errors.length) console.log(`page errors: ${errors.join(' | ')}`);
  if (saveDir) {
    fs.mkdirSync(saveDir, { recursive: true });
    for (const c of ['fox', 'robot', 'mochi', 'face-mesh']) {
      for (const t of [1, Math.min(40, seconds - 1)]) {
        const url = await page.evaluate(([id, k, s]) => window.benchExport.snapshot(id, k, s, '#dde4ee'), [c, Math.round(t * 30), seconds]);
        fs.writeFileSync(`${saveDir}/${c}_${t}s.png`, Buffer.from(url.split(',')[1], 'base64'));
      }
    }
    console.log(`frames written to ${saveDir}`);
  }
  if (jsonOut) fs.writeFileSync(jsonOut, `${JSON.stringify({ seconds, results, pageErrors: errors, barMs: BAR_MS }, null, 2)}\n`);
} finally {
  await browser.close();
  await server.close();
}
process.exit(failed ? 1 : 0);
