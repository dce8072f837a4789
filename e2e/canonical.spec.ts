/**
 * Canonical expressions out of the box: with no custom set, the face-api network (ONNX, in
 * onnxruntime-web, in its own worker) recognises the performer's smile — the generated
 * performance's astronaut smiles at rest — the seven bars and the plot update, and the cutout's
 * whole-face pose follows the recognised expression. Turning it off in the settings stops it.
 * The settings switch networks live: fer's mini-Xception, a user-trained CNN installed in the data
 * folder (listed by GET /api/canonical-models), and a damaged file, which only the panel notices.
 */
import { expect, test, type Page } from '@playwright/test';
import { createHash } from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';
import { outsideRequests, ROOT, untilWithinFrames, watchPage } from './helpers';

/**
 * Wait for the canonical panel to read `label`, judged in frames processed (the smoothing HMM
 * steps once a frame, so it needs the same frames on any machine), and for the cutout to follow.
 */
async function readsLabel(page: Page, label: string, withinFrames = 600) {
  const panel = page.getByTestId('canonical-panel');
  await untilWithinFrames(page, `the canonical panel reads ${label}`, async () => (await panel.getAttribute('data-label')) === label, withinFrames);
}

test('the canonical network recognises joy and drives the cutout pose, fully offline', async ({ page }) => {
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  const panel = page.getByTestId('canonical-panel');
  await readsLabel(page, 'joy');
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'joy');
  // The bar of the recognised expression is the longest.
  const widths = await panel.locator('.canonical-bar').evaluateAll((bars) => bars.map((b) => parseFloat((b as HTMLElement).style.width)));
  expect(widths.indexOf(Math.max(...widths))).toBe(4); // neutral, anger, disgust, fear, joy, …
  await expect(panel.getByTestId('probability-plot')).toBeVisible();
  const stages = await page.evaluate(() => window.mimic!.stats().stages as { stage: string; medianMs: number }[]);
  expect(stages.map((s) => s.stage)).toContain('canonical');

  // Off in the settings: no canonical results, the panel says so, the pose goes back to automatic,
  // and tracking goes on without a landmarker reload.
  await page.getByTestId('canonical-model').selectOption('off');
  await expect(page.getByTestId('canonical-status')).toContainText('Off');
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'auto');

  expect(outsideRequests(requests)).toEqual([]);
  expect(consoleErrors).toEqual([]);
});

test('with the rest pose set, the face at rest counts as neutral for the canonical poses', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  const panel = page.getByTestId('canonical-panel');
  await readsLabel(page, 'joy');
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'joy');
  await page.keyboard.press('r');
  await expect(page.getByTestId('notice')).toContainText('Rest pose set');
  // The network still reads joy; the cutout goes back to the automatic rig.
  await expect(panel).toHaveAttribute('data-label', 'joy');
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'auto');
});

/** Put a network and its sidecar where `python -m training.cnn.export --install` would (the server's data folder). */
function installUserModel(id: string, name: string, onnx: Buffer) {
  const dir = path.join(process.env.MIMIC_E2E_DATA_DIR!, 'canonical-models');
  fs.mkdirSync(dir, { recursive: true });
  fs.writeFileSync(path.join(dir, `${id}.onnx`), onnx);
  const sidecar = {
    format: 'mimic.canonical-model', version: 1, id, name, file: `${id}.onnx`, sha256: createHash('sha256').update(onnx).digest('hex'),
    labels: ['anger', 'disgust', 'fear', 'joy', 'neutral', 'sadness', 'surprise'], output: 'probabilities',
    input: { name: 'image', shape: ['batch', 1, 100, 100], layout: 'NCHW', range: 'grey / 255', crop: 'aligned' },
  };
  fs.writeFileSync(path.join(dir, `${id}.onnx.json`), JSON.stringify(sidecar));
}

/** The seven bar widths move while the network runs (it runs on every few frames: judged in frames). */
async function barsMove(page: Page) {
  const panel = page.getByTestId('canonical-panel');
  const read = () => panel.locator('.canonical-bar').evaluateAll((bars) => bars.map((b) => (b as HTMLElement).style.width).join(','));
  const first = await read();
  try {
    await untilWithinFrames(page, 'the canonical bars move', async () => (await read()) !== first, 120);
    return true;
  } catch {
    return false;
  }
}

