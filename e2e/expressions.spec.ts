/**
 * Custom expressions end to end, as a performer does it: create a set, teach it each expression
 * from a 1.5 s clip of the generated performance (uploaded), record one take from the camera with
 * the countdown (then delete it, undo, delete the expression), train on the server with progress,
 * watch the live label follow the performance on the fake camera while the cutout swaps to the
 * bound artwork, reload (set and model come back), export the set and import it again.
 */
import { expect, test, type Page, type TestInfo } from '@playwright/test';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { framesProcessed, groundTruth, outsideRequests, pairDrawnWithTake, recordTakeWatchingExpressions, ROOT, takeInfo, takeVideo, watchPage, type DrawnFrame } from './helpers';

const TRAIN_S = 1.5;
/** The performance the trained set must recognise (a test take: other intensities and speeds than it learnt from), played as a video file. */
const LIVE_TAKE = 'test1';

function ffmpeg(): string {
  const r = spawnSync(path.join(ROOT, '.venv', 'bin', 'python'), ['-c', 'import imageio_ffmpeg; print(imageio_ffmpeg.get_ffmpeg_exe())'], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`imageio-ffmpeg missing: ${r.stderr}`);
  return r.stdout.trim();
}

/** One 1.5 s training clip per expression from the training take, as the eval manifest picks them (centred on the hold). */
function trainingClips(dir: string): Record<string, string> {
  const segments: Record<string, number> = { neutral: 0 };
  for (const g of groundTruth('train')) {
    if (!(g.label in segments)) segments[g.label] = (g.startS + g.endS) / 2 - TRAIN_S / 2;
  }
  const bin = ffmpeg();
  const out: Record<string, string> = {};
  for (const [label, start] of Object.entries(segments)) {
    const file = path.join(dir, `${label}.mp4`);
    const r = spawnSync(bin, ['-y', '-loglevel', 'error', '-ss', start.toFixed(3), '-i', takeVideo('train'), '-t', String(TRAIN_S), '-an', '-c:v', 'libx264', '-pix_fmt', 'yuv420p', file]);
    if (r.status !== 0) throw new Error(`ffmpeg failed for ${label}: ${r.stderr}`);
    out[label] = file;
  }
  return out;
}

/** The new-set form shows by itself when there is no set yet, behind "New…" otherwise. */
async function newSet(page: Page, name: string, features?: string) {
  await expect(page.getByTestId('expressions-panel')).toHaveAttribute('data-loaded', 'true');
  const toggle = page.getByTestId('new-set-toggle');
  if (await toggle.isVisible()) await toggle.click();
  await page.getByTestId('new-set-name').fill(name);
  if (features) await page.getByTestId('new-set-features').selectOption(features);
  await page.getByTestId('create-set').click();
}

/** Frames a take must hold for the agreement check (a count: the same proof on any machine). */
const AGREEMENT_FRAMES = 45;

/**
 * Record a take while watching every drawn frame, then check that the three places a performer
 * reads the expression agree frame by frame: the plot's label, the take's recorded label, and the
 * cutout's pose (one pose per label). Returns the decision's sources seen on the paired frames.
 */
async function expectOneExpressionEverywhere(page: Page, testInfo: TestInfo, name: string): Promise<string[]> {
  const { drawn, take } = await recordTakeWatchingExpressions(page, AGREEMENT_FRAMES);
  const pairs = pairDrawnWithTake(drawn, take).filter((p) => p.drawn.source === 'custom' || p.drawn.source === 'blend');
  testInfo.attach(`${name}-agreement.json`, { body: JSON.stringify({ drawn: drawn.length, stored: take.frames.length, paired: pairs.length, pairs: pairs.map((p) => ({ ...p.drawn, stored: p.stored.label })) }, null, 2), contentType: 'application/json' });
  // Most drawn frames of the take pair with a stored frame (the rest fall outside it).
  expect(pairs.length, 'drawn frames of the take that pair with a stored frame').toBeGreaterThan(AGREEMENT_FRAMES / 3);
  const mismatches = pairs.filter((p) => p.stored.label !== p.drawn.label || p.drawn.plot !== p.drawn.label);
  expect(mismatches.map((p) => `${p.drawn.t.toFixed(1)} ms: decided ${p.drawn.label}, plotted ${p.drawn.plot}, recorded ${p.stored.label}`)).toEqual([]);
  const poses = new Map<string, Set<string>>();
  for (const d of drawn.filter((x: DrawnFrame) => x.source === 'custom' || x.source === 'blend')) (poses.get(d.label) ?? poses.set(d.label, new Set()).get(d.label)!).add(d.pose);
  for (const [label, set] of poses) expect([...set], `cutout poses while "${label}" was decided`).toHaveLength(1);
  return [...new Set(pairs.map((p) => p.drawn.source))];
}

