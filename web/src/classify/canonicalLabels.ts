/**
 * The seven canonical expressions and the label orders of the networks that produce them. The app
 * keeps neutral first (index 0), as the HMM smoothing of seed 000 requires.
 */
export const CANONICAL_LABELS = ['neutral', 'anger', 'disgust', 'fear', 'joy', 'sadness', 'surprise'] as const;
export type CanonicalLabel = (typeof CANONICAL_LABELS)[number];

/** Common synonyms (datasets, face-api, FER) → the canonical name. */
const SYNONYMS: Record<string, CanonicalLabel> = {
  neutral: 'neutral',
  anger: 'anger', angry: 'anger', mad: 'anger',
  disgust: 'disgust', disgusted: 'disgust',
  fear: 'fear', fearful: 'fear', afraid: 'fear', scared: 'fear',
  joy: 'joy', happy: 'joy', happiness: 'joy', smile: 'joy',
  sadness: 'sadness', sad: 'sadness',
  surprise: 'surprise', surprised: 'surprise',
};

/** Whether `label` is one of the seven names exactly (no synonyms). */
export function isCanonicalLabel(label: string): label is CanonicalLabel {
  return (CANONICAL_LABELS as readonly string[]).includes(label);
}

/** The canonical name of a label, or null when it is not one of the seven. */
export function canonicalName(label: string): CanonicalLabel | null {
  return SYNONYMS[label.trim().toLowerCase()] ?? null;
}

/**
 * For a network's output order, the index of each CANONICAL_LABELS entry in that output.
 * @throws when the network does not cover all seven.
 */
export function reorderIndex(networkLabels: readonly string[]): number[] {
  const names = networkLabels.map(canonicalName);
  return CANONICAL_LABELS.map((c) => {
    const i = names.indexOf(c);
    if (i < 0) throw new Error(`the network's labels (${networkLabels.join(', ')}) have no "${c}"`);
    return i;
  });
}
