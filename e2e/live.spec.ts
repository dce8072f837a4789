/**
 * The main flow with the generated performance as the webcam: the page loads offline, finds the
 * face, and both characters open their jaw on the frames where the landmarker sees the
 * performer's jaw open and close it at rest. Judged per drawn frame, never per second, so it holds
 * on a machine of any speed (the landmarker against the ground-truth intervals is batch.spec.ts).
 */
import { expect, test } from '@playwright/test';
import fs from 'node:fs';
import { attachPng, coverage, diffRatio, outsideRequests, waitForRestingFace, watchPage } from './helpers';

/** BLENDSHAPE_NAMES index of jawOpen (web/src/geometry/blendshapes.ts). */
const JAW_OPEN = 25;
/**
 * The landmarker's jawOpen above which the performer's jaw counts as open (the training take's
 * full-intensity jaw-open reads ~0.48; 0.75 intensity would read ~0.29), below which as closed.
 */
const JAW_OPEN_SEEN = 0.25;
const JAW_CLOSED = 0.05;
/** A character's jaw channel (0..1) that counts as open: the cutout's mouth artwork opens at 0.22. */
const CHARACTER_OPEN = 0.18;
/** Drawn frames of each state before judging. */
const MIN_FRAMES = 6;

interface Sample {
  timestampMs: number;
  jawBlendshape: number | null;
  cutoutMouth: string | null;
  cutoutJaw: number;
  meshJaw: number;
}