async function framesOf(page: Page, label: string): Promise<number> {
  return Number(await page.getByTestId(`expression-${label}`).getAttribute('data-frames'));
}

/**
 * Play the file source slower when this machine tracks fewer than `perSecond` frames a second,
 * so the recogniser (whose HMM steps once a frame) sees as many frames of each performance as on
 * a fast machine: the source is slowed, never the bar. Returns the playback rate chosen.
 */
async function paceFileSource(page: Page, perSecond = 15): Promise<number> {
  const f0 = await framesProcessed(page);
  const t0 = Date.now();
  await page.waitForTimeout(3000);
  const fps = ((await framesProcessed(page)) - f0) / ((Date.now() - t0) / 1000);
  const rate = Math.max(0.0625, Math.min(1, fps / perSecond)); // Chromium's slowest rate is 1/16
  await page.evaluate((r) => {
    const v = document.querySelector('[data-testid="preview-media"]');
    if (!(v instanceof HTMLVideoElement)) throw new Error('the source is not a video file');
    v.playbackRate = r;
  }, rate);
  return rate;
}

/**
 * Record, for every drawn frame, the decided label and the cutout's pose, until every label was
 * seen or the clip has looped `loops` times (at the playback rate chosen).
 */
async function watchLabels(page: Page, labels: string[], clipS: number, rate: number, loops = 2) {
  return page.evaluate(
    ({ labels, timeoutMs }) =>
      new Promise<{ seen: string[]; poseWhile: Record<string, string[]>; frames: number }>((resolve) => {
        const seen = new Set<string>();
        const poseWhile: Record<string, Set<string>> = {};
        let frames = 0;
        const t0 = Date.now();
        const stop = window.mimic!.onRendered(() => {
          const label = document.querySelector('[data-testid="expressions-panel"] [data-testid="current-label"]')?.getAttribute('data-label');
          const pose = document.querySelector('[data-testid="cutout-character"]')?.getAttribute('data-pose') ?? '';
          frames++;
          if (label) {
            seen.add(label);
            (poseWhile[label] ??= new Set()).add(pose);
          }
          if (labels.every((l) => seen.has(l)) || Date.now() - t0 > timeoutMs) {
            stop();
            resolve({ seen: [...seen], poseWhile: Object.fromEntries(Object.entries(poseWhile).map(([k, v]) => [k, [...v]])), frames });
          }
        });
      }),
    { labels, timeoutMs: (loops * clipS * 1000) / rate },
  );
}

