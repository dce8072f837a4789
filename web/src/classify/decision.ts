/**
 * The expression decision: one pure reducer that turns a frame's two recognisers (the active
 * custom set, the canonical network) into the one expression everything downstream shows — the
 * cutout's artwork, the mesh characters, the take's track, the probability plot, `npm run eval`.
 * The tracking worker runs it at the end of every frame (inference/pipeline.ts); its answer is
 * `FrameResult.expression`.
 *
 * Python is the reference (recognition/classify/decision.py); both agree on
 * tests/vectors/decision.v1.json (`python -m recognition.classify.decision_vectors`).
 */
import { canonicalName } from './canonicalLabels';

/** How much the canonical network's posterior counts against a calibration set's (0..1). */
export const CANONICAL_PRIOR_WEIGHT = 0.35;
/** A blended label other than neutral must clear this posterior. */
export const BLEND_THRESHOLD = 0.5;

export interface DecisionSettings {
  /** The active set is a calibration set ("Teach Mimic your face"): blend it with the network. */
  readonly blendCanonical: boolean;
  /** The network's weight in the blend. */
  readonly canonicalWeight: number;
  readonly blendThreshold: number;
}

export const DEFAULT_DECISION_SETTINGS: DecisionSettings = {
  blendCanonical: false,
  canonicalWeight: CANONICAL_PRIOR_WEIGHT,
  blendThreshold: BLEND_THRESHOLD,
};

/**
 * A set of canonical expressions only (what "Teach Mimic your face" makes) is a calibration set:
 * it runs blended with the network, live and when a take is re-decoded.
 */
export function blendsWithCanonical(labels: readonly string[]): boolean {
  return labels.length > 0 && labels.every((l) => canonicalName(l) !== null);
}

/**
 * Where the label came from: the custom set alone, the set blended with the network, the network
 * alone, or nothing (no face, or no recogniser has answered yet: neutral, the automatic rig's artwork).
 */
export type ExpressionSource = 'custom' | 'blend' | 'canonical' | 'none';

export interface Expression {
  readonly label: string;
  readonly source: ExpressionSource;
  /** The order of `posterior`: the set's labels (custom, blend), CANONICAL_LABELS (canonical), none. */
  readonly labels: readonly string[];
  /**
   * The posterior the label was decided from (blended for 'blend'), or null for 'none'. The
   * recogniser's own buffer, not a copy: every reader only reads it, and each step makes a new one.
   */
  readonly posterior: ArrayLike<number> | null;
  /** No recogniser decided this frame (a face, but the set had no input yet): the last answer holds. */
  readonly held: boolean;
}

/** A recogniser's answer for one frame: its labels, smoothed posterior and thresholded label. */
export interface RecogniserAnswer {
  readonly labels: readonly string[];
  readonly posterior: ArrayLike<number>;
  readonly label: string;
}

export interface DecisionInput {
  /** The landmarker found a face on this frame. */
  readonly face: boolean;
  /** The custom set's answer, or null (no set, no features, or its `cnn` input has not arrived). */
  readonly recognition: RecogniserAnswer | null;
  /** The canonical network's latest answer for this face, or null (off, paused, not loaded). */
  readonly canonical: RecogniserAnswer | null;
}

export interface DecisionState {
  /** The network's label at "Set rest pose" (a face that smiles at rest reads as joy), which then counts as neutral. */
  readonly restCanonicalLabel: string | null;
  /** The network's label on the last frame ("Set rest pose" takes it). */
  readonly lastCanonicalLabel: string | null;
  /** The last frame's answer. */
  readonly last: Expression | null;
}

export const INITIAL_DECISION_STATE: DecisionState = { restCanonicalLabel: null, lastCanonicalLabel: null, last: null };

export const NO_EXPRESSION: Expression = { label: 'neutral', source: 'none', labels: [], posterior: null, held: false };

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
  threshold = BLEND_THRESHOLD,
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

/**
 * One frame's expression. In order:
 * - no face: nothing to show (neutral, source 'none');
 * - the custom set answered: its label, or with a calibration set (and a network answer) the blend;
 * - a face the set could not decide (its `cnn` input is still on its way, or the features failed)
 *   after it had decided: the last answer holds, so the artwork does not flick to another source;
 * - the network answered: its label, the rest-pose label counting as neutral;
 * - otherwise none.
 */
export function decideExpression(state: DecisionState, input: DecisionInput, settings: DecisionSettings): [DecisionState, Expression] {
  const lastCanonicalLabel = input.face && input.canonical ? input.canonical.label : null;
  const next = (e: Expression): [DecisionState, Expression] => [{ ...state, lastCanonicalLabel, last: e }, e];
  if (!input.face) return next(NO_EXPRESSION);
  const rc = input.recognition;
  const cn = input.canonical;
  if (rc) {
    if (settings.blendCanonical && cn) {
      const b = blendWithCanonical(rc.labels, rc.posterior, cn.labels, cn.posterior, settings.canonicalWeight, settings.blendThreshold);
      return next({ label: b.label, source: 'blend', labels: rc.labels, posterior: b.posterior, held: false });
    }
    return next({ label: rc.label, source: 'custom', labels: rc.labels, posterior: rc.posterior, held: false });
  }
  const last = state.last;
  if (last && (last.source === 'custom' || last.source === 'blend')) return next(last.held ? last : { ...last, held: true });
  if (cn) {
    const label = cn.label === state.restCanonicalLabel ? 'neutral' : cn.label;
    return next({ label, source: 'canonical', labels: cn.labels, posterior: cn.posterior, held: false });
  }
  return next(NO_EXPRESSION);
}

/** "Set rest pose": the network's label of the last frame counts as neutral from now on. */
export function withRestPose(state: DecisionState): DecisionState {
  return { ...state, restCanonicalLabel: state.lastCanonicalLabel };
}

/** The rest pose cleared, or the network switched (its labels at rest are another's). */
export function withoutRestPose(state: DecisionState): DecisionState {
  return { ...state, restCanonicalLabel: null };
}

/** A new source or another set: nothing to hold (the rest pose stays). */
export function forgetLastExpression(state: DecisionState): DecisionState {
  return { ...state, last: null };
}

/** Whether the cutout shows the canonical artwork for this expression (else the set's bindings). */
export function showsCanonicalArtwork(e: Expression): boolean {
  return e.source === 'canonical' || e.source === 'none';
}
