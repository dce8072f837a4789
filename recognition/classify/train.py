"""End-to-end training: standardisation, eq. 11 ensembles, cross-validated HMM fit (training time only)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from .ensemble import EnsembleState, ensemble_step, train_ensemble
from .fit import ScoredSequence, fit_transition_params
from .hmm import HmmConfig, TransitionParams
from .model import ExpressionModel
from .svm import SvmConfig

__all__ = ["LabelledRecording", "TrainConfig", "label_order", "cross_validated_scores", "train_expression_model"]


@dataclass(frozen=True)
class LabelledRecording:
    """Frames of one recording, (n, d), and the label of each frame (n strings)."""

    features: np.ndarray
    labels: Sequence[str]


@dataclass(frozen=True)
class TrainConfig:
    """Training settings; those that shape the model land in it (beta, hmm) or in ``trainedWith``."""

    seed: int = 0  # the only source of randomness (pile shuffles)
    repeats: int = 3  # t of eq. 11: fresh random pile splits per expression
    svm: SvmConfig = field(default_factory=SvmConfig)
    beta: float = 0.01  # eq. 12 decay per conflicting frame; small, as the seed says
    temperature: float = 0.5  # softmax temperature (score units) for the HMM emission
    threshold: float = 0.5  # [0084] posterior threshold, the same for every expression
    cv_folds: int = 3  # contiguous blocks per recording; 0 or 1 skips the HMM fit
    sweeps: int = 3  # line-search sweeps over the four transition weights
    objective: str = "interval_f1"  # or "frame_accuracy"; what the line search maximises
    initial_params: TransitionParams = field(default_factory=TransitionParams)
    min_std: float = 1e-6  # a constant feature gets std 1, so it cannot divide by ~0 at run time


def label_order(recordings: Sequence[LabelledRecording], neutral_label: str) -> tuple[str, ...]:
    """Neutral first, then the other labels sorted, so the order does not depend on recording order."""
    seen = {str(s) for r in recordings for s in r.labels}
    if neutral_label not in seen:
        raise ValueError(f"no frames labelled {neutral_label!r}: the neutral state needs examples")
    others = sorted(seen - {neutral_label})
    if not others:
        raise ValueError("need at least one expression besides neutral")
    return (neutral_label, *others)


def _stack(recordings: Sequence[LabelledRecording], labels: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    index = {s: i for i, s in enumerate(labels)}
    xs, ys = [], []
    for r in recordings:
        x = np.asarray(r.features, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] != len(r.labels):
            raise ValueError(f"recording has features {x.shape} but {len(r.labels)} labels")
        if not np.all(np.isfinite(x)):
            raise ValueError("training features contain non-finite values; drop those frames first")
        xs.append(x)
        ys.append(np.array([index[str(s)] for s in r.labels], dtype=np.int64))
    return np.vstack(xs), np.concatenate(ys)


def _fit_model(
    x: np.ndarray, y: np.ndarray, labels: tuple[str, ...], config: TrainConfig, params: TransitionParams, schema: str | int | float
) -> ExpressionModel:
    missing = [labels[i] for i in range(len(labels)) if not np.any(y == i)]
    if missing:
        raise ValueError(f"no training frames for {missing} (too few frames for {config.cv_folds} folds?)")
    mean = x.mean(axis=0)
    std = x.std(axis=0)
    std = np.where(std > config.min_std, std, 1.0)
    w, b, start, weights = train_ensemble(
        (x - mean) / std, y, len(labels), repeats=config.repeats, seed=config.seed, svm=config.svm
    )
    thresholds = np.full(len(labels), config.threshold)
    thresholds[0] = 0.0
    return ExpressionModel(
        labels=labels,
        feature_schema=schema,
        mean=mean,
        std=std,
        svm_w=w,
        svm_b=b,
        svm_start=start,
        initial_weights=weights,
        hmm=HmmConfig(params, thresholds, config.temperature),
        beta=config.beta,
    )


def cross_validated_scores(
    recordings: Sequence[LabelledRecording], labels: tuple[str, ...], config: TrainConfig
) -> list[ScoredSequence]:
    """Held-out ensemble scores for the HMM fit, one sequence per fold.

    Each recording is cut into ``cv_folds`` contiguous blocks; fold f trains on every other block
    of every recording. Its held-out blocks are played as one session (fresh weights, online decay
    included): the held-out frames of all-neutral recordings are replayed before, between and after
    the other blocks, because the seed assumes neutral frames between expressions, a demonstration
    recording holds one expression only, and neutral stretches cut short would reward leaving
    neutral at the slightest evidence (reusing frames is harmless: they are still held out).
    Contiguous blocks rather
    than shuffled frames, because neighbouring frames are near-duplicates and would leak.
    """
    k = config.cv_folds
    blocks, neutral_rec = [], []
    xs, ys = [], []
    offset = 0
    for r in recordings:
        x, y = _stack([r], labels)
        xs.append(x)
        ys.append(y)
        blocks.append([offset + b for b in np.array_split(np.arange(len(y)), k)])
        neutral_rec.append(bool(np.all(y == 0)))
        offset += len(y)
    x_all, y_all = np.vstack(xs), np.concatenate(ys)
    out: list[ScoredSequence] = []
    for f in range(k):
        others = [bl[f] for bl, neu in zip(blocks, neutral_rec) if not neu and bl[f].size]
        neutral = np.concatenate([bl[f] for bl, neu in zip(blocks, neutral_rec) if neu] + [np.zeros(0, np.int64)])
        order = [neutral]
        for blk in others:
            order += [blk, neutral]
        held = np.concatenate(order).astype(np.int64)
        if held.size == 0:
            continue
        train_mask = np.ones(len(y_all), dtype=bool)
        train_mask[held] = False
        model = _fit_model(x_all[train_mask], y_all[train_mask], labels, config, config.initial_params, "cv")
        state = EnsembleState(model.initial_weights.copy())
        scores = np.empty((held.size, len(labels)))
        for row, i in enumerate(held):
            state, scores[row] = ensemble_step(model, state, x_all[i])
        out.append(ScoredSequence(scores, y_all[held]))
    return out


def train_expression_model(
    recordings: Sequence[LabelledRecording],
    *,
    feature_schema: str | int | float,
    neutral_label: str = "neutral",
    config: TrainConfig = TrainConfig(),
) -> ExpressionModel:
    """Train a complete model from labelled recordings (deterministic for ``config.seed``).

    With ``cv_folds >= 2`` the four transition weights are fitted on held-out blocks first; the
    final ensembles are then trained on all frames.
    """
    labels = label_order(recordings, neutral_label)
    x, y = _stack(recordings, labels)
    params = config.initial_params
    cv: dict[str, float] = {}
    if config.cv_folds >= 2:
        thresholds = np.full(len(labels), config.threshold)
        thresholds[0] = 0.0
        seqs = cross_validated_scores(recordings, labels, config)
        params, acc, base = fit_transition_params(
            seqs, thresholds, config.temperature, start=config.initial_params, sweeps=config.sweeps, objective=config.objective
        )
        cv = {"cvObjective": config.objective, "cvScore": acc, "cvScoreAtStart": base}
    model = _fit_model(x, y, labels, config, params, feature_schema)
    trained_with = {
        "seed": config.seed,
        "t": config.repeats,
        "svmLambda": config.svm.lam,
        "svmIterations": config.svm.iterations,
        "cvFolds": config.cv_folds,
        "sweeps": config.sweeps,
        "framesPerLabel": {s: int(np.sum(y == i)) for i, s in enumerate(labels)},
        **cv,
    }
    return replace(model, trained_with=trained_with)
