/** Ensemble + HMM as one per-frame reducer: features in, label out (port of recognizer.py). */

import { ensembleStep, initialEnsembleState, type EnsembleState } from './ensemble';
import { hmmStep, initialHmmState, type HmmState } from './hmm';
import type { ExpressionModel } from './model';

/** Per-session state: ensemble weights and the HMM forward variable. */
export interface RecognizerState {
  readonly ensemble: EnsembleState;
  readonly hmm: HmmState;
}

/** One frame's result. */
export interface RecognizerOutput {
  /** (L) eq. 11 ensemble scores, before this frame's decay. */
  readonly scores: Float64Array;
  /** (L) p(s_t | x_1..t). */
  readonly posterior: Float64Array;
  /** Index into `model.labels`. */
  readonly labelIndex: number;
  readonly label: string;
}

/** Trained weights and all HMM mass on neutral. */
export function initialRecognizerState(model: ExpressionModel): RecognizerState {
  return { ensemble: initialEnsembleState(model), hmm: initialHmmState(model.labels.length) };
}

/**
 * Score, decay, smooth and decide one frame. Pure; throws FeatureVectorError on a bad feature
 * vector (keep the previous state and skip the frame). Uses the model's prebuilt transition matrix.
 */
export function recognizeStep(
  model: ExpressionModel,
  state: RecognizerState,
  features: ArrayLike<number>,
): { state: RecognizerState; output: RecognizerOutput } {
  const ens = ensembleStep(model, state.ensemble, features);
  const hmm = hmmStep(model.hmm, model.transition, state.hmm, ens.scores);
  return {
    state: { ensemble: ens.state, hmm: hmm.state },
    output: { scores: ens.scores, posterior: hmm.state.posterior, labelIndex: hmm.labelIndex, label: model.labels[hmm.labelIndex] },
  };
}
