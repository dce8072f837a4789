/**
 * A few "motion shapes" that reproduce per-frame vertex offsets: the leading right singular
 * vectors of the frames × coordinates offset matrix, found by subspace (block power) iteration.
 * glTF animates vertices only through morph targets, so the face-mesh character's free-form
 * per-frame mesh becomes K morph targets (the shapes) and K weights per frame (the coefficients),
 * instead of one target per frame. Chunked: every row pass calls `pace.step`.
 */
import type { Pace } from './chunks';

export interface MotionBasis {
  /** K shapes, each `dims` offsets; shape k is `shapes.subarray(k·dims, (k+1)·dims)`. */
  readonly shapes: Float32Array;
  /** frames × K weights, frame-major, each in [−1, 1] (shapes are scaled to make it so). */
  readonly weights: Float32Array;
  readonly count: number;
  /** Root-mean-square reconstruction error over all coordinates, in the offsets' units. */
  readonly rmsError: number;
}

/** Deterministic pseudo-random numbers in [−1, 1] (the starting subspace; any full-rank start works). */
function seeded(n: number, seed = 20260102): Float64Array {
  const out = new Float64Array(n);
  let s = seed >>> 0;
  for (let i = 0; i < n; i++) {
    s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
    out[i] = s / 2 ** 31 - 1;
  }
  return out;
}

/** Modified Gram–Schmidt over K column vectors in place; columns that vanish are re-seeded. */
function orthonormalize(cols: Float64Array[]): void {
  for (let k = 0; k < cols.length; k++) {
    const v = cols[k];
    for (let j = 0; j < k; j++) {
      const u = cols[j];
      let d = 0;
      for (let i = 0; i < v.length; i++) d += u[i] * v[i];
      for (let i = 0; i < v.length; i++) v[i] -= d * u[i];
    }
    let norm = 0;
    for (let i = 0; i < v.length; i++) norm += v[i] * v[i];
    norm = Math.sqrt(norm);
    if (norm < 1e-12) {
      // Rank below K: any unit vector orthogonal to the others keeps the basis valid (weights ≈ 0).
      v.set(seeded(v.length, 7 + k));
      k--;
      continue;
    }
    for (let i = 0; i < v.length; i++) v[i] /= norm;
  }
}

/**
 * Fit `count` shapes to `offsets` (frames × dims, frame-major). `iterations` power steps suffice
 * for facial motion, whose energy sits in a handful of directions.
 */
export async function fitMotionBasis(
  offsets: Float32Array,
  frames: number,
  dims: number,
  count: number,
  pace: Pace,
  iterations = 4,
): Promise<MotionBasis> {
  const K = Math.max(1, Math.min(count, frames, dims));
  const start = seeded(K * dims);
  let Q: Float64Array[] = Array.from({ length: K }, (_, k) => start.slice(k * dims, (k + 1) * dims));
  orthonormalize(Q);
  const Y = new Float64Array(frames * K);
  const project = async (step0: number, steps: number) => {
    // Y = X · Q (frames × K)
    for (let f = 0; f < frames; f++) {
      const row = f * dims;
      for (let k = 0; k < K; k++) {
        const q = Q[k];
        let s = 0;
        for (let i = 0; i < dims; i++) s += offsets[row + i] * q[i];
        Y[f * K + k] = s;
      }
      if ((f & 3) === 3) await pace.step((step0 + f / frames) / steps);
    }
  };
  const steps = iterations * 2 + 1;
  for (let it = 0; it < iterations; it++) {
    await project(it * 2, steps);
    // Q = orth(Xᵀ · Y) (dims × K)
    const Z: Float64Array[] = Array.from({ length: K }, () => new Float64Array(dims));
    for (let f = 0; f < frames; f++) {
      const row = f * dims;
      for (let k = 0; k < K; k++) {
        const y = Y[f * K + k];
        if (y === 0) continue;
        const z = Z[k];
        for (let i = 0; i < dims; i++) z[i] += offsets[row + i] * y;
      }
      if ((f & 3) === 3) await pace.step((it * 2 + 1 + f / frames) / steps);
    }
    orthonormalize(Z);
    Q = Z;
  }
  await project(steps - 1, steps);

  // Scale each shape by its largest coefficient so weights stay in [−1, 1] (what DCC tools expect).
  const shapes = new Float32Array(K * dims);
  const weights = new Float32Array(frames * K);
  for (let k = 0; k < K; k++) {
    let m = 0;
    for (let f = 0; f < frames; f++) m = Math.max(m, Math.abs(Y[f * K + k]));
    const scale = m > 1e-12 ? m : 1;
    for (let i = 0; i < dims; i++) shapes[k * dims + i] = Q[k][i] * scale;
    for (let f = 0; f < frames; f++) weights[f * K + k] = Y[f * K + k] / scale;
  }
  let err = 0;
  for (let f = 0; f < frames; f++) {
    const row = f * dims;
    for (let i = 0; i < dims; i++) {
      let r = 0;
      for (let k = 0; k < K; k++) r += Y[f * K + k] * Q[k][i];
      const e = offsets[row + i] - r;
      err += e * e;
    }
    if ((f & 7) === 7) await pace.step(1);
  }
  return { shapes, weights, count: K, rmsError: Math.sqrt(err / Math.max(1, frames * dims)) };
}
