/**
 * Perceptual retargeting live (seed 001): the rest pose is set on the astronaut's neutral still,
 * then the fake camera plays her calibration take (each canonical expression held in turn), Pip is
 * switched to the perceptual mode, and on the
 * drawn frames where the landmarker sees a smile the database entry Pip shows is a joy entry, where
 * it sees the brows raised with the mouth open a surprise entry. Switching to blend, to regressed
 * (seed 002's rig regressor: Pip grins while she smiles) and back to geometric works live. Judged
 * per drawn frame, never per second; nothing leaves the machine.
 */
import { expect, test, type Page } from '@playwright/test';
import { blendshapeIndex } from '../web/src/geometry/blendshapes';
import { PIP_RIG } from '../web/src/characters/mesh/stylised/rigs';
import path from 'node:path';
import { FIXTURES, framesProcessed, outsideRequests, untilWithinFrames, watchPage } from './helpers';

/** The astronaut's neutral face of the canonical fixture (the take's neutral, without head drift). */
const NEUTRAL_STILL = path.join(FIXTURES, 'canonical', 'astronaut', 'stills', 'neutral_i000_p0.png');

interface Sample {
  smile: number;
  browUp: number;
  jaw: number;
  mode: string | null;
  label: string | null;
  /** The frame's decided expression took part in the retrieval (a 'decision' pack, α > 0). */
  expressionUsed: boolean;
  /** Pip's two grin controls as the retarget pose gives them (mean). */
  grin: number;
}

/**
 * What the landmarker reads as the performer showing each expression (its own scores, not the
 * character's): joy, a smile well above the one she has at rest (the astronaut's photo smiles);
 * surprise, the brows raised with the mouth open (sadness and fear raise the brows, not the jaw).
 */
const showsExpression = (restSmile: number) => ({
  joy: (s: Sample) => s.smile > restSmile + 0.25 && s.jaw < 0.3,
  surprise: (s: Sample) => s.browUp > 0.4 && s.jaw > 0.25,
});
const MIN_FRAMES = 24;

async function sampleFrames(page: Page) {
  await page.evaluate(
    ({ smileL, smileR, browUp, jaw, grinL, grinR }) => {
      const w = window as unknown as { __samples: Sample[] };
      w.__samples = [];
      window.mimic!.onRendered((r) => {
        const m = document.querySelector('[data-testid="mesh-character"]');
        const bs = r.blendshapes;
        if (!bs || !m) return;
        w.__samples.push({
          smile: (bs[smileL] + bs[smileR]) / 2,
          browUp: bs[browUp],
          jaw: bs[jaw],
          mode: m.getAttribute('data-retarget-mode'),
          label: m.getAttribute('data-retarget-label'),
          expressionUsed: r.rig?.retarget?.expressionUsed === true,
          grin: r.rig?.retarget ? (r.rig.retarget.controls[grinL] + r.rig.retarget.controls[grinR]) / 2 : 0,
        });
      });
    },
    { smileL: blendshapeIndex('mouthSmileLeft'), smileR: blendshapeIndex('mouthSmileRight'), browUp: blendshapeIndex('browInnerUp'), jaw: blendshapeIndex('jawOpen'), grinL: PIP_RIG.controlIndex.grinL, grinR: PIP_RIG.controlIndex.grinR },
  );
}

const samples = (page: Page) => page.evaluate(() => (window as unknown as { __samples: Sample[] }).__samples);

