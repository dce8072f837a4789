import { describe, expect, it } from 'vitest';
import { seededRandom } from '../testing/random';
import { decodeLabel, emissionProbabilities, hmmStep, initialHmmState, transitionMatrix, type HmmConfig, type TransitionParams } from './hmm';

const DEFAULT: TransitionParams = { neutralStay: 0.97, neutralLeave: 0.003, expressionStay: 1, expressionSwitch: 0 };

function config(n: number, threshold = 0.5, params = DEFAULT, temperature = 0.5): HmmConfig {
  const thresholds = new Float64Array(n).fill(threshold);
  thresholds[0] = 0;
  return { params, thresholds, temperature };
}

function scoresFor(label: number, n = 4): number[] {
  return Array.from({ length: n }, (_, i) => (i === label ? 1 : -1));
}

function run(cfg: HmmConfig, seq: number[][]): number[] {
  const a = transitionMatrix(cfg.params, cfg.thresholds.length);
  let state = initialHmmState(cfg.thresholds.length);
  return seq.map((s) => {
    const r = hmmStep(cfg, a, state, s);
    state = r.state;
    return r.labelIndex;
  });
}

describe('transitionMatrix', () => {
  it('has rows summing to 1 and the seed\'s ties, for seeded random params', () => {
    const rand = seededRandom(7);
    for (const n of [2, 3, 5, 11]) {
      for (let t = 0; t < 50; t++) {
        const p = { neutralStay: rand(), neutralLeave: rand() * 10, expressionStay: rand() + 1e-3, expressionSwitch: rand() * 1e-3 };
        const a = transitionMatrix(p, n);
        for (let i = 0; i < n; i++) {
          let sum = 0;
          for (let j = 0; j < n; j++) sum += a[i * n + j];
          expect(sum).toBeCloseTo(1, 12);
          if (i > 0) expect(a[i * n + i]).toBe(a[i * n]); // self = to neutral
          if (i > 0) expect(a[i]).toBe(a[1]); // neutral → each expression equal
        }
      }
    }
  });

  it('rejects negative, non-finite and zero-row params', () => {
    expect(() => transitionMatrix({ ...DEFAULT, neutralStay: -1 }, 3)).toThrow(RangeError);
    expect(() => transitionMatrix({ ...DEFAULT, neutralLeave: NaN }, 3)).toThrow(RangeError);
    expect(() => transitionMatrix({ ...DEFAULT, neutralStay: 0, neutralLeave: 0 }, 3)).toThrow(/zero row/);
    expect(() => transitionMatrix(DEFAULT, 1)).toThrow(/at least one expression/);
  });
});

describe('hmmStep', () => {
  it('suppresses a single-frame spike', () => {
    const seq = [...Array(10).fill(scoresFor(0)), scoresFor(2), ...Array(10).fill(scoresFor(0))];
    expect(run(config(4), seq)).toEqual(Array(21).fill(0));
  });

  it('switches within a few frames on a sustained change, and back', () => {
    const seq = [...Array(10).fill(scoresFor(0)), ...Array(10).fill(scoresFor(2)), ...Array(10).fill(scoresFor(0))];
    const labels = run(config(4), seq);
    const first = labels.indexOf(2);
    expect(first).toBeGreaterThan(10);
    expect(first).toBeLessThanOrEqual(13);
    expect(labels.slice(first, 20).every((l) => l === 2)).toBe(true);
    expect(labels.slice(23).every((l) => l === 0)).toBe(true);
  });

  it('falls back to neutral below the threshold', () => {
    expect(run(config(4, 0.999), Array(20).fill([0, 0.2, 0, 0]))).toEqual(Array(20).fill(0));
  });

  it('keeps the posterior normalised and leaves its input untouched', () => {
    const cfg = config(4);
    const s0 = initialHmmState(4);
    const before = s0.posterior.slice();
    const r = hmmStep(cfg, transitionMatrix(cfg.params, 4), s0, [3, -2, 100, -50]);
    expect(s0.posterior).toEqual(before);
    expect(r.state.posterior.reduce((a, b) => a + b, 0)).toBeCloseTo(1, 12);
  });

  it('restarts from the evidence when every state underflows', () => {
    const cfg = config(4, 0.5, { neutralStay: 1, neutralLeave: 0, expressionStay: 1, expressionSwitch: 0 }, 1e-3);
    const r = hmmStep(cfg, transitionMatrix(cfg.params, 4), initialHmmState(4), [-10, 5, -10, -10]);
    expect(r.labelIndex).toBe(1);
    expect(r.state.posterior.every(Number.isFinite)).toBe(true);
  });
});

describe('decodeLabel / emissionProbabilities', () => {
  it('breaks ties towards the lower index and never selects below threshold', () => {
    expect(decodeLabel([0.2, 0.4, 0.4], [0, 0.3, 0.3])).toBe(1);
    expect(decodeLabel([0.2, 0.4, 0.4], [0, 0.45, 0.3])).toBe(0);
    expect(decodeLabel([0.5, 0.5, 0], [0, 0, 0])).toBe(0);
  });

  it('does not overflow on large scores', () => {
    const e = emissionProbabilities([1e6, 0, -1e6], 0.5);
    expect([...e]).toEqual([1, 0, 0]);
  });
});
