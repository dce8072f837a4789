/**
 * Identity codes for the semantic face: seeded samples of the prior N(0, I) (the training
 * identities' codes are not shipped), identities encoded from a performer's recorded neutral,
 * interpolation between two and exaggeration (scaling the code away from the mean face, z = 0).
 * Pure functions; no DOM.
 */
import { seededUniform } from '../geometry/seededRandom';

/** One identity the panel offers. */
export interface Identity {
  /** Stable key: `sample:<seed>` or `face:<session id>`. */
  readonly key: string;
  readonly label: string;
  readonly zId: Float32Array;
}

/** n draws of N(0, 1) from `seed` (Box-Muller). */
export function sampleIdentityCode(n: number, seed: number): Float32Array {
  const u = seededUniform(seed * 7919 + 17);
  const out = new Float32Array(n);
  for (let i = 0; i < n; i += 2) {
    const r = Math.sqrt(-2 * Math.log(1 - u()));
    const th = 2 * Math.PI * u();
    out[i] = r * Math.cos(th);
    if (i + 1 < n) out[i + 1] = r * Math.sin(th);
  }
  return out;
}

/** The fixed samples "Sample 1..count" (seeds 1..count). */
export function sampleIdentities(nId: number, count: number): Identity[] {
  return Array.from({ length: count }, (_, i) => ({ key: `sample:${i + 1}`, label: `Sample ${i + 1}`, zId: sampleIdentityCode(nId, i + 1) }));
}

/**
 * The code the face shows: (1 − t)·a + t·b, scaled by `exaggeration` (1 = as is, 0 = the mean
 * face, 2 = twice as far from it). `t` and the scale are clamped to the slider ranges.
 */
export function blendIdentity(a: Float32Array, b: Float32Array | null, t: number, exaggeration: number, out = new Float32Array(a.length)): Float32Array {
  const tt = b ? Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) : 0;
  const s = Math.min(EXAGGERATION_RANGE.max, Math.max(EXAGGERATION_RANGE.min, Number.isFinite(exaggeration) ? exaggeration : 1));
  for (let i = 0; i < a.length; i++) out[i] = s * ((1 - tt) * a[i] + tt * (b ? b[i] : 0));
  return out;
}

/** The exaggeration slider's range. */
export const EXAGGERATION_RANGE = { min: 0, max: 2.5 } as const;
