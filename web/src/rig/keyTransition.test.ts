/** The key-frame transition agrees with the Python reference on tests/vectors/transitions.v1.json. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { DEFAULT_TRANSITION_FRAMES, INITIAL_KEY_TRANSITION, keyTransitionStep, transitionJitter, type KeyTransitionState } from './keyTransition';

interface Frame {
  key: string;
  target: number[];
  smoothed: number[];
  frames: number;
}
interface Jitter {
  atRest: number | null;
  acrossSwaps: number | null;
  peakAcrossSwaps: number | null;
}
interface Case {
  name: string;
  inputs: Frame[];
  expect: { controls: number[][]; progress: number[]; jitter?: Jitter };
}
const VECTORS = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/transitions.v1.json'), 'utf8')) as {
  format: string;
  version: number;
  tolerance: { abs: number; rel: number };
  jitterWindow: number;
  cases: Case[];
};
const within = (actual: number, expected: number) => Math.abs(actual - expected) <= VECTORS.tolerance.abs + VECTORS.tolerance.rel * Math.abs(expected);

function run(c: Case) {
  let s: KeyTransitionState = INITIAL_KEY_TRANSITION;
  return c.inputs.map((f) => {
    const [next, out] = keyTransitionStep(s, f);
    s = next;
    return out;
  });
}

describe('transitions.v1.json', () => {
  it('is the version this port reads, and its window is the default N', () => {
    expect(VECTORS.format).toBe('mimic.transitions-vectors');
    expect(VECTORS.version).toBe(1);
    expect(VECTORS.jitterWindow).toBe(DEFAULT_TRANSITION_FRAMES);
  });

  for (const c of VECTORS.cases) {
    it(`${c.name}: the controls shown and the progress per frame`, () => {
      const outs = run(c);
      outs.forEach((o, t) => {
        expect(o.progress, `frame ${t}`).toBeCloseTo(c.expect.progress[t], 9);
        expect(o.values.length, `frame ${t}`).toBe(c.expect.controls[t].length);
        o.values.forEach((v, i) => expect(within(v, c.expect.controls[t][i]), `frame ${t}[${i}]: ${v} vs ${c.expect.controls[t][i]}`).toBe(true));
      });
    });

    if (c.expect.jitter) {
      const j = c.expect.jitter;
      it(`${c.name}: jitter`, () => {
        const got = transitionJitter(run(c).map((o) => o.values), c.inputs.map((f) => f.key), VECTORS.jitterWindow);
        for (const k of ['atRest', 'acrossSwaps', 'peakAcrossSwaps'] as const) {
          if (j[k] === null) expect(got[k], k).toBeNull();
          else expect(within(got[k]!, j[k]!), `${k}: ${got[k]} vs ${j[k]}`).toBe(true);
        }
      });
    }
  }
});

describe('keyTransitionStep', () => {
  it('does not mutate its state or inputs, and the output is its own array', () => {
    const [s1] = keyTransitionStep(INITIAL_KEY_TRANSITION, { key: 'joy', target: [1, 0], smoothed: [1, 0], frames: 5 });
    const before = Array.from(s1.shown!);
    const smoothed = new Float32Array([0.5, 0.5]);
    const [s2, out] = keyTransitionStep(s1, { key: 'surprise', target: [0, 1], smoothed, frames: 5 });
    expect(Array.from(s1.shown!)).toEqual(before);
    expect(s1.step).toBe(0);
    expect(s2.step).toBe(1);
    expect(out.values).not.toBe(smoothed);
    expect(Array.from(out.values)).toEqual([expect.closeTo(0.8, 6), expect.closeTo(0.2, 6)]);
  });

  it('treats N below one or not finite as off, and a fractional N as whole frames', () => {
    const [s1] = keyTransitionStep(INITIAL_KEY_TRANSITION, { key: 'joy', target: [1], smoothed: [1], frames: 5 });
    for (const frames of [0, 0.5, -3, Number.NaN]) expect(keyTransitionStep(s1, { key: 'surprise', target: [0], smoothed: [0.5], frames })[1]).toEqual({ values: new Float32Array([0.5]), progress: 0 });
    expect(keyTransitionStep(s1, { key: 'surprise', target: [0], smoothed: [0.5], frames: 2.7 })[1].progress).toBe(0.5);
  });
});
