/** Shared e2e helpers: network watch, console watch, fixture paths, pixel comparison. */
import type { Page, TestInfo } from '@playwright/test';
import fs from 'node:fs';
import path from 'node:path';
import { PNG } from 'pngjs';
import { blendshapeIndex, type BlendshapeName } from '../web/src/geometry/blendshapes';

export const ROOT = path.resolve(import.meta.dirname, '..');
export const FIXTURES = path.join(ROOT, '.cache', 'fixtures');
/** The astronaut's generated takes (training/fixtures/takes.py): train, test1 (the fake camera), test2. */
export const PERFORMER = path.join(FIXTURES, 'performers', 'astronaut');
export const STILLS = path.join(FIXTURES, 'stills');
/** The performer's untransformed neutral frame. */
export const NEUTRAL_PNG = path.join(PERFORMER, 'neutral.png');

export type Take = 'train' | 'test1' | 'test2';

export interface Interval {
  label: string;
  startS: number;
  endS: number;
}

/** A take's video (H.264, constant 30 fps). */
export const takeVideo = (take: Take) => path.join(PERFORMER, `${take}.mp4`);

/** A take's ground-truth intervals (label,start_s,end_s,intensity,speed: the first three). */
export function groundTruth(take: Take): Interval[] {
  const lines = fs.readFileSync(path.join(PERFORMER, `${take}.csv`), 'utf8').trim().split('\n').slice(1);
  return lines.map((l) => {
    const [label, s, e] = l.split(',');
    return { label, startS: Number(s), endS: Number(e) };
  });
}

/** What the generator wrote about a take: frames, duration_s, performances, blinks, talking. */
export function takeInfo(take: Take): { frames: number; duration_s: number } {
  return JSON.parse(fs.readFileSync(path.join(PERFORMER, 'manifest.json'), 'utf8')).takes[take];
}

/** Record every request the page and its workers make, and every console error. */
export function watchPage(page: Page) {
  const requests: string[] = [];
  const consoleErrors: string[] = [];
  page.context().on('request', (r) => requests.push(r.url()));
  page.on('console', (m) => {
    if (m.type() === 'error') consoleErrors.push(m.text());
  });
  page.on('pageerror', (e) => consoleErrors.push(`pageerror: ${e.message}`));
  return { requests, consoleErrors };
}

/** Requests that went anywhere but this machine (data: and blob: URLs never leave the page). */
export function outsideRequests(urls: string[]): string[] {
  return urls.filter((u) => !/^(https?:\/\/(127\.0\.0\.1|localhost)(:\d+)?\/|data:|blob:)/.test(u));
}

/** Fraction of pixels whose RGB differs by more than `tolerance` (0–255) between two PNG buffers of equal size. */
export function diffRatio(a: Buffer, b: Buffer, tolerance = 24): { ratio: number; diff: Buffer } {
  const pa = PNG.sync.read(a);
  const pb = PNG.sync.read(b);
  if (pa.width !== pb.width || pa.height !== pb.height) throw new Error(`screenshots differ in size: ${pa.width}x${pa.height} vs ${pb.width}x${pb.height}`);
  let differing = 0;
  const out = Buffer.alloc(pa.data.length);
  for (let i = 0; i < pa.data.length; i += 4) {
    const d = Math.max(Math.abs(pa.data[i] - pb.data[i]), Math.abs(pa.data[i + 1] - pb.data[i + 1]), Math.abs(pa.data[i + 2] - pb.data[i + 2]));
    const hit = d > tolerance;
    if (hit) differing++;
    out[i] = hit ? 255 : pa.data[i] >> 2;
    out[i + 1] = hit ? 0 : pa.data[i + 1] >> 2;
    out[i + 2] = hit ? 0 : pa.data[i + 2] >> 2;
    out[i + 3] = 255;
  }
  const png = new PNG({ width: pa.width, height: pa.height });
  out.copy(png.data);
  return { ratio: differing / (pa.width * pa.height), diff: PNG.sync.write(png) };
}

