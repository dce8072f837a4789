import { describe, expect, it } from 'vitest';
import { seededRandom } from '../testing/random';
import { DEFAULT_ONE_EURO, oneEuroStep, oneEuroVectorStep, type OneEuroState } from './oneEuro';

function std(xs: number[]) {
  const m = xs.reduce((a, b) => a + b, 0) / xs.length;
  return Math.sqrt(xs.reduce((a, b) => a + (b - m) ** 2, 0) / xs.length);
}

describe('oneEuroStep', () => {
  it('passes the first sample through unchanged', () => {
    expect(oneEuroStep(null, 0.7, 10, DEFAULT_ONE_EURO).value).toBe(0.7);
  });

  it('cuts jitter at rest by a large factor (seeded noise)', () => {
    const rand = seededRandom(1);
    let s: OneEuroState | null = null;
    const raw: number[] = [];
    const out: number[] = [];
    for (let i = 0; i < 300; i++) {
      const x = 0.5 + (rand() - 0.5) * 0.02;
      s = oneEuroStep(s, x, i * 33.3, DEFAULT_ONE_EURO);
      if (i > 30) {
        raw.push(x);
        out.push(s.value);
      }
    }
    expect(std(out)).toBeLessThan(std(raw) / 3);
  });

  it('follows a fast step within a few frames (low lag when moving)', () => {
    let s: OneEuroState | null = null;
    for (let i = 0; i < 30; i++) s = oneEuroStep(s, 0, i * 33.3, DEFAULT_ONE_EURO);
    for (let i = 30; i < 36; i++) s = oneEuroStep(s, 1, i * 33.3, DEFAULT_ONE_EURO);
    expect(s!.value).toBeGreaterThan(0.8);
  });

  it('does not mutate the previous state and ignores non-advancing time', () => {
    const prev = Object.freeze({ value: 0.2, derivative: 0, timestampMs: 100 });
    const next = oneEuroStep(prev, 0.9, 100, DEFAULT_ONE_EURO);
    expect(prev.value).toBe(0.2);
    expect(next.value).toBe(0.9);
  });
});

describe('oneEuroVectorStep', () => {
  it('matches the scalar filter channel by channel and leaves the previous state untouched', () => {
    const rand = seededRandom(7);
    let vec: ReturnType<typeof oneEuroVectorStep> | null = null;
    const scalar: (OneEuroState | null)[] = [null, null, null];
    for (let i = 0; i < 50; i++) {
      const x = [rand(), rand() * 2, rand() - 3];
      const before = vec ? Array.from(vec.values) : null;
      const next = oneEuroVectorStep(vec, x, i * 20, DEFAULT_ONE_EURO);
      if (vec && before) expect(Array.from(vec.values)).toEqual(before);
      vec = next;
      for (let c = 0; c < 3; c++) {
        scalar[c] = oneEuroStep(scalar[c], x[c], i * 20, DEFAULT_ONE_EURO);
        expect(vec.values[c]).toBeCloseTo(scalar[c]!.value, 5);
      }
    }
  });

  it('restarts when the vector length changes', () => {
    const a = oneEuroVectorStep(null, [0, 0], 0, DEFAULT_ONE_EURO);
    const b = oneEuroVectorStep(a, [5, 5, 5], 33, DEFAULT_ONE_EURO);
    expect(Array.from(b.values)).toEqual([5, 5, 5]);
  });
});
