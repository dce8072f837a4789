/** Shared e2e helpers: network watch, console watch, fixture paths, pixel comparison. */
import type { Page, TestInfo } from '@playwright/test';
import fs from 'node:fs';
import path from 'node:path';
import { PNG } from 'pngjs';

export const ROOT = path.resolve(import.meta.dirname, '..');
export const FIXTURES = path.join(ROOT, '.cache', 'fixtures');
export const PERFORMANCE = path.join(FIXTURES, 'performance');
export const STILLS = path.join(FIXTURES, 'stills');

export interface Interval {
  label: string;
  startS: number;
  endS: number;
}

export function groundTruth(): Interval[] {
  const lines = fs.readFileSync(path.join(PERFORMANCE, 'ground_truth.csv'), 'utf8').trim().split('\n').slice(1);
  return lines.map((l) => {
    const [label, s, e] = l.split(',');
    return { label, startS: Number(s), endS: Number(e) };
  });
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
