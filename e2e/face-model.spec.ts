/**
 * The semantic face (seed 003) in the real app with the generated performance as the webcam: the
 * mesh character decodes the live landmarks (jaw open vs neutral intervals), the identity panel
 * changes the face (sample, interpolate, exaggerate, sliders), the VAE-vs-linear sweep runs, and
 * face data is recorded with consent, listed, used as "my face" and deleted. Fully offline.
 */
import { expect, test, type Page, type TestInfo } from '@playwright/test';
import fs from 'node:fs';
import { attachPng, coverage, outsideRequests, watchPage } from './helpers';

interface Sample { timestampMs: number; jawBlendshape: number | null; lipGapMm: number }

const face = (page: Page) => page.getByTestId('mesh-character');

/** The semantic face's debug attributes now. */
async function faceState(page: Page) {
  return face(page).evaluate((el) => ({
    hash: el.getAttribute('data-vertex-hash') ?? '',
    jaw: Number(el.getAttribute('data-jaw-open')),
    widthCm: Number(el.getAttribute('data-width-cm')),
    heightCm: Number(el.getAttribute('data-height-cm')),
  }));
}

/** Wait until the face shows a mesh other than `hash`, and holds it, and return its state. */
async function changedFrom(page: Page, hash: string) {
  await expect(face(page)).not.toHaveAttribute('data-vertex-hash', hash, { timeout: 60_000 });
  return settled(page);
}

/** The face's state once two reads 300 ms apart agree: a decode in flight (latest wins) has landed. */
async function settled(page: Page) {
  let prev = await faceState(page);
  for (;;) {
    await page.waitForTimeout(300);
    const now = await faceState(page);
    if (now.hash === prev.hash) return now;
    prev = now;
  }
}

async function setRange(page: Page, testId: string, value: number) {
  await page.getByTestId(testId).evaluate((el, v) => {
    const input = el as HTMLInputElement;
    // React listens to the native setter + input event, as a user's drag produces.
    Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value')!.set!.call(input, String(v));
    input.dispatchEvent(new Event('input', { bubbles: true }));
  }, value);
}

/** Attach a screenshot and keep it next to the test's other output. */
async function keep(testInfo: TestInfo, name: string, png: Buffer) {
  fs.writeFileSync(testInfo.outputPath(name), png);
  await attachPng(testInfo, name, png);
}

test.setTimeout(1_200_000);

