/**
 * CLASSIFY + SMOOTH of the custom-expression recogniser (seed 000, eq. 11–14, [0084]): the
 * inference half of `recognition/classify` (Python is the reference; parity via
 * tests/vectors/classify.v1.json). No React, DOM or three.js: runs in a worker, Node and tests.
 */

export {
  FeatureVectorError,
  decayWeights,
  ensembleStep,
  initialEnsembleState,
  scoreEnsembles,
  standardise,
  svmInput,
  svmMargins,
  type EnsembleState,
} from './ensemble';
export {
  decodeLabel,
  emissionProbabilities,
  hmmStep,
  initialHmmState,
  transitionMatrix,
  type HmmConfig,
  type HmmState,
  type TransitionParams,
} from './hmm';
export {
  MODEL_FORMAT,
  MODEL_VERSION,
  ModelFormatError,
  parseExpressionModel,
  type ExpressionModel,
  type InputTransform,
} from './model';
export { initialRecognizerState, recognizeStep, type RecognizerOutput, type RecognizerState } from './recognizer';
export {
  BLEND_THRESHOLD,
  CANONICAL_PRIOR_WEIGHT,
  DEFAULT_DECISION_SETTINGS,
  INITIAL_DECISION_STATE,
  NO_EXPRESSION,
  blendWithCanonical,
  decideExpression,
  forgetLastExpression,
  showsCanonicalArtwork,
  withRestPose,
  withoutRestPose,
  type DecisionInput,
  type DecisionSettings,
  type DecisionState,
  type Expression,
  type ExpressionSource,
  type RecogniserAnswer,
} from './decision';
