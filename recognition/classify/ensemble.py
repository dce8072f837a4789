"""Per-expression SVM ensembles (seed 000, eq. 11) and their online re-weighting (eq. 12–13).

Score convention: f_k(x) is the SVM's *signed margin* w_k · z + b_k on standardised features z, and
the ensemble score is F_i(x) = Σ_k ω_k f_k(x). The seed writes eq. 11 with f_j unqualified; margins
(rather than ±1 votes) keep F informative for the softmax of eq. 14, while the conflict test of
eq. 12 uses only signs: classifier k conflicts when (f_k(x) > 0) ≠ (F_i(x) > 0). A score of exactly
0 counts as "not this expression" on both sides.

Every label, neutral included, has an ensemble (neutral's positives are the neutral frames), so the
HMM gets one score per state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import ExpressionModel
from .svm import SvmConfig, train_linear_svms

__all__ = [
    "EnsembleState",
    "pile_count",
    "train_ensemble",
    "standardise",
    "svm_input",
    "svm_margins",
    "margins_of_input",
    "score_ensembles",
    "ensemble_scores",
    "decay_weights",
    "initial_ensemble_state",
    "ensemble_step",
]


@dataclass(frozen=True)
class EnsembleState:
    """Current ensemble weights ω, (K,) aligned with the model's SVM rows; each label's block sums to 1."""

    weights: np.ndarray


def pile_count(n_positive: int, n_negative: int) -> int:
    """N of eq. 11: Σ_{j≠i} n_j / n_i rounded to the nearest integer (half up), at least 1."""
    if n_positive < 1 or n_negative < 1:
        raise ValueError(f"need positives and negatives, got {n_positive} and {n_negative}")
    return max(1, int(np.floor(n_negative / n_positive + 0.5)))


def train_ensemble(
    features: np.ndarray,
    label_index: np.ndarray,
    n_labels: int,
    *,
    repeats: int,
    seed: int,
    svm: SvmConfig = SvmConfig(),
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Train the eq. 11 ensembles of every label on standardised frames.

    For label i: positives are its frames; all other frames (neutral included) are shuffled and cut
    into N = ``pile_count`` piles of about n_i frames; one SVM per pile; repeated ``repeats`` (t)
    times with a fresh shuffle, giving tN SVMs with weight 1/(tN). Shuffles come from one
    ``numpy.random.default_rng(seed)`` consumed in label order, so the result depends only on the
    inputs and the seed.

    Returns (w (K, d), b (K,), start (L + 1,), weights (K,)) in the layout of ExpressionModel.
    """
    x = np.asarray(features, dtype=np.float64)
    y = np.asarray(label_index)
    n = x.shape[0]
    rng = np.random.default_rng(seed)
    columns: list[np.ndarray] = []  # one member-index array per SVM
    owners: list[int] = []
    start = [0]
    for li in range(n_labels):
        pos = np.flatnonzero(y == li)
        neg = np.flatnonzero(y != li)
        piles = pile_count(len(pos), len(neg))
        for _ in range(repeats):
            for pile in np.array_split(rng.permutation(neg), piles):
                columns.append(np.concatenate([pos, np.sort(pile)]))
                owners.append(li)
        start.append(len(columns))
    k = len(columns)
    member = np.zeros((n, k))
    for j, idx in enumerate(columns):
        member[idx, j] = 1.0 / len(idx)
    target = np.where(y[:, None] == np.array(owners)[None, :], 1.0, -1.0)
    w, b = train_linear_svms(x, member, target, svm)
    counts = np.diff(start)
    weights = np.repeat(1.0 / counts, counts)
    return w, b, np.array(start, dtype=np.int64), weights


def standardise(model: ExpressionModel, features: np.ndarray) -> np.ndarray:
    """z = (x − mean) / std for one frame (d,) or many (n, d); with an input transform x is first
    cut to its selected indices, so z has d_sel values.

    Raises ValueError on a wrong length or any NaN/±inf (checked on all d raw values, selected or
    not): a missing measurement has no neutral value to impute (the training mean would silently
    vote), so the caller must drop that frame.
    """
    x = np.asarray(features, dtype=np.float64)
    if x.shape[-1] != model.n_features:
        raise ValueError(f"feature vector has length {x.shape[-1]}, model expects {model.n_features}")
    bad = np.flatnonzero(~np.isfinite(x.reshape(-1, x.shape[-1])).all(axis=0))
    if bad.size:
        raise ValueError(f"feature vector has non-finite values at index {int(bad[0])}")
    t = model.transform
    if t is not None and t.selected is not None:
        x = x[..., t.selected]
    return (x - model.mean) / model.std


def svm_input(model: ExpressionModel, features: np.ndarray) -> np.ndarray:
    """What the SVMs act on, for one frame (d,) or many (n, d): the standardised features, then
    the model's projection p = components · (z − projection mean) when it has one."""
    z = standardise(model, features)
    t = model.transform
    if t is not None and t.components is not None:
        return (z - t.projection_mean) @ t.components.T
    return z


def svm_margins(model: ExpressionModel, features: np.ndarray) -> np.ndarray:
    """(K,) signed margin f_k(x) of every SVM of every label for one frame."""
    return margins_of_input(model, svm_input(model, features))


def margins_of_input(model: ExpressionModel, inputs: np.ndarray) -> np.ndarray:
    """(K,) margins of one frame's SVM input (``svm_input``), for callers that transformed it already."""
    return model.svm_w @ inputs + model.svm_b


def score_ensembles(model: ExpressionModel, state: EnsembleState, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 11 for every label: returns (scores F (L,), margins f (K,)) under the current weights."""
    margins = svm_margins(model, features)
    return ensemble_scores(model, state, margins), margins


def ensemble_scores(model: ExpressionModel, state: EnsembleState, margins: np.ndarray) -> np.ndarray:
    """Eq. 11 from one frame's margins (K,): the scores F (L,) under the current weights."""
    return np.add.reduceat(state.weights * margins, model.svm_start[:-1])


def decay_weights(model: ExpressionModel, state: EnsembleState, margins: np.ndarray, scores: np.ndarray) -> EnsembleState:
    """Eq. 12–13: ω_k ← (1 − β) ω_k where f_k's decision conflicts with its ensemble's, then each
    label's weights are renormalised to unit sum. Pure: returns a new state."""
    owner = model.svm_owner
    conflict = (margins > 0) != (scores[owner] > 0)
    w = np.where(conflict, (1.0 - model.beta) * state.weights, state.weights)
    sums = np.add.reduceat(w, model.svm_start[:-1])
    return EnsembleState(w / sums[owner])


def initial_ensemble_state(model: ExpressionModel) -> EnsembleState:
    """Weights as trained (1/(tN) per label) — the start of every session."""
    return EnsembleState(model.initial_weights.copy())


def ensemble_step(model: ExpressionModel, state: EnsembleState, features: np.ndarray) -> tuple[EnsembleState, np.ndarray]:
    """Score one frame, then decay. Returns (state for the next frame, this frame's scores (L,)).

    The scores are computed with the weights *before* this frame's decay: the decay needs the
    ensemble decision it is judged against.
    """
    scores, margins = score_ensembles(model, state, features)
    return decay_weights(model, state, margins, scores), scores
