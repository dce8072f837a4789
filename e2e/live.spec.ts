/**
 * The main flow with the generated performance as the webcam: the page loads offline, finds the
 * face, and both characters open their jaw during the performance's jaw-open intervals and close
 * it again at neutral. Video is recorded for this spec.
 */
import { expect, test } from '@playwright/test';
import fs from 'node:fs';
import { attachPng, coverage, diffRatio, groundTruth, outsideRequests, watchPage, type Interval } from './helpers';

test.use({ video: 'on' });

interface Sample {
  tS: number;
  jawBlendshape: number | null;
  rigJaw: number | null;
  cutoutMouth: string | null;
  cutoutJaw: number;
  meshJaw: number;
}

test('live puppeteering from the fake camera, fully offline', async ({ page }, testInfo) => {
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'idle');

  // Mochi, the morph-target character: its jawOpen morph is what we watch.
  await page.getByLabel('Mesh character').selectOption('mochi');
  // This test follows the continuous rig; the canonical network's whole-face poses (which pin the
  // mouth artwork, e.g. surprise) are covered by canonical.spec.ts.
  await page.getByTestId('canonical-model').selectOption('off');
  await page.getByTestId('start-camera').click();
  const t0 = Date.now();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(page.getByTestId('face-count')).toHaveAttribute('data-count', '1');
  // The clip opens on a neutral face (the astronaut smiles at rest): take it as the rest pose,
  // as a performer would, so that only changes from it drive the characters.
  await page.waitForTimeout(400);
  await page.keyboard.press('r');
  await expect(page.getByTestId('notice')).toContainText('Rest pose set');

  const cutout = page.getByTestId('cutout-character');
  const mesh = page.getByTestId('mesh-character');
  await expect(cutout).toBeVisible();
  await expect(mesh).toHaveAttribute('data-webgl', 'ok');

  // Sample the semantic state for the first two jaw-open performances.
  const gt = groundTruth();
  const jawIntervals = gt.filter((g) => g.label === 'jaw_open').slice(0, 2);
  const untilS = jawIntervals[jawIntervals.length - 1].endS + 1.5;
  // Sample inside the page every 50 ms, so screenshots taken meanwhile do not leave gaps.
  await page.evaluate((startedAt) => {
    const w = window as unknown as { __samples: unknown[] };
    w.__samples = [];
    setInterval(() => {
      const r = window.mimic!.lastResult() as { blendshapes: number[] | null; rig: { jawOpen: number } | null } | null;
      const c = document.querySelector('[data-testid="cutout-character"]');
      const m = document.querySelector('[data-testid="mesh-character"]');
      w.__samples.push({
        // Page and test share the machine's clock.
        tS: (Date.now() - startedAt) / 1000,
        jawBlendshape: r?.blendshapes ? r.blendshapes[25] : null,
        rigJaw: r?.rig?.jawOpen ?? null,
        cutoutMouth: c?.getAttribute('data-mouth') ?? null,
        cutoutJaw: Number(c?.getAttribute('data-jaw-open') ?? 'NaN'),
        meshJaw: Number(m?.getAttribute('data-jaw-open') ?? 'NaN'),
      });
    }, 50);
  }, t0);
  // Keep one screenshot of each character with the jaw clearly open and one clearly at rest.
  let openShot: Buffer | null = null;
  let restShot: Buffer | null = null;
  let meshOpenShot: Buffer | null = null;
  let meshRestShot: Buffer | null = null;
  while ((Date.now() - t0) / 1000 < untilS) {
    const { cutoutJaw, rigJaw } = await page.evaluate(() => {
      const c = document.querySelector('[data-testid="cutout-character"]');
      const r = window.mimic!.lastResult() as { rig: { jawOpen: number } | null } | null;
      return { cutoutJaw: Number(c?.getAttribute('data-jaw-open') ?? 'NaN'), rigJaw: r?.rig?.jawOpen ?? 1 };
    });
    if (!openShot && cutoutJaw > 0.4) {
      openShot = await cutout.screenshot();
      meshOpenShot = await mesh.screenshot();
    }
    if (!restShot && (Date.now() - t0) / 1000 > 1.5 && cutoutJaw < 0.05 && rigJaw < 0.05) {
      restShot = await cutout.screenshot();
      meshRestShot = await mesh.screenshot();
    }
    await page.waitForTimeout(50);
  }
  const samples = await page.evaluate(() => (window as unknown as { __samples: Sample[] }).__samples);
  fs.writeFileSync(testInfo.outputPath('samples.json'), JSON.stringify(samples, null, 1));
  await testInfo.attach('samples.json', { path: testInfo.outputPath('samples.json'), contentType: 'application/json' });

  // The fake camera plays the clip in real time from when the camera opens, but the page sees it
  // late by a start-up delay that grows when the machine is busy. Measure that delay per interval
  // from the landmarker's own jawOpen score (raw tracking, not the characters under test), then
  // judge the characters inside each ground-truth interval shifted by it.
  const jawGt = (t: number, offsetS: number) => jawIntervals.some((iv) => t - offsetS > iv.startS && t - offsetS < iv.endS);
  const localOffset = (iv: Interval) => {
    const near = samples.filter((x) => x.jawBlendshape !== null && x.tS > iv.startS - 1.5 && x.tS < iv.endS + 3);
    let best = { offsetS: 0, agree: -1 };
    for (let offsetS = -0.3; offsetS <= 2.5; offsetS += 0.05) {
      const agree = near.filter((x) => (x.jawBlendshape! > 0.25) === jawGt(x.tS, offsetS)).length;
      if (agree > best.agree) best = { offsetS, agree };
    }
    return best.offsetS;
  };
  const inside = (iv: Interval, offsetS: number, marginS: number) =>
    samples.filter((x) => x.tS > iv.startS + offsetS + marginS && x.tS < iv.endS + offsetS - marginS);
  for (const iv of jawIntervals) {
    const offsetS = localOffset(iv);
    const during = inside(iv, offsetS, 0.3);
    expect(during.length, `samples inside jaw-open ${iv.startS}–${iv.endS} s (+${offsetS.toFixed(2)} s delay)`).toBeGreaterThan(3);
    const openCutout = during.filter((x) => (x.cutoutMouth === 'open' || x.cutoutMouth === 'wide') && x.cutoutJaw > 0.3);
    const openMesh = during.filter((x) => x.meshJaw > 0.3);
    expect(openCutout.length / during.length, `cutout mouth open during ${iv.startS}–${iv.endS} s`).toBeGreaterThan(0.5);
    expect(openMesh.length / during.length, `mesh jawOpen morph during ${iv.startS}–${iv.endS} s`).toBeGreaterThan(0.5);
    // Neutral: the gap before this jaw-open performance.
    const prev = gt.filter((g) => g.endS <= iv.startS).pop();
    const gap: Interval = { label: 'neutral', startS: prev ? prev.endS : 0.3, endS: iv.startS };
    const rest = inside(gap, offsetS, 0.3);
    if (rest.length < 2) continue;
    const closed = rest.filter((x) => x.cutoutMouth === 'closed' && x.cutoutJaw < 0.15 && x.meshJaw < 0.15);
    expect(closed.length / rest.length, `jaw closed at neutral ${gap.startS.toFixed(1)}–${gap.endS.toFixed(1)} s`).toBeGreaterThan(0.7);
  }

  // Pixels: both characters draw something, and opening the jaw visibly changes them.
  expect(openShot && restShot && meshOpenShot && meshRestShot, 'screenshots at open and at rest').toBeTruthy();
  await attachPng(testInfo, 'cutout-open.png', openShot!);
  await attachPng(testInfo, 'cutout-rest.png', restShot!);
  await attachPng(testInfo, 'mesh-open.png', meshOpenShot!);
  await attachPng(testInfo, 'mesh-rest.png', meshRestShot!);
  expect(coverage(restShot!), 'cutout covers part of its panel').toBeGreaterThan(0.08);
  expect(coverage(meshRestShot!), 'mesh covers part of its panel').toBeGreaterThan(0.05);
  const cutoutDiff = diffRatio(openShot!, restShot!);
  const meshDiff = diffRatio(meshOpenShot!, meshRestShot!);
  await attachPng(testInfo, 'cutout-diff.png', cutoutDiff.diff);
  await attachPng(testInfo, 'mesh-diff.png', meshDiff.diff);
  expect(cutoutDiff.ratio, 'cutout pixels changed by the open jaw').toBeGreaterThan(0.004);
  expect(meshDiff.ratio, 'mesh pixels changed by the open jaw').toBeGreaterThan(0.002);

  // Nothing left the machine, and the console stayed clean.
  expect(outsideRequests(requests)).toEqual([]);
  expect(requests.some((u) => u.includes('/models/face_landmarker.task'))).toBe(true);
  expect(consoleErrors).toEqual([]);
});

test('set rest pose acknowledges and the stats panel shows per-stage timings', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await page.keyboard.press('r');
  await expect(page.getByTestId('notice')).toContainText('Rest pose set');
  await expect(page.getByTestId('stats')).toContainText('landmarks');
  await expect(page.getByTestId('stats')).toContainText('render cutout');
  const fps = Number((await page.getByTestId('fps').textContent())!.split(' ')[0]);
  expect(fps).toBeGreaterThan(3);
});
