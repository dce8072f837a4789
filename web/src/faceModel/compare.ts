/**
 * Numbers the VAE-vs-linear demos show: per-vertex distance between two meshes, mouth width, and
 * the demos' blendweight vectors. Pure; meshes are nVertices × 3 cm.
 */
import { LINEAR_WEIGHT_COUNT } from './linear';

/** Mouth corners (MediaPipe face mesh). */
export const MOUTH_CORNERS = [61, 291] as const;

export interface MeshDistance {
  readonly meanMm: number;
  readonly maxMm: number;
}

/** Per-vertex Euclidean distance a–b in mm into `outMm` (nVertices), with its mean and max. */
export function vertexDistances(a: ArrayLike<number>, b: ArrayLike<number>, outMm = new Float32Array(a.length / 3)): MeshDistance & { perVertexMm: Float32Array } {
  if (a.length !== b.length) throw new Error(`meshes differ in size: ${a.length} vs ${b.length} numbers`);
  let sum = 0;
  let max = 0;
  for (let i = 0; i < outMm.length; i++) {
    const d = 10 * Math.hypot(a[3 * i] - b[3 * i], a[3 * i + 1] - b[3 * i + 1], a[3 * i + 2] - b[3 * i + 2]);
    outMm[i] = d;
    sum += d;
    if (d > max) max = d;
  }
  return { meanMm: outMm.length ? sum / outMm.length : 0, maxMm: max, perVertexMm: outMm };
}

/** Distance between the mouth corners, cm. */
export function mouthWidthCm(v: ArrayLike<number>): number {
  const [l, r] = MOUTH_CORNERS;
  return Math.hypot(v[3 * l] - v[3 * r], v[3 * l + 1] - v[3 * r + 1], v[3 * l + 2] - v[3 * r + 2]);
}

/** (1 − t)·a + t·b. */
export function lerpArrays(a: ArrayLike<number>, b: ArrayLike<number>, t: number, out = new Float32Array(a.length)): Float32Array {
  for (let i = 0; i < out.length; i++) out[i] = a[i] + (b[i] - a[i]) * t;
  return out;
}

/** 52 blendweights, zero but for the named ones (unknown names throw). */
export function weightsWith(names: readonly string[], values: Readonly<Record<string, number>>): Float32Array {
  const w = new Float32Array(LINEAR_WEIGHT_COUNT);
  for (const [name, v] of Object.entries(values)) {
    const i = names.indexOf(name);
    if (i < 0) throw new Error(`unknown blendweight "${name}"`);
    w[i] = v;
  }
  return w;
}

/** The sweep's auto-play: a triangle wave over [lo, hi] with the given period, at time tMs. */
export function sweepValue(tMs: number, periodMs: number, lo = -2.5, hi = 2.5): number {
  const phase = (((tMs % periodMs) + periodMs) % periodMs) / periodMs;
  const tri = phase < 0.5 ? phase * 2 : 2 - phase * 2;
  return lo + (hi - lo) * tri;
}
