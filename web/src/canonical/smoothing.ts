/**
 * Canonical probabilities smoothed by the same eq. 14 HMM as custom expressions: the network's
 * probabilities are the emission (scores = log p, temperature 1, so softmax gives p back), with
 * transition weights that hold a label for a few frames. The decided label needs a posterior
 * above the threshold, else neutral ([0084]).
 */
import { hmmStep, initialHmmState, transitionMatrix, type HmmConfig, type HmmState } from '../classify/hmm';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';

export const CANONICAL_HMM: HmmConfig = {
  // Per frame at 30 fps: leave neutral with 1 % per expression, stay in an expression 95 %.
  params: { neutralStay: 0.94, neutralLeave: 0.01, expressionStay: 0.475, expressionSwitch: 0.01 },
  thresholds: Float64Array.from(CANONICAL_LABELS, (_, i) => (i === 0 ? 0 : 0.5)),
  temperature: 1,
};

export interface CanonicalSmoother {
  readonly transition: Float64Array;
  readonly state: HmmState;
}

export function initialCanonicalSmoother(): CanonicalSmoother {
  return { transition: transitionMatrix(CANONICAL_HMM.params, CANONICAL_LABELS.length), state: initialHmmState(CANONICAL_LABELS.length) };
}

/** One frame: probabilities in CANONICAL_LABELS order → posterior and label. */
export function smoothCanonical(s: CanonicalSmoother, probabilities: ArrayLike<number>): [CanonicalSmoother, { posterior: Float64Array; label: string }] {
  const scores = Float64Array.from(probabilities as ArrayLike<number>, (p) => Math.log(Math.max(p, 1e-9)));
  const { state, labelIndex } = hmmStep(CANONICAL_HMM, s.transition, s.state, scores);
  return [{ ...s, state }, { posterior: state.posterior, label: CANONICAL_LABELS[labelIndex] }];
}