test('semantic face: live landmarks, identity panel, demos, face data with consent', async ({ page }, testInfo) => {
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'idle');
  await page.getByTestId('canonical-model').selectOption('off');
  await page.getByLabel('Mesh character').selectOption('semantic-face');
  await expect(face(page)).toHaveAttribute('data-character', 'semantic-face');
  await expect(face(page)).toHaveAttribute('data-webgl', 'ok');
  await expect(face(page), 'the model loads from this machine').toHaveAttribute('data-mesh', 'ready', { timeout: 180_000 });
  const restShot = await face(page).screenshot();
  await keep(testInfo, 'semantic-face-rest.png', restShot);
  expect(coverage(restShot), 'the face covers part of its panel').toBeGreaterThan(0.05);

  // --- Live: the performer's open jaw opens the decoded jaw; at rest it closes. ------------------
  // Judged per drawn frame against the landmarker's own jawOpen score (raw tracking, not the
  // character under test), until enough frames of each state were drawn: no clock, no frame rate.
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(face(page)).toHaveAttribute('data-expression-from', 'landmarks');
  // The face decodes in a worker of its own and skips frames when busy: pair each decoded mesh
  // (data-rig-ms: the frame it came from) with that frame's own jawOpen score.
  await page.evaluate(() => {
    const w = window as unknown as { __jaw: Record<string, number>; __samples: Sample[] };
    w.__jaw = {};
    w.__samples = [];
    let lastRigMs = '';
    window.mimic!.onRendered((r) => {
      if (r.blendshapes) w.__jaw[String(r.timestampMs)] = r.blendshapes[25];
      const m = document.querySelector('[data-testid="mesh-character"]');
      const rigMs = m?.getAttribute('data-rig-ms') ?? '';
      if (!rigMs || rigMs === lastRigMs || !(rigMs in w.__jaw)) return;
      lastRigMs = rigMs;
      w.__samples.push({ timestampMs: Number(rigMs), jawBlendshape: w.__jaw[rigMs], lipGapMm: Number(m?.getAttribute('data-lip-gap-mm') ?? 'NaN') });
    });
  });
  const tracked = async () => (await page.evaluate(() => (window as unknown as { __samples: Sample[] }).__samples)).filter((s) => s.jawBlendshape !== null && Number.isFinite(s.lipGapMm));
  let openShot: Buffer | null = null;
  const deadline = Date.now() + 240_000;
  for (;;) {
    const jaw = await page.evaluate(() => (window.mimic!.lastResult() as { blendshapes: number[] | null } | null)?.blendshapes?.[25] ?? 0);
    if (!openShot && jaw > 0.4) openShot = await face(page).screenshot();
    const t = await tracked();
    const nOpen = t.filter((s) => s.jawBlendshape! > 0.3).length;
    const nRest = t.filter((s) => s.jawBlendshape! < 0.05).length;
    if (openShot && nOpen > 5 && nRest > 5) break;
    expect(Date.now() < deadline, `frames drawn with the jaw open / at rest: ${nOpen} / ${nRest}, open screenshot ${!!openShot}`).toBe(true);
    await page.waitForTimeout(100);
  }
  const samples = await page.evaluate(() => (window as unknown as { __samples: Sample[] }).__samples);
  fs.writeFileSync(testInfo.outputPath('samples.json'), JSON.stringify(samples));
  await testInfo.attach('samples.json', { path: testInfo.outputPath('samples.json'), contentType: 'application/json' });
  // The performance opens the jaw to a score of ~0.5, which the face model's rig renders as a
  // ~3-4 mm wider lip gap (measured: median 0.08 vs 0.06 of the face height, correlation 0.7).
  const all = await tracked();
  const open = all.filter((s) => s.jawBlendshape! > 0.3);
  const rest = all.filter((s) => s.jawBlendshape! < 0.05);
  const median = (xs: number[]) => xs.slice().sort((a, b) => a - b)[Math.floor(xs.length / 2)];
  const openGap = median(open.map((s) => s.lipGapMm));
  const restGap = median(rest.map((s) => s.lipGapMm));
  const mean = (xs: number[]) => xs.reduce((a, b) => a + b, 0) / xs.length;
  const [mj, mg] = [mean(all.map((s) => s.jawBlendshape!)), mean(all.map((s) => s.lipGapMm))];
  const cov = mean(all.map((s) => (s.jawBlendshape! - mj) * (s.lipGapMm - mg)));
  const corr = cov / Math.sqrt(mean(all.map((s) => (s.jawBlendshape! - mj) ** 2)) * mean(all.map((s) => (s.lipGapMm - mg) ** 2)));
  testInfo.annotations.push({ type: 'semantic jaw', description: `lip gap open ${openGap} mm vs rest ${restGap} mm, correlation with jawOpen ${corr.toFixed(2)}` });
  expect(openGap - restGap, `decoded lip gap: open ${openGap} mm vs rest ${restGap} mm`).toBeGreaterThan(1.5);
  expect(corr, 'the decoded lip gap follows the performer\'s jaw').toBeGreaterThan(0.4);
  expect(openShot, 'a screenshot with the jaw open').toBeTruthy();
  await keep(testInfo, 'semantic-face-open.png', openShot!);

  // --- Identity panel, on the sliders so the face holds still between changes. -------------------
  await page.getByTestId('identity-details').locator('summary').click();
  await expect(page.getByTestId('face-model-status')).toHaveAttribute('data-state', 'ready');
  await page.getByTestId('drive-sliders').check();
  await expect(face(page)).toHaveAttribute('data-drive', 'sliders');
  const s1 = await settled(page);
  await page.getByTestId('identity-a').selectOption('sample:2');
  const s2 = await changedFrom(page, s1.hash);
  await page.getByTestId('identity-b').selectOption('sample:3');
  await setRange(page, 'identity-blend', 1);
  const s3 = await changedFrom(page, s2.hash);
  await setRange(page, 'identity-blend', 0.5);
  const sHalf = await changedFrom(page, s3.hash);
  expect(sHalf.hash).not.toBe(s2.hash);
  await setRange(page, 'identity-exaggeration', 2.5);
  const sBig = await changedFrom(page, sHalf.hash);
  await setRange(page, 'identity-exaggeration', 0);
  const sMean = await changedFrom(page, sBig.hash);
  // Exaggeration moves the face away from the mean face: its shape changes measurably.
  expect(Math.abs(sBig.widthCm - sMean.widthCm) + Math.abs(sBig.heightCm - sMean.heightCm), 'bounding box ×2.5 vs mean').toBeGreaterThan(0.05);
  await setRange(page, 'identity-exaggeration', 1);
  await changedFrom(page, sMean.hash);
  await page.getByTestId('identity-random').click();
  await expect(page.getByTestId('identity-a')).toHaveValue('sample:1001');
  const sRandom = await faceState(page);
  await setRange(page, 'bs-slider-jawOpen', 1);
  const sJaw = await changedFrom(page, sRandom.hash);
  expect(sJaw.jaw, 'jawOpen slider opens the jaw').toBeGreaterThan(sRandom.jaw + 0.05);
  await keep(testInfo, 'identity-panel.png', await page.getByTestId('identity-panel').screenshot());
  await keep(testInfo, 'semantic-face-sliders-jaw.png', await face(page).screenshot());
  await page.getByTestId('sliders-reset').click();
  await changedFrom(page, sJaw.hash);

  // --- Demos: the sweep plays and both models render side by side. --------------------------------
  await page.getByTestId('demos-details').locator('summary').click();
  const demos = page.getByTestId('face-model-demos');
  await expect(page.getByTestId('demo-numbers')).toContainText('VAE vs linear');
  await expect(page.getByTestId('face-preview-vae')).toHaveAttribute('data-webgl', 'ok');
  await expect(page.getByTestId('face-preview-linear')).toHaveAttribute('data-webgl', 'ok');
  await page.getByTestId('sweep-play').click();
  const v0 = await demos.getAttribute('data-value');
  const h0 = await demos.getAttribute('data-vae-hash');
  await expect(demos).not.toHaveAttribute('data-value', v0!);
  await expect(demos).not.toHaveAttribute('data-vae-hash', h0!);
  await page.getByTestId('sweep-play').click();
  await setRange(page, 'sweep-value', 2.5);
  await expect(page.getByTestId('demo-numbers')).toContainText('jawOpen = 2.50');
  await keep(testInfo, 'sweep-jawOpen-2.5.png', await demos.screenshot());
  await page.getByTestId('demo-select').selectOption('superposition');
  await expect(page.getByTestId('demo-numbers')).toContainText('mouth width');
  await page.getByTestId('demo-select').selectOption('interpolation');
  await expect(page.getByTestId('demo-numbers')).toContainText('code blend vs mesh blend');
  await keep(testInfo, 'demos.png', await demos.screenshot());
  await page.getByTestId('demos-details').locator('summary').click();

  // --- Record face data: consent, a guided session from the camera, list, use, delete. ----------
  await page.getByTestId('drive-live').check();
  await page.getByTestId('face-data-details').locator('summary').click();
  const panel = page.getByTestId('face-data-panel');
  await expect(page.getByTestId('face-data-consent')).toContainText('Nothing is sent anywhere else');
  await page.getByTestId('face-data-name').fill('E2E Performer');
  await expect(page.getByTestId('face-data-register')).toBeDisabled();
  await page.getByTestId('face-data-agree').check();
  await page.getByTestId('face-data-register').click();
  await page.getByTestId('face-data-record').click();
  await expect(panel).toHaveAttribute('data-phase', 'countdown');
  await expect(page.getByTestId('face-data-progress')).toHaveAttribute('data-expression', 'jaw open', { timeout: 120_000 });
  // 19 s of prompts here; on a slow machine each step holds until it has its frames.
  await expect(panel).toHaveAttribute('data-phase', 'idle', { timeout: 600_000 });
  await expect(page.getByTestId('face-data-error')).toHaveCount(0);
  await expect(page.getByTestId('face-data-log')).toContainText('recorded.');
  const sessionRow = page.getByTestId('face-data-session');
  await expect(sessionRow).toHaveCount(1);
  expect(Number(await sessionRow.getAttribute('data-frames')), 'frames stored').toBeGreaterThan(30);
  await expect(sessionRow).toContainText('neutral');
  await keep(testInfo, 'face-data-panel.png', await panel.screenshot());

  await page.getByTestId('drive-sliders').check();
  const before = await settled(page);
  await page.getByTestId('face-data-use').click();
  await expect(page.getByTestId('face-data-use')).toHaveText('In use');
  const sessionId = await sessionRow.getAttribute('data-session-id');
  await expect(page.getByTestId('identity-a')).toHaveValue(`face:${sessionId}`);
  await changedFrom(page, before.hash);

  await page.getByTestId('face-data-delete-session').click();
  await page.getByTestId('face-data-confirm-delete').click();
  await expect(sessionRow).toHaveCount(0);
  await expect(page.getByTestId('identity-a')).toHaveValue('sample:1');
  await page.getByTestId('face-data-delete-performer').click();
  await page.getByTestId('face-data-confirm-delete').click();
  await expect(page.getByTestId('face-data-consent')).toBeVisible();
  const left = await page.evaluate(async () => (await fetch('/api/face-data/performers')).json());
  expect(left, 'nothing of the performer is left on the server').toEqual([]);

  expect(outsideRequests(requests)).toEqual([]);
  expect(requests.some((u) => u.includes('/models/face/decoder.onnx'))).toBe(true);
  expect(consoleErrors).toEqual([]);
});

test('without the model files the semantic face says so and nothing crashes', async ({ page }) => {
  const { consoleErrors } = watchPage(page);
  await page.route('**/models/face/vae.json', (r) => r.fulfill({ status: 404, body: 'not found' }));
  await page.goto('/');
  await page.getByLabel('Mesh character').selectOption('semantic-face');
  await expect(face(page)).toHaveAttribute('data-mesh', 'missing');
  await expect(page.getByTestId('mesh-error')).toContainText('vae.json is missing');
  await page.getByTestId('identity-details').locator('summary').click();
  await expect(page.getByTestId('face-model-status')).toHaveAttribute('data-state', 'unavailable');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(face(page)).toHaveAttribute('data-mesh', 'missing');
  // The browser logs the 404 itself; nothing else may complain.
  expect(consoleErrors.filter((e) => !/404|Failed to load resource/.test(e))).toEqual([]);
});
