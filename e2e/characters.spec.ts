/**
 * The stylised mesh characters (Pip, Grumbold, Fennick: their own artist-named rigs, not the 52
 * ARKit names) follow the live face through their geometric mapping: each draws in WebGL, opens
 * its jaw control on the frames where the landmarker sees the performer's jaw open and keeps it
 * shut at rest, and its pixels change with it. Judged per drawn frame, never per second.
 */
import { expect, test, type Page } from '@playwright/test';
import { attachPng, coverage, diffRatio, outsideRequests, waitForRestingFace, watchPage } from './helpers';

/** BLENDSHAPE_NAMES index of jawOpen (web/src/geometry/blendshapes.ts). */
const JAW_OPEN = 25;
/** The landmarker's jawOpen that counts as open / closed (as in live.spec.ts). */
const JAW_OPEN_SEEN = 0.25;
const JAW_CLOSED = 0.05;
/** The character's jaw control that counts as open. */
const CHARACTER_OPEN = 0.18;
const MIN_FRAMES = 4;
const STYLISED = ['pip', 'grumbold', 'fennick'] as const;

interface Sample {
  character: string | null;
  jawBlendshape: number | null;
  characterJaw: number;
}

/** Start recording, per drawn frame, the landmarker's jawOpen beside the mesh character's jaw control. */
async function sampleFrames(page: Page) {
  await page.evaluate((jawIndex) => {
    const w = window as unknown as { __samples: Sample[] };
    w.__samples = [];
    window.mimic!.onRendered((r) => {
      const m = document.querySelector('[data-testid="mesh-character"]');
      w.__samples.push({
        character: m?.getAttribute('data-character') ?? null,
        jawBlendshape: r.blendshapes ? r.blendshapes[jawIndex] : null,
        characterJaw: Number(m?.getAttribute('data-jaw-open') ?? 'NaN'),
      });
    });
  }, JAW_OPEN);
}

const samplesOf = (page: Page, id: string) =>
  page.evaluate((c) => (window as unknown as { __samples: Sample[] }).__samples.filter((s) => s.character === c), id);

test('the stylised characters follow the live face through their own rigs', async ({ page }, testInfo) => {
  test.setTimeout(600_000);
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await page.getByTestId('canonical-model').selectOption('off');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('face-count')).toHaveAttribute('data-count', '1');
  await waitForRestingFace(page);
  await page.keyboard.press('r');
  await expect(page.getByTestId('notice')).toContainText('Rest pose set');
  await sampleFrames(page);

  const mesh = page.getByTestId('mesh-character');
  for (const id of STYLISED) {
    await page.getByLabel('Mesh character').selectOption(id);
    await expect(mesh).toHaveAttribute('data-character', id);
    await expect(mesh).toHaveAttribute('data-webgl', 'ok');
    let openShot: Buffer | null = null;
    let restShot: Buffer | null = null;
    const deadline = Date.now() + 180_000;
    for (;;) {
      const s = await samplesOf(page, id);
      const open = s.filter((x) => x.jawBlendshape !== null && x.jawBlendshape > JAW_OPEN_SEEN);
      const closed = s.filter((x) => x.jawBlendshape !== null && x.jawBlendshape < JAW_CLOSED);
      const jaw = Number(await mesh.getAttribute('data-jaw-open'));
      if (!openShot && jaw > 0.3) openShot = await mesh.screenshot();
      if (!restShot && jaw < 0.03 && closed.length > 0) restShot = await mesh.screenshot();
      if (openShot && restShot && open.length >= MIN_FRAMES && closed.length >= MIN_FRAMES) break;
      expect(Date.now() < deadline, `${id}: frames drawn with the jaw open / closed ${open.length} / ${closed.length}, screenshots ${!!openShot} / ${!!restShot}`).toBe(true);
      await page.waitForTimeout(100);
    }
    const s = await samplesOf(page, id);
    const open = s.filter((x) => x.jawBlendshape !== null && x.jawBlendshape > JAW_OPEN_SEEN);
    const closed = s.filter((x) => x.jawBlendshape !== null && x.jawBlendshape < JAW_CLOSED);
    const share = (xs: Sample[], ok: (x: Sample) => boolean) => xs.filter(ok).length / xs.length;
    testInfo.annotations.push({ type: id, description: `${s.length} drawn, ${open.length} open, ${closed.length} closed` });
    expect(share(open, (x) => x.characterJaw > CHARACTER_OPEN), `${id}: jaw control open while the performer's jaw is`).toBeGreaterThan(0.5);
    expect(share(closed, (x) => x.characterJaw < 0.15), `${id}: jaw control shut at rest`).toBeGreaterThan(0.7);
    await attachPng(testInfo, `${id}-open.png`, openShot!);
    await attachPng(testInfo, `${id}-rest.png`, restShot!);
    expect(coverage(restShot!), `${id} covers part of its panel`).toBeGreaterThan(0.05);
    expect(diffRatio(openShot!, restShot!).ratio, `${id}: pixels changed by the open jaw`).toBeGreaterThan(0.002);
  }

  expect(outsideRequests(requests)).toEqual([]);
  expect(consoleErrors).toEqual([]);
});
