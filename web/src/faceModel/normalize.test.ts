// The landmark model's input (normalize.ts): invariances, conventions, and the Python reference's
// vectors (tests/vectors/face_landmark_input.v1.json) when they exist.
import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { LANDMARK_INPUT_SIZE, NOSE_BRIDGE, NOSE_TIP, landmarkInputFromImage, normalizeLandmarks } from './normalize';

const ROOT = path.resolve(import.meta.dirname, '../../..');
const ASTRONAUT = JSON.parse(fs.readFileSync(path.join(ROOT, 'tests/vectors/astronaut_landmarks.json'), 'utf8')) as {
  image_width_px: number; image_height_px: number; landmarks_normalized: number[][];
};
const VECTORS = path.join(ROOT, 'tests/vectors/face_landmark_input.v1.json');
const HINT = 'regenerate with `.venv/bin/python -m training.vae.vectors`';
const lm478 = Float64Array.from(ASTRONAUT.landmarks_normalized.flat());
const aspect = ASTRONAUT.image_width_px / ASTRONAUT.image_height_px;

/** Seeded noise, so a failure repeats. */
function noise(seed: number): () => number {
  let s = seed;
  return () => ((s = (s * 16807) % 2147483647) / 2147483647 - 0.5);
}

describe('normalizeLandmarks', () => {
  const xy = Float64Array.from({ length: LANDMARK_INPUT_SIZE }, (_, i) => lm478[3 * Math.floor(i / 2) + (i % 2)]);

  it('puts the nose tip at the origin and the nose length at 1', () => {
    const out = normalizeLandmarks(xy, true);
    expect(out[2 * NOSE_TIP]).toBe(0);
    expect(out[2 * NOSE_TIP + 1]).toBe(0);
    expect(Math.hypot(out[2 * NOSE_BRIDGE], out[2 * NOSE_BRIDGE + 1])).toBeCloseTo(1, 6);
    // y up: the bridge (between the eyes) is above the nose tip.
    expect(out[2 * NOSE_BRIDGE + 1]).toBeGreaterThan(0.9);
  });

  it.each([[0.1, 0.2, 1], [-0.3, 0.05, 2.5], [0.02, -0.4, 0.3]])('ignores translation (%f, %f) and scale %f', (dx, dy, s) => {
    const moved = xy.map((v, i) => v * s + (i % 2 === 0 ? dx : dy));
    const a = normalizeLandmarks(xy, true);
    const b = normalizeLandmarks(moved, true);
    for (let i = 0; i < a.length; i++) expect(b[i]).toBeCloseTo(a[i], 5);
  });

  it('flips y for image coordinates only', () => {
    const down = normalizeLandmarks(xy, true);
    const up = normalizeLandmarks(xy.map((v, i) => (i % 2 ? -v : v)), false);
    for (let i = 0; i < down.length; i++) expect(up[i]).toBeCloseTo(down[i], 6);
  });

  it('says how many points it needs', () => {
    expect(() => normalizeLandmarks(new Float64Array(10), true)).toThrow(/need 468 \(x, y\) points, got 5/);
  });
});

describe('landmarkInputFromImage', () => {
  it('scales x by the aspect so both axes share a unit', () => {
    const out = landmarkInputFromImage(lm478, aspect, false);
    const manual = normalizeLandmarks(Float64Array.from({ length: LANDMARK_INPUT_SIZE }, (_, i) => lm478[3 * Math.floor(i / 2) + (i % 2)] * (i % 2 ? ASTRONAUT.image_height_px : ASTRONAUT.image_width_px)), true);
    for (let i = 0; i < out.length; i++) expect(out[i]).toBeCloseTo(manual[i], 5);
  });

  it('undoes the screen mirror: mirrored landmarks give the unmirrored input', () => {
    const mirrored = lm478.map((v, i) => (i % 3 === 0 ? 1 - v : v));
    const a = landmarkInputFromImage(lm478, aspect, false);
    const b = landmarkInputFromImage(mirrored, aspect, true);
    for (let i = 0; i < a.length; i++) expect(b[i]).toBeCloseTo(a[i], 5);
    // And x points to the performer's left: the performer's left eye corner (263) has x > 0.
    expect(a[2 * 263]).toBeGreaterThan(0);
    expect(a[2 * 33]).toBeLessThan(0);
  });

  it('is stable under small landmark noise (no division blow-up on a real face)', () => {
    const rnd = noise(7);
    const a = landmarkInputFromImage(lm478, aspect, false);
    const b = landmarkInputFromImage(lm478.map((v) => v + rnd() * 1e-4), aspect, false);
    let worst = 0;
    for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
    expect(worst).toBeLessThan(0.02);
  });

  it('falls back to square pixels for a broken aspect', () => {
    expect(Array.from(landmarkInputFromImage(lm478, NaN, false))).toEqual(Array.from(landmarkInputFromImage(lm478, 1, false)));
  });
});

describe.skipIf(!fs.existsSync(VECTORS))('face_landmark_input.v1.json (Python reference)', () => {
  const doc = fs.existsSync(VECTORS) ? JSON.parse(fs.readFileSync(VECTORS, 'utf8')) : { cases: [], tolerance: { landmark_input: {} } };
  it.each(((doc.cases ?? []) as Record<string, unknown>[]).map((c) => [String(c.name), c] as const))('%s: the 936-vector matches Python', (_n, c) => {
    const input = c.input as { landmarks_normalized: number[]; image_width_px: number; image_height_px: number };
    const want = (c.expected as { landmark_input: number[] }).landmark_input;
    const got = landmarkInputFromImage(input.landmarks_normalized, input.image_width_px / input.image_height_px, false);
    let worst = 0;
    for (let i = 0; i < want.length; i++) worst = Math.max(worst, Math.abs(got[i] - want[i]));
    expect(worst, HINT).toBeLessThanOrEqual(doc.tolerance.landmark_input.abs);
  });
});