test('live puppeteering from the fake camera, fully offline', async ({ page }, testInfo) => {
  test.setTimeout(300_000);
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'idle');

  // Mochi, the morph-target character: its jawOpen morph is what we watch.
  await page.getByLabel('Mesh character').selectOption('mochi');
  // This test follows the continuous rig; the canonical network's whole-face poses (which pin the
  // mouth artwork, e.g. surprise) are covered by canonical.spec.ts.
  await page.getByTestId('canonical-model').selectOption('off');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(page.getByTestId('face-count')).toHaveAttribute('data-count', '1');
  // Take a relaxed face as the rest pose, as a performer would, so that only changes from it drive
  // the characters: wait until the landmarker itself sees the face at rest (the clip loops a
  // performance), then press R.
  await waitForRestingFace(page);
  await page.keyboard.press('r');
  await expect(page.getByTestId('notice')).toContainText('Rest pose set');

  const cutout = page.getByTestId('cutout-character');
  const mesh = page.getByTestId('mesh-character');
  await expect(cutout).toBeVisible();
  await expect(mesh).toHaveAttribute('data-webgl', 'ok');

  // Pair, frame by frame, what the landmarker saw (its own jawOpen score: raw tracking, not the
  // characters under test) with what the characters drew for that very result. No clock and no
  // frame rate enters the judgement: a slow machine only takes longer to collect the frames.
  await page.evaluate((jawIndex) => {
    const w = window as unknown as { __samples: Sample[] };
    w.__samples = [];
    window.mimic!.onRendered((r) => {
      const c = document.querySelector('[data-testid="cutout-character"]');
      const m = document.querySelector('[data-testid="mesh-character"]');
      w.__samples.push({
        timestampMs: r.timestampMs,
        jawBlendshape: r.blendshapes ? r.blendshapes[jawIndex] : null,
        cutoutMouth: c?.getAttribute('data-mouth') ?? null,
        cutoutJaw: Number(c?.getAttribute('data-jaw-open') ?? 'NaN'),
        meshJaw: Number(m?.getAttribute('data-jaw-open') ?? 'NaN'),
      });
    });
  }, JAW_OPEN);
  const counts = () =>
    page.evaluate(
      ({ open, closed }) => {
        const s = (window as unknown as { __samples: Sample[] }).__samples;
        return {
          open: s.filter((x) => x.jawBlendshape !== null && x.jawBlendshape > open).length,
          closed: s.filter((x) => x.jawBlendshape !== null && x.jawBlendshape < closed).length,
        };
      },
      { open: JAW_OPEN_SEEN, closed: JAW_CLOSED },
    );
  // Keep one screenshot of each character with the jaw clearly open and one clearly at rest,
  // until enough frames of each state were drawn (the clip loops; a slow machine sees more loops).
  let openShot: Buffer | null = null;
  let restShot: Buffer | null = null;
  let meshOpenShot: Buffer | null = null;
  let meshRestShot: Buffer | null = null;
  const deadline = Date.now() + 240_000;
  for (;;) {
    const { cutoutJaw, rigJaw } = await page.evaluate(() => {
      const c = document.querySelector('[data-testid="cutout-character"]');
      const r = window.mimic!.lastResult() as { rig: { jawOpen: number } | null } | null;
      return { cutoutJaw: Number(c?.getAttribute('data-jaw-open') ?? 'NaN'), rigJaw: r?.rig?.jawOpen ?? 1 };
    });
    if (!openShot && cutoutJaw > 0.3) {
      openShot = await cutout.screenshot();
      meshOpenShot = await mesh.screenshot();
    }
    if (!restShot && cutoutJaw < 0.05 && rigJaw < 0.05) {
      restShot = await cutout.screenshot();
      meshRestShot = await mesh.screenshot();
    }
    const n = await counts();
    if (openShot && restShot && n.open >= MIN_FRAMES && n.closed >= MIN_FRAMES) break;
    expect(Date.now() < deadline, `frames drawn with the jaw open / closed: ${n.open} / ${n.closed} (want ${MIN_FRAMES} each), screenshots open ${!!openShot}, rest ${!!restShot}`).toBe(true);
    await page.waitForTimeout(100);
  }
  const samples = await page.evaluate(() => (window as unknown as { __samples: Sample[] }).__samples);
  fs.writeFileSync(testInfo.outputPath('samples.json'), JSON.stringify(samples, null, 1));
  await testInfo.attach('samples.json', { path: testInfo.outputPath('samples.json'), contentType: 'application/json' });

  // The characters follow the performer: mouth open (artwork and jaw) on the frames the landmarker
  // saw open, closed on the frames it saw closed. The One Euro filter lags a little behind a
  // fast change, hence majorities rather than every frame.
  const open = samples.filter((x) => x.jawBlendshape !== null && x.jawBlendshape > JAW_OPEN_SEEN);
  const closed = samples.filter((x) => x.jawBlendshape !== null && x.jawBlendshape < JAW_CLOSED);
  const share = (xs: Sample[], ok: (x: Sample) => boolean) => xs.filter(ok).length / xs.length;
  testInfo.annotations.push({ type: 'frames', description: `${samples.length} drawn, ${open.length} open, ${closed.length} closed` });
  expect(share(open, (x) => (x.cutoutMouth === 'open' || x.cutoutMouth === 'wide') && x.cutoutJaw > CHARACTER_OPEN), 'cutout mouth open while the jaw is open').toBeGreaterThan(0.5);
  expect(share(open, (x) => x.meshJaw > CHARACTER_OPEN), 'mesh jawOpen morph while the jaw is open').toBeGreaterThan(0.5);
  expect(share(closed, (x) => x.cutoutMouth === 'closed' && x.cutoutJaw < 0.15 && x.meshJaw < 0.15), 'jaw closed on both characters at rest').toBeGreaterThan(0.7);

  // Pixels: both characters draw something, and opening the jaw visibly changes them.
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
  // The frame rate shown is the pipeline's own measurement: whatever this machine manages, it is a
  // positive number and frames keep being processed.
  await expect.poll(async () => Number((await page.getByTestId('fps').textContent())!.split(' ')[0])).toBeGreaterThan(0);
  const before = await page.evaluate(() => window.mimic!.stats().framesProcessed);
  await expect.poll(() => page.evaluate(() => window.mimic!.stats().framesProcessed), { timeout: 60_000 }).toBeGreaterThan(before + 3);
});
