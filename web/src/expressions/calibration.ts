/**
 * "Teach Mimic your face": a guided 20-second calibration that builds a personalised canonical set
 * with the custom-expression machinery — the seven canonical expressions (neutral last), 1.5 s each
 * after a short prompt — and blends its recogniser with the canonical network (the prior).
 */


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

