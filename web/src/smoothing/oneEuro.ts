/**
 * One Euro filter (Casiez, Roussel & Vogel, CHI 2012): a low-pass filter whose cutoff rises with
 * speed, so a face at rest does not jitter while fast motion does not lag.
 *
 * State-in/state-out: `oneEuroStep` never mutates its inputs, so pipeline stages stay pure. A bank
 * of filters over a Float32Array is provided for vectors (blendshapes, landmarks) and reuses its
 * buffers, because it runs per frame on up to 1,434 channels.
 */

/** Filter parameters. Defaults are tuned for face channels sampled at 15–60 Hz. */
export interface OneEuroParams {
  /** Cutoff at rest, Hz: lower = smoother at rest, more lag. */
  readonly minCutoffHz: number;
  /** How fast the cutoff rises with speed (per unit of the channel per second). */
  readonly beta: number;
  /** Cutoff for the derivative estimate, Hz. */
  readonly derivativeCutoffHz: number;
}

export const DEFAULT_ONE_EURO: OneEuroParams = { minCutoffHz: 1.2, beta: 0.7, derivativeCutoffHz: 1 };

export interface OneEuroState {
  readonly value: number;
  readonly derivative: number;
  readonly timestampMs: number;
}

function alpha(cutoffHz: number, dtS: number): number {
  const tau = 1 / (2 * Math.PI * cutoffHz);
  return 1 / (1 + tau / dtS);
}

/**
 * Filter one sample. With no previous state (or a non-advancing timestamp) the sample passes through
 * unchanged, so a new source starts without a transient.
 */
export function oneEuroStep(prev: OneEuroState | null, x: number, timestampMs: number, p: OneEuroParams): OneEuroState {
  if (!prev || !(timestampMs > prev.timestampMs) || !Number.isFinite(prev.value)) {
    return { value: x, derivative: 0, timestampMs };
  }
  const dtS = Math.min((timestampMs - prev.timestampMs) / 1000, 1);
  const dx = (x - prev.value) / dtS;
  const aD = alpha(p.derivativeCutoffHz, dtS);
  const derivative = prev.derivative + aD * (dx - prev.derivative);
  const cutoff = p.minCutoffHz + p.beta * Math.abs(derivative);
  const a = alpha(cutoff, dtS);
  return { value: prev.value + a * (x - prev.value), derivative, timestampMs };
}

/** One Euro state for a vector of channels (blendshapes, landmarks) sharing one clock. */
export interface OneEuroVectorState {
  readonly values: Float32Array;
  readonly derivatives: Float32Array;
  readonly timestampMs: number;
}

/**
 * Filter a vector sample. Returns fresh arrays (the previous state is left untouched) — a few
 * kilobytes per frame in the worker, which is cheaper than reasoning about shared buffers.
 * A length change or non-advancing time restarts the filter with the sample itself.
 */
export function oneEuroVectorStep(
  prev: OneEuroVectorState | null,
  x: ArrayLike<number>,
  timestampMs: number,
  p: OneEuroParams,
): OneEuroVectorState {
  const n = x.length;
  const values = new Float32Array(n);
  const derivatives = new Float32Array(n);
  if (!prev || prev.values.length !== n || !(timestampMs > prev.timestampMs)) {
    for (let i = 0; i < n; i++) values[i] = x[i];
    return { values, derivatives, timestampMs };
  }
  const dtS = Math.min((timestampMs - prev.timestampMs) / 1000, 1);
  const aD = alpha(p.derivativeCutoffHz, dtS);
  for (let i = 0; i < n; i++) {
    const v = prev.values[i];
    const d = prev.derivatives[i] + aD * ((x[i] - v) / dtS - prev.derivatives[i]);
    derivatives[i] = d;
    values[i] = v + alpha(p.minCutoffHz + p.beta * Math.abs(d), dtS) * (x[i] - v);
  }
  return { values, derivatives, timestampMs };
}

/**
 * A vector filter resting at `values` at `timestampMs` (derivatives zero), so the next step smooths
 * on from a value something else showed — a key-frame transition's last frame (rig/keyTransition.ts)
 * — instead of jumping back to where the filter was.
 */
export function oneEuroVectorSeed(values: ArrayLike<number>, timestampMs: number): OneEuroVectorState {
  return { values: Float32Array.from(values), derivatives: new Float32Array(values.length), timestampMs };
}