/** Fraction of pixels unlike all four corners (the panel background): how much character is drawn. */
export function coverage(png: Buffer, tolerance = 24): number {
  const p = PNG.sync.read(png);
  // Backgrounds are gradients: count as background anything near the corners' colours.
  const corners = [0, (p.width - 1) * 4, (p.height - 1) * p.width * 4, (p.height * p.width - 1) * 4];
  let fg = 0;
  for (let i = 0; i < p.data.length; i += 4) {
    const near = corners.some((c) => Math.max(Math.abs(p.data[i] - p.data[c]), Math.abs(p.data[i + 1] - p.data[c + 1]), Math.abs(p.data[i + 2] - p.data[c + 2])) <= tolerance);
    if (!near) fg++;
  }
  return fg / (p.width * p.height);
}

export async function attachPng(testInfo: TestInfo, name: string, png: Buffer) {
  await testInfo.attach(name, { body: png, contentType: 'image/png' });
}

/** Frames the page's live pipeline has processed so far (its own count, as the stats panel shows). */
export function framesProcessed(page: Page): Promise<number> {
  return page.evaluate(() => window.mimic!.stats().framesProcessed);
}

/**
 * Wait until `check` holds. Gives up once the live pipeline has processed `withinFrames` more
 * frames without it: a judgement in frames, not seconds, so a slow machine only waits longer. A
 * wall-clock cap (`capMs`) remains as the last resort for a pipeline that stopped altogether.
 */
export async function untilWithinFrames(page: Page, what: string, check: () => Promise<boolean>, withinFrames: number, capMs = 300_000): Promise<void> {
  const start = await framesProcessed(page);
  const deadline = Date.now() + capMs;
  for (;;) {
    if (await check()) return;
    const seen = (await framesProcessed(page)) - start;
    if (seen > withinFrames) throw new Error(`${what}: not after ${seen} processed frames (allowed ${withinFrames})`);
    if (Date.now() > deadline) throw new Error(`${what}: not after ${capMs / 1000} s, with only ${seen} frames processed meanwhile (the pipeline stalled?)`);
    await page.waitForTimeout(100);
  }
}

/**
 * Wait until `done` holds while the work shows progress: fails only when `progress()` has not
 * changed for `stallMs` (work that stopped), never after a fixed time, so slow work only takes longer.
 */
export async function whileProgressing(page: Page, what: string, done: () => Promise<boolean>, progress: () => Promise<unknown>, stallMs = 60_000): Promise<void> {
  let last = JSON.stringify(await progress());
  let lastChange = Date.now();
  for (;;) {
    if (await done()) return;
    const now = JSON.stringify(await progress());
    if (now !== last) {
      last = now;
      lastChange = Date.now();
    } else if (Date.now() - lastChange > stallMs) {
      throw new Error(`${what}: no progress for ${stallMs / 1000} s (stuck at ${now})`);
    }
    await page.waitForTimeout(200);
  }
}

/** The landmarker's own scores of a face at rest: nothing but blinks above these. */
const AT_REST: Partial<Record<BlendshapeName, number>> = {
  jawOpen: 0.05, mouthLeft: 0.05, mouthRight: 0.05, browDownLeft: 0.1, browDownRight: 0.1, browInnerUp: 0.1, browOuterUpLeft: 0.1, browOuterUpRight: 0.1,
};

/**
 * Wait until the landmarker sees the performer at rest on `frames` rendered frames in a row (the
 * fake camera loops a performance; a rest pose must be taken between expressions, not in one).
 */
export async function waitForRestingFace(page: Page, frames = 2, timeoutMs = 180_000): Promise<void> {
  const limits = Object.entries(AT_REST).map(([name, max]) => [blendshapeIndex(name as BlendshapeName), max] as const);
  await page.evaluate(
    ({ limits, frames, timeoutMs }) =>
      new Promise<void>((resolve, reject) => {
        let run = 0;
        const timer = setTimeout(() => (stop(), reject(new Error(`no resting face on ${frames} frames in a row within ${timeoutMs / 1000} s`))), timeoutMs);
        const stop = window.mimic!.onRendered((r) => {
          const bs = r.blendshapes;
          run = bs && limits.every(([i, max]) => bs[i] < max) ? run + 1 : 0;
          if (run >= frames) {
            clearTimeout(timer);
            stop();
            resolve();
          }
        });
      }),
    { limits, frames, timeoutMs },
  );
}

/** One drawn frame as a performer sees it: the decided expression, the plot's label, the cutout's pose. */
export interface DrawnFrame {
  readonly t: number;
  readonly label: string;
  readonly source: string;
  readonly plot: string | null;
  readonly pose: string;
}

interface StoredTake {
  readonly frames: { readonly tMs: number; readonly label: string | null; readonly canonical: { readonly label: string } | null }[];
}

