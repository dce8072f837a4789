"""CLASSIFY + SMOOTH of the custom-expression recogniser (seed 000, eq. 11–14, [0084]).

Python is the reference; ``web/src/classify`` ports the inference-time half under the same names
(camelCase) and is checked against ``tests/vectors/classify.v1.json``
(``python -m recognition.vectors_classify``).
"""

from .ensemble import (
    EnsembleState,
    decay_weights,
    ensemble_step,
    initial_ensemble_state,
    pile_count,
    score_ensembles,
    standardise,
    svm_input,
    svm_margins,
    train_ensemble,
)
from .fit import (
    DEFAULT_GRID,
    OBJECTIVES,
    ScoredSequence,
    batched_decode,
    decode_sequences,
    fit_transition_params,
    frame_accuracy,
    interval_f1,
    intervals,
    objective_scores,
)
from .hmm import (
    HmmConfig,
    HmmState,
    TransitionParams,
    decode_label,
    emission_probabilities,
    hmm_step,
    initial_hmm_state,
    transition_matrix,
)
from .model import (
    MODEL_FORMAT,
    MODEL_VERSION,
    ExpressionModel,
    InputTransform,
    ModelFormatError,
    model_from_json,
    model_to_json,
)
from .recognizer import RecognizerOutput, RecognizerState, initial_recognizer_state, recognize_step
from .svm import SvmConfig, train_linear_svms
from .train import LabelledRecording, TrainConfig, cross_validated_scores, label_order, train_expression_model

__all__ = [
    "DEFAULT_GRID",
    "MODEL_FORMAT",
    "MODEL_VERSION",
    "EnsembleState",
    "ExpressionModel",
    "HmmConfig",
    "HmmState",
    "InputTransform",
    "LabelledRecording",
    "ModelFormatError",
    "RecognizerOutput",
    "RecognizerState",
    "ScoredSequence",
    "SvmConfig",
    "TrainConfig",
    "TransitionParams",
    "OBJECTIVES",
    "batched_decode",
    "decode_sequences",
    "interval_f1",
    "intervals",
    "objective_scores",
    "cross_validated_scores",
    "decay_weights",
    "decode_label",
    "emission_probabilities",
    "ensemble_step",
    "fit_transition_params",
    "frame_accuracy",
    "hmm_step",
    "initial_ensemble_state",
    "initial_hmm_state",
    "initial_recognizer_state",
    "label_order",
    "model_from_json",
    "model_to_json",
    "pile_count",
    "recognize_step",
    "score_ensembles",
    "standardise",
    "svm_input",
    "svm_margins",
    "train_ensemble",
    "train_expression_model",
    "train_linear_svms",
    "transition_matrix",
]