test('settings switch the canonical network: fer, a user-trained CNN, and a broken file that only the panel notices', async ({ page }) => {
  // The tiny CNN that `python -m training.cnn.export` wrote into its test vectors, and a damaged copy.
  const tiny = Buffer.from((JSON.parse(fs.readFileSync(path.join(ROOT, 'tests/vectors/cnn_tiny.v1.json'), 'utf8')) as { model_onnx_b64: string }).model_onnx_b64, 'base64');
  installUserModel('tiny', 'Tiny CNN', tiny);
  installUserModel('broken', 'Broken CNN', tiny.subarray(0, 2000));
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  const panel = page.getByTestId('canonical-panel');
  await expect(panel).toHaveAttribute('data-model', 'face-expression');
  await readsLabel(page, 'joy');

  await page.getByTestId('canonical-model').selectOption('fer');
  await expect(panel).toHaveAttribute('data-model', 'fer');
  await expect(page.getByTestId('canonical-status')).toHaveCount(0, { timeout: 120_000 }); // loaded, no message
  expect(await barsMove(page)).toBe(true);
  // fer reads the smiling astronaut too (its model card: happy 0.91 on this face).
  await readsLabel(page, 'joy');

  await expect(page.getByTestId('canonical-model').locator('option[value="user:tiny"]')).toHaveText('Tiny CNN (yours)');
  await page.getByTestId('canonical-model').selectOption('user:tiny');
  await expect(panel).toHaveAttribute('data-model', 'tiny');
  expect(await barsMove(page)).toBe(true);

  await page.getByTestId('canonical-model').selectOption('user:broken');
  await expect(page.getByTestId('canonical-status')).toContainText('not a model onnxruntime can load', { timeout: 120_000 });
  // The landmarker and the characters go on.
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  const before = await page.evaluate(() => window.mimic!.stats().framesProcessed as number);
  await expect.poll(() => page.evaluate(() => window.mimic!.stats().framesProcessed as number), { timeout: 120_000 }).toBeGreaterThan(before + 10);

  expect(outsideRequests(requests)).toEqual([]);
  expect(consoleErrors).toEqual([]);
});

/** A hand-made two-label model on eq5 + cnn (the document format the server writes): smile when cnn[0] is high. */
function cnnModel() {
  const n = 10 + 256;
  const w = new Array(n).fill(0);
  w[10] = 1;
  return {
    format: 'mimic.expression-model', version: 1, labels: ['neutral', 'smile'], featureSchema: 'v1:eq5+cnn', featureCount: n,
    standardisation: { mean: new Array(n).fill(0), std: new Array(n).fill(1) },
    ensembles: { neutral: { svms: [{ w: w.map((v) => -v), b: 0 }], weights: [1] }, smile: { svms: [{ w, b: 0 }], weights: [1] } },
    hmm: { params: { neutralStay: 0.8, neutralLeave: 0.2, expressionStay: 0.9, expressionSwitch: 0.1 }, thresholds: { smile: 0.5 }, temperature: 1 },
    beta: 0.01, trainedWith: {},
  };
}

test("a set that reads CNN features keeps face-api's network running, whatever the setting", async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  const panel = page.getByTestId('canonical-panel');
  await readsLabel(page, 'joy');
  await page.getByTestId('canonical-model').selectOption('fer');
  await expect(panel).toHaveAttribute('data-model', 'fer');

  const reply = await page.evaluate((doc) => window.mimic!.setExpressionModel(doc), cnnModel());
  expect(reply.ok, reply.message).toBe(true);
  // Not paused (a handcrafted-only set pauses it), and face-api's network, the embedding's source, runs instead of fer.
  await expect(panel).toHaveAttribute('data-model', 'face-expression');
  await expect(page.getByTestId('canonical-status')).toContainText('reads CNN features');
  await page.evaluate(() => window.mimic!.resetStats());
  await expect.poll(() => page.evaluate(() => window.mimic!.recognitionStats().recognisedFrames), { timeout: 120_000 }).toBeGreaterThan(10);
  const last = await page.evaluate(() => window.mimic!.lastResult() as { features: { ok: boolean; blocks: Record<string, number[]> } });
  expect(last.features.ok).toBe(true);
  expect(last.features.blocks.cnn).toHaveLength(256);

  // Without the set, the setting's network comes back.
  await page.evaluate(() => window.mimic!.setExpressionModel(null));
  await expect(panel).toHaveAttribute('data-model', 'fer');
  await expect(page.getByTestId('canonical-status')).toHaveCount(0);
});