/**
 * Record a take with O … O (at least `minFrames` frames: a count, so it means the same on any
 * machine) while noting every drawn frame; returns the drawn frames and the take as the server
 * stored it, then deletes the take.
 */
export async function recordTakeWatchingExpressions(page: Page, minFrames: number): Promise<{ drawn: DrawnFrame[]; take: StoredTake; takeId: number }> {
  await page.evaluate(() => {
    const drawn: DrawnFrame[] = [];
    const w = window as unknown as { __drawn: DrawnFrame[]; __stopDrawn: () => void };
    w.__drawn = drawn;
    w.__stopDrawn = window.mimic!.onRendered((r) => {
      const plot = document.querySelector('[data-testid="expressions-panel"] [data-testid="current-label"]')?.getAttribute('data-label') ?? null;
      const pose = document.querySelector('[data-testid="cutout-character"]')?.getAttribute('data-pose') ?? '';
      drawn.push({ t: r.timestampMs, label: r.expression.label, source: r.expression.source, plot, pose });
    });
  });
  // Shortcuts are ignored while a form field has the focus.
  await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
  await page.keyboard.press('o');
  await expectAttribute(page, 'takes-panel', 'data-mode', 'recording');
  const clockFrames = async () => Number(await page.getByTestId('take-clock').locator('span').getAttribute('data-frames'));
  await whileProgressing(page, `a take of ${minFrames} frames`, async () => (await clockFrames()) > minFrames, clockFrames);
  // Stop watching before the take stops: its editor then replays the take on the characters.
  const drawn = await page.evaluate(() => {
    const w = window as unknown as { __drawn: DrawnFrame[]; __stopDrawn: () => void };
    w.__stopDrawn();
    return w.__drawn;
  });
  await page.keyboard.press('o');
  const editor = page.getByTestId('take-editor');
  await editor.waitFor({ state: 'visible', timeout: 120_000 });
  const takeId = Number(await editor.getAttribute('data-take-id'));
  const res = await page.request.get(`/api/takes/${takeId}`);
  if (!res.ok()) throw new Error(`/api/takes/${takeId}: ${res.status()} ${await res.text()}`);
  const take = (await res.json()) as StoredTake;
  // Leave the server's takes as they were (one server serves every spec): back to live, then delete it.
  await page.getByTestId('take-close').click();
  await editor.waitFor({ state: 'hidden', timeout: 60_000 });
  const del = await page.request.delete(`/api/takes/${takeId}`);
  if (!del.ok()) throw new Error(`DELETE /api/takes/${takeId}: ${del.status()} ${await del.text()}`);
  return { drawn, take, takeId };
}

async function expectAttribute(page: Page, testId: string, name: string, value: string, timeoutMs = 60_000): Promise<void> {
  await page.waitForFunction(({ testId, name, value }) => document.querySelector(`[data-testid="${testId}"]`)?.getAttribute(name) === value, { testId, name, value }, { timeout: timeoutMs });
}

/**
 * Pair each drawn frame with the take's frame of the same result. The take stores times relative
 * to its first frame (rounded to 1e-5 ms), the drawn frames the pipeline's absolute timestamps: the
 * offset is the one under which the most drawn frames land on a stored time.
 */
export function pairDrawnWithTake(drawn: readonly DrawnFrame[], take: StoredTake): { drawn: DrawnFrame; stored: StoredTake['frames'][number] }[] {
  const times = take.frames.map((f) => f.tMs);
  const at = (t: number) => {
    let lo = 0;
    let hi = times.length - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (times[mid] < t) lo = mid + 1;
      else hi = mid;
    }
    for (const i of [lo - 1, lo]) if (i >= 0 && Math.abs(times[i] - t) < 1e-3) return i;
    return -1;
  };
  let best: { drawn: DrawnFrame; stored: StoredTake['frames'][number] }[] = [];
  // The first drawn frame of the take is one of its first few (the render loop may skip results).
  for (const d of drawn) {
    for (const j of [0, 1, 2, 3, 4, 5]) {
      if (j >= times.length) break;
      const offset = d.t - times[j];
      const pairs = drawn.flatMap((x) => {
        const i = at(x.t - offset);
        return i >= 0 ? [{ drawn: x, stored: take.frames[i] }] : [];
      });
      if (pairs.length > best.length) best = pairs;
    }
  }
  return best;
}
