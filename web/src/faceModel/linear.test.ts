// The linear blendshape baseline (linear.ts): linear.bin parsing and mesh = neutral + Σ b_k Δ_k.
import { describe, expect, it } from 'vitest';
import { LINEAR_WEIGHT_COUNT, linearDecode, parseLinearBaseline } from './linear';

const N = 4; // vertices: the layout does not depend on the topology

function bin(values: (k: number, i: number) => number): Uint8Array {
  const f = new Float32Array(LINEAR_WEIGHT_COUNT * N * 3);
  for (let k = 0; k < LINEAR_WEIGHT_COUNT; k++) for (let i = 0; i < N * 3; i++) f[k * N * 3 + i] = values(k, i);
  return new Uint8Array(f.buffer);
}

describe('parseLinearBaseline', () => {
  it('reads 52 × V × 3 little-endian float32, blendshape-major', () => {
    const m = parseLinearBaseline(bin((k, i) => k + i / 100), N);
    expect(m.deltas[0]).toBe(0);
    expect(m.deltas[25 * N * 3 + 2]).toBeCloseTo(25.02, 5);
  });

  it('reads from an unaligned slice of a larger buffer', () => {
    const b = bin((k) => k);
    const padded = new Uint8Array(b.length + 1);
    padded.set(b, 1);
    expect(parseLinearBaseline(padded.subarray(1), N).deltas[51 * N * 3]).toBe(51);
  });

  it('names the expected size for a file of another model', () => {
    expect(() => parseLinearBaseline(new Uint8Array(100), N)).toThrow(/100 bytes; a linear baseline for 4 vertices has 2496/);
  });

  it('refuses NaN deltas', () => {
    expect(() => parseLinearBaseline(bin((k, i) => (k === 3 && i === 1 ? NaN : 0)), N)).toThrow(/value 37 is not a finite number/);
  });
});

describe('linearDecode', () => {
  const model = parseLinearBaseline(bin((k, i) => (k === 25 ? 1 : k === 33 ? (i % 3 === 0 ? 0.5 : 0) : k === 39 ? (i % 3 === 0 ? -0.5 : 0) : 0)), N);
  const neutral = Float32Array.from({ length: N * 3 }, (_, i) => i);
  const w = (pairs: Record<number, number>) => {
    const x = new Float32Array(LINEAR_WEIGHT_COUNT);
    for (const [k, v] of Object.entries(pairs)) x[Number(k)] = v;
    return x;
  };

  it('adds each weighted delta to the neutral, linearly beyond [0, 1] too', () => {
    const out = linearDecode(model, neutral, w({ 25: -2.5 }));
    out.forEach((v, i) => expect(v).toBeCloseTo(i - 2.5, 5));
  });

  it('ignores _neutral, whatever its weight', () => {
    const m = parseLinearBaseline(bin(() => 1), N);
    expect(Array.from(linearDecode(m, neutral, w({ 0: 1 })))).toEqual(Array.from(neutral));
  });

  it('superposes: mouthLeft and mouthRight deltas that oppose cancel exactly (Fig. 5)', () => {
    const out = linearDecode(model, neutral, w({ 33: 1, 39: 1 }));
    expect(Array.from(out)).toEqual(Array.from(neutral));
  });

  it('writes in place when out is the neutral', () => {
    const n = neutral.slice();
    linearDecode(model, n, w({ 25: 1 }), n);
    expect(n[0]).toBe(1);
  });

  it('checks sizes', () => {
    expect(() => linearDecode(model, new Float32Array(3), w({}))).toThrow(/neutral has 3 numbers, expected 12/);
    expect(() => linearDecode(model, neutral, new Float32Array(51))).toThrow(/51 blendweights, expected 52/);
  });
});