test('Pip retargets the performer perceptually: joy and surprise land on entries of those expressions, modes switch live', async ({ page }, testInfo) => {
  test.setTimeout(600_000);
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await page.getByLabel('Mesh character').selectOption('pip');
  const mesh = page.getByTestId('mesh-character');
  await expect(mesh).toHaveAttribute('data-character', 'pip');
  // The neutral the performer's geometry is measured against: her neutral face, as a still (the
  // take holds each expression in turn, so no moment of it is known to be neutral in advance).
  await page.getByTestId('file-input').setInputFiles(NEUTRAL_STILL);
  await expect(page.getByTestId('face-count')).toHaveAttribute('data-count', '1');
  const framesAtRest = await framesProcessed(page);
  await untilWithinFrames(page, 'the neutral still tracked a few times', async () => (await framesProcessed(page)) >= framesAtRest + 5, 600);
  const restSmile = await page.evaluate(
    ([l, r]) => {
      const bs = (window.mimic!.lastResult() as { blendshapes: number[] | null }).blendshapes!;
      return (bs[l] + bs[r]) / 2;
    },
    [blendshapeIndex('mouthSmileLeft'), blendshapeIndex('mouthSmileRight')],
  );
  const SHOWS = showsExpression(restSmile);
  await page.keyboard.press('r');
  await expect(page.getByTestId('notice')).toContainText('Rest pose set');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');

  const picker = page.getByTestId('retarget');
  await expect(picker).toHaveAttribute('data-mode', 'geometric');
  await page.getByLabel('Retarget mode').selectOption('perceptual');
  await expect(picker).toHaveAttribute('data-state', 'ready');
  await expect(page.getByTestId('retarget-status')).toContainText('database entries');
  await sampleFrames(page);

  const perceptual = async () => (await samples(page)).filter((s) => s.mode === 'perceptual');
  const count = (xs: Sample[]) => ({ joy: xs.filter(SHOWS.joy).length, surprise: xs.filter(SHOWS.surprise).length });
  // The take loops every 16 s: wait for enough frames of both, in frames drawn, however slow the machine.
  await untilWithinFrames(page, 'smiles and surprises drawn in perceptual mode', async () => {
    const c = count(await perceptual());
    return c.joy >= MIN_FRAMES && c.surprise >= MIN_FRAMES;
  }, 3000);
  const drawn = await perceptual();
  const labelsOf = (xs: Sample[]) => xs.reduce<Record<string, number>>((o, s) => ({ ...o, [s.label ?? '?']: (o[s.label ?? '?'] ?? 0) + 1 }), {});
  for (const expression of ['joy', 'surprise'] as const) {
    const shown = drawn.filter(SHOWS[expression]);
    const labels = labelsOf(shown);
    testInfo.annotations.push({ type: expression, description: `${shown.length} frames (smile at rest ${restSmile.toFixed(2)}); entries shown by label: ${JSON.stringify(labels)}` });
    expect((labels[expression] ?? 0) / shown.length, `${expression}: share of frames whose entry is labelled ${expression} (${JSON.stringify(labels)})`).toBeGreaterThan(0.5);
  }
  // Every perceptual frame names the entry's expression; the performer's expression, as the app
  // decided it (the canonical network's), took part on nearly all (not before its first answer).
  expect(drawn.every((s) => s.label && s.label.length > 0)).toBe(true);
  const used = drawn.filter((s) => s.expressionUsed).length / drawn.length;
  testInfo.annotations.push({ type: 'expression used', description: `${(100 * used).toFixed(0)} % of ${drawn.length} perceptual frames` });
  expect(used, 'share of perceptual frames retrieved with the decided expression').toBeGreaterThan(0.9);

  // Blend, then regressed (seed 002's rig regressor), then geometric, live: the character follows on the next drawn frames.
  await page.getByLabel('Retarget mode').selectOption('blend');
  await expect(mesh).toHaveAttribute('data-retarget-mode', 'blend');
  await page.keyboard.press('g'); // G cycles: blend → regressed
  await expect(picker).toHaveAttribute('data-mode', 'regressed');
  await expect(picker).toHaveAttribute('data-state', 'ready');
  await expect(page.getByTestId('retarget-status')).toContainText('Rig regressor');
  await expect(mesh).toHaveAttribute('data-retarget-mode', 'regressed');
  // The regressor grins Pip when the performer smiles. (Not "more than when she does not": its
  // targets are §3.2's — the entries nearest by the decided expression first — and the canonical
  // network decides joy for most of this smiling photograph's take, so Pip grins often in it.)
  const regressedFrom = (await samples(page)).length;
  const regressed = async () => (await samples(page)).slice(regressedFrom).filter((s) => s.mode === 'regressed');
  await untilWithinFrames(page, 'smiles drawn in regressed mode', async () => (await regressed()).filter(SHOWS.joy).length >= MIN_FRAMES, 3000);
  const reg = await regressed();
  const meanGrin = (xs: Sample[]) => xs.reduce((t, s) => t + s.grin, 0) / Math.max(1, xs.length);
  const smiling = reg.filter(SHOWS.joy);
  const other = reg.filter((s) => !SHOWS.joy(s) && s.smile < restSmile + 0.1);
  testInfo.annotations.push({ type: 'regressed grin', description: `smiling ${meanGrin(smiling).toFixed(2)} (${smiling.length} frames), not smiling ${meanGrin(other).toFixed(2)} (${other.length})` });
  expect(meanGrin(smiling), 'Pip’s grin in regressed mode while the performer smiles').toBeGreaterThan(0.3);
  await page.keyboard.press('g'); // regressed → geometric
  await expect(picker).toHaveAttribute('data-mode', 'geometric');
  await expect(mesh).toHaveAttribute('data-retarget-mode', 'geometric');
  await expect(mesh).toHaveAttribute('data-retarget-entry', '-1');

  expect(outsideRequests(requests)).toEqual([]);
  expect(consoleErrors).toEqual([]);
});
