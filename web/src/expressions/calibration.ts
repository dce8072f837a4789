/**
 * "Teach Mimic your face": a guided 20-second calibration that builds a personalised canonical set
 * with the custom-expression machinery — the seven canonical expressions (neutral last), 1.5 s each
 * after a short prompt — and blends its recogniser with the canonical network (the prior).
 */
import { canonicalName } from '../canonical/labels';

/** Prompted in this order; neutral last, once the face has relaxed from the others. */
export const CALIBRATION_STEPS = [
  { label: 'joy', prompt: 'Smile — joy' },
  { label: 'surprise', prompt: 'Raise your brows, open your mouth — surprise' },
  { label: 'anger', prompt: 'Frown, press your lips — anger' },
  { label: 'sadness', prompt: 'Lower the corners of your mouth — sadness' },
  { label: 'disgust', prompt: 'Wrinkle your nose, raise your upper lip — disgust' },
  { label: 'fear', prompt: 'Eyes wide, lips stretched — fear' },
  { label: 'neutral', prompt: 'Relax your face — neutral' },
] as const;

export const CALIBRATION_PROMPT_MS = 800;
export const CALIBRATION_TAKE_MS = 1500;

/** Total time of the prompts and takes (training comes after, ~1 s). */
export const CALIBRATION_MS = CALIBRATION_STEPS.length * (CALIBRATION_PROMPT_MS + CALIBRATION_TAKE_MS);

/** How much the canonical network's posterior counts against the personalised set's (0..1). */
export const CANONICAL_PRIOR_WEIGHT = 0.35;

/**
 * The blended decision: per label, custom^(1−w) · canonical^w (a product of experts, renormalised),
 * over the custom set's labels that the canonical network also knows; a label the network does not
 * know keeps the custom posterior. Returns the blended posterior (custom label order) and label
 * (neutral unless the top label clears `threshold`).
 */
export function blendWithCanonical(
  customLabels: readonly string[],
  customPosterior: ArrayLike<number>,
  canonicalLabels: readonly string[],
  canonicalPosterior: ArrayLike<number>,
  weight = CANONICAL_PRIOR_WEIGHT,
  threshold = 0.5,
): { posterior: Float64Array; label: string } {
  const n = customLabels.length;
  const out = new Float64Array(n);
  let sum = 0;
  for (let i = 0; i < n; i++) {
    const c = canonicalName(customLabels[i]);
    const j = c ? canonicalLabels.indexOf(c) : -1;
    const pc = Math.max(customPosterior[i], 1e-9);
    out[i] = j >= 0 ? Math.pow(pc, 1 - weight) * Math.pow(Math.max(canonicalPosterior[j], 1e-9), weight) : pc;
    sum += out[i];
  }
  for (let i = 0; i < n; i++) out[i] /= sum;
  let top = 0;
  for (let i = 1; i < n; i++) if (out[i] > out[top]) top = i;
  const neutral = customLabels.findIndex((l) => canonicalName(l) === 'neutral');
  const label = top !== neutral && out[top] > threshold ? customLabels[top] : customLabels[Math.max(0, neutral)];
  return { posterior: out, label };
}