test('teach, train, perform, reload, export and import a custom expression set', async ({ page }, testInfo) => {
  test.setTimeout(1_200_000);
  const { requests, consoleErrors } = watchPage(page);
  const clips = trainingClips(testInfo.outputPath());
  const labels = Object.keys(clips);

  await page.goto('/');

  // A set with the default features: eq. 5 + mesh + blendshapes. Its examples are uploaded before
  // the camera starts, as a performer with clips ready would: the clips' own tracking worker then
  // has the CPU to itself.
  await newSet(page, 'Astronaut');
  await expect(page.getByTestId('expressions-message')).toContainText('Set "Astronaut" created');
  await expect(page.getByTestId('expression-neutral')).toBeVisible();

  for (const label of labels) {
    if (label !== 'neutral') {
      await page.getByTestId('new-expression-name').fill(label);
      await page.getByTestId('add-expression').click();
      await expect(page.getByTestId(`expression-${label}`)).toBeVisible();
    }
    await page.getByTestId(`upload-${label}`).click();
    await page.getByTestId('upload-input').setInputFiles(clips[label]);
    await expect(page.getByTestId('expressions-message')).toContainText(`${label}.mp4:`, { timeout: 240_000 });
    // 1.5 s at 30 fps, every frame with a face.
    expect(await framesOf(page, label)).toBeGreaterThanOrEqual(40);
  }

  // A take from the camera with the countdown, by keyboard (C) on the selected expression.
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await page.getByTestId('new-expression-name').fill('extra');
  await page.getByTestId('add-expression').click();
  await page.getByTestId('countdown-seconds').fill('1');
  await page.getByTestId('expression-extra').click();
  await page.keyboard.press('c');
  await expect(page.getByTestId('capture-status')).toHaveAttribute('data-phase', 'countdown');
  await expect(page.getByTestId('capture-status')).toHaveAttribute('data-phase', 'recording');
  await expect(page.getByTestId('expressions-message')).toContainText('frames captured');
  const extra = page.getByTestId('expression-extra');
  expect(await framesOf(page, 'extra')).toBeGreaterThanOrEqual(10);
  await expect(extra.getByTestId('take').locator('img')).toHaveCount(6);
  const recorded = await framesOf(page, 'extra');
  // Delete the take, undo it (Ctrl+Z), then drop the expression for good.
  await extra.getByTestId('delete-take').click();
  await expect(extra).toHaveAttribute('data-frames', '0');
  await page.keyboard.press('Control+z');
  await expect(extra).toHaveAttribute('data-frames', String(recorded));
  await page.getByTestId('delete-extra').click();
  await expect(page.getByTestId('expression-extra')).toHaveCount(0);

  // Train on the server; progress arrives over Server-Sent Events.
  await page.getByTestId('train').click();
  await expect(page.getByTestId('training-status')).toHaveAttribute('data-status', 'succeeded', { timeout: 300_000 });
  await expect(page.getByTestId('coaching')).toBeVisible();
  await expect(page.getByTestId('model-message')).toContainText(`Recognising ${labels.length - 1} expressions`);
  // The custom set drives the cutout now; the canonical network pauses to leave the core to tracking.
  await expect(page.getByTestId('canonical-status')).toContainText('Paused while a custom expression set');
  const modelId = await page.getByTestId('expressions-panel').getAttribute('data-model-id');
  expect(Number(modelId)).toBeGreaterThan(0);

  // Bind smile to the cutout's "surprise" pose; the other labels keep automatic artwork.
  await page.getByText('Artwork for each expression').click();
  await page.getByTestId('binding-smile-pose').selectOption('surprise');

  // The performance, as a file played in a loop (slowed on a slow machine): every expression must
  // be recognised, and the cutout must show the bound pose while "smile" is the label.
  await page.getByTestId('file-input').setInputFiles(takeVideo(LIVE_TAKE));
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  const rate = await paceFileSource(page);
  const watched = await watchLabels(page, labels, takeInfo(LIVE_TAKE).duration_s, rate);
  testInfo.attach('labels-seen.json', { body: JSON.stringify({ playbackRate: rate, ...watched }, null, 2), contentType: 'application/json' });
  expect(watched.seen.sort()).toEqual([...labels].sort());
  expect(watched.poseWhile.smile).toContain('surprise');
  expect(watched.poseWhile.neutral).not.toContain('surprise');
  // The cutout, the plot and a take recorded now show the same expression on every frame.
  await expectOneExpressionEverywhere(page, testInfo, 'custom-set');

  // Reopening the page restores the set and its trained model, and recognition runs again.
  await page.reload();
  await expect(page.getByTestId('set-select')).toHaveValue(/\d+/);
  await expect(page.getByTestId('expressions-panel')).toHaveAttribute('data-model-id', modelId!);
  await expect(page.getByTestId('model-message')).toContainText('Recognising');
  await expect(page.getByTestId('expressions-panel').getByTestId('current-label')).toHaveAttribute('data-label', /.+/);

  // Export to one file and import it back as a new set with the same material and model.
  const downloading = page.waitForEvent('download');
  await page.getByTestId('export-set').click();
  const file = testInfo.outputPath('astronaut.mimic.json');
  await (await downloading).saveAs(file);
  const exported = JSON.parse(fs.readFileSync(file, 'utf8'));
  expect(exported.format).toBe('mimic.expression-set');
  expect(exported.model.document.labels.sort()).toEqual([...labels].sort());
  const setBefore = await page.getByTestId('expressions-panel').getAttribute('data-set-id');
  await page.getByTestId('import-input').setInputFiles(file);
  await expect(page.getByTestId('expressions-message')).toContainText('Imported "Astronaut"');
  await expect(page.getByTestId('expressions-panel')).not.toHaveAttribute('data-set-id', setBefore!);
  await expect(page.getByTestId('expressions-panel')).toHaveAttribute('data-model-id', /\d+/);
  for (const label of labels) expect(await framesOf(page, label)).toBeGreaterThanOrEqual(40);

  expect(outsideRequests(requests)).toEqual([]);
  expect(consoleErrors).toEqual([]);
});

