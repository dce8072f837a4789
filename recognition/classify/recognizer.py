"""Ensemble + HMM as one per-frame reducer: features in, label out (what the browser runs)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .ensemble import EnsembleState, ensemble_step, initial_ensemble_state
from .hmm import HmmState, hmm_step, initial_hmm_state, transition_matrix
from .model import ExpressionModel

__all__ = ["RecognizerState", "RecognizerOutput", "initial_recognizer_state", "recognize_step"]


@dataclass(frozen=True)
class RecognizerState:
    """Per-session state: ensemble weights and the HMM forward variable."""

    ensemble: EnsembleState
    hmm: HmmState


@dataclass(frozen=True)
class RecognizerOutput:
    """One frame's result."""

    scores: np.ndarray  # (L,) eq. 11 ensemble scores, before this frame's decay
    posterior: np.ndarray  # (L,) p(s_t | x_1..t)
    label_index: int  # index into model.labels
    label: str


def initial_recognizer_state(model: ExpressionModel) -> RecognizerState:
    """Trained weights and all HMM mass on neutral."""
    return RecognizerState(initial_ensemble_state(model), initial_hmm_state(model.n_labels))


def recognize_step(
    model: ExpressionModel, state: RecognizerState, features: np.ndarray, transition: np.ndarray | None = None
) -> tuple[RecognizerState, RecognizerOutput]:
    """Score, decay, smooth and decide one frame. Pure; raises ValueError on a bad feature vector
    (the state is then unchanged, so the caller can skip the frame). Pass ``transition`` to avoid
    rebuilding the matrix every frame."""
    a = transition if transition is not None else transition_matrix(model.hmm.params, model.n_labels)
    ens, scores = ensemble_step(model, state.ensemble, features)
    hmm, label = hmm_step(model.hmm, a, state.hmm, scores)
    return RecognizerState(ens, hmm), RecognizerOutput(scores, hmm.posterior, label, model.labels[label])