test('bad input gets a clear message and changes nothing', async ({ page }, testInfo) => {
  await page.goto('/');
  await newSet(page, 'Too small');
  await expect(page.getByTestId('expression-neutral')).toBeVisible();

  // Training a set with only neutral, and no frames at all.
  await page.getByTestId('train').click();
  await expect(page.getByTestId('expressions-message')).toHaveAttribute('data-tone', 'error');
  await expect(page.getByTestId('expressions-message')).toContainText('Starting training failed');

  // A file that is not a video or image, uploaded as examples.
  const notMedia = testInfo.outputPath('notes.txt');
  fs.writeFileSync(notMedia, 'not a video');
  await page.getByTestId('upload-neutral').click();
  await page.getByTestId('upload-input').setInputFiles(notMedia);
  await expect(page.getByTestId('expressions-message')).toContainText('notes.txt is not a video or an image');
  await expect(page.getByTestId('expression-neutral')).toHaveAttribute('data-frames', '0');

  // A corrupt import file: refused with the reason, no set created.
  const setsBefore = await page.getByTestId('set-select').locator('option').count();
  const corrupt = testInfo.outputPath('broken.json');
  fs.writeFileSync(corrupt, '{"format": "mimic.expression-set", "version": 1, "set": ');
  await page.getByTestId('import-input').setInputFiles(corrupt);
  await expect(page.getByTestId('expressions-message')).toContainText('Importing the set failed');
  await expect(page.getByTestId('set-select').locator('option')).toHaveCount(setsBefore);

  // Recording without a source says what to do.
  await page.getByTestId('record-neutral').click();
  await expect(page.getByTestId('expressions-message')).toContainText('Start the camera');
});

test('"Teach Mimic your face": seven prompted takes, trained, then blended with the canonical network', async ({ page }, testInfo) => {
  test.setTimeout(900_000);
  const { consoleErrors } = watchPage(page);
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(page.getByTestId('expressions-panel')).toHaveAttribute('data-loaded', 'true');
  const steps: string[] = [];
  const started = Date.now();
  await page.getByTestId('calibrate').click();
  const overlay = page.getByTestId('calibration');
  await expect(overlay).toBeVisible();
  // Every prompt shows, in order, with a progress bar; then training. A take lasts 1.5 s, or on a
  // slow machine until it holds the frames training needs.
  for (const label of ['joy', 'surprise', 'anger', 'sadness', 'disgust', 'fear', 'neutral']) {
    await expect(overlay).toHaveAttribute('data-step', label, { timeout: 60_000 });
    steps.push(label);
  }
  await expect(page.getByTestId('expressions-message')).toContainText('Mimic learnt your face in', { timeout: 300_000 });
  testInfo.attach('calibration.txt', { body: `${((Date.now() - started) / 1000).toFixed(1)} s from the click to the trained set (test clock)`, contentType: 'text/plain' });
  await expect(overlay).toHaveCount(0);
  await expect(page.getByTestId('expressions-panel')).toHaveAttribute('data-model-id', /\d+/);
  for (const label of steps) expect(Number(await page.getByTestId(`expression-${label}`).getAttribute('data-frames'))).toBeGreaterThanOrEqual(10);
  // Blended, not paused: the canonical network keeps running beside the personal set.
  await expect(page.getByTestId('model-message')).toContainText('Recognising 6 expressions');
  await expect(page.getByTestId('canonical-status')).toHaveCount(0);
  await expect(page.getByTestId('canonical-panel')).toHaveAttribute('data-label', /.+/);
  // Blended decisions too: the cutout, the plot and a take show the same expression on every frame.
  expect(await expectOneExpressionEverywhere(page, testInfo, 'calibration')).toContain('blend');
  expect(consoleErrors).toEqual([]);
});
