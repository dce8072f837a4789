"""Fitting the four HMM transition weights by a coordinate-wise grid line search (seed 000, [0071]).

The objective is the interval F1 of the decoded labels on held-out score sequences (default; it is
what the seed reports, [0076]–[0078], and unlike frame accuracy it punishes one-frame flicker as
much as a missed expression) or pooled frame accuracy. The
ensemble scores (with their online decay) do not depend on the HMM, so they are computed once per
fold (``train.cross_validated_scores``) and only the cheap forward recursion is rerun here — for all
grid values of one coordinate at once, as one batched recursion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .hmm import HmmConfig, HmmState, TransitionParams, emission_probabilities, hmm_step, initial_hmm_state, transition_matrix

__all__ = [
    "ScoredSequence",
    "DEFAULT_GRID",
    "OBJECTIVES",
    "intervals",
    "interval_f1",
    "decode_sequences",
    "frame_accuracy",
    "batched_decode",
    "objective_scores",
    "fit_transition_params",
]

# Weights are scale-free per row, so a log-spaced grid over [1e-4, 1] plus 0 (the seed's "no direct
# expression → expression transition") spans every useful ratio.
DEFAULT_GRID: tuple[float, ...] = (0.0, 1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3, 1.0)


@dataclass(frozen=True)
class ScoredSequence:
    """A held-out recording: ensemble scores (n, L) and true label indices (n,). The HMM restarts
    from neutral at its first frame. ``frames`` (n,), when known, are the indices of the scored
    frames into the concatenated frames of the recordings they came from, in play order (a frame
    replayed twice appears twice), so a caller can map scores back to its own frames."""

    scores: np.ndarray
    truth: np.ndarray
    frames: np.ndarray | None = None


OBJECTIVES = ("interval_f1", "frame_accuracy")


def intervals(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """Maximal runs of one non-neutral label as (label, first frame, end frame exclusive)."""
    x = np.asarray(labels)
    cuts = np.flatnonzero(np.diff(x)) + 1
    starts = np.concatenate([[0], cuts])
    ends = np.concatenate([cuts, [x.size]])
    return [(int(x[a]), int(a), int(b)) for a, b in zip(starts, ends) if x.size and x[a] != 0]


def interval_f1(decoded: np.ndarray, truth: np.ndarray) -> tuple[int, int, int]:
    """(matched, predicted, true) expression intervals. A predicted interval matches a true interval
    of the same label that it overlaps, one to one, earliest first. F1 = 2·matched / (pred + true)."""
    pred, true = intervals(decoded), intervals(truth)
    used = [False] * len(true)
    matched = 0
    for lab, a, b in pred:
        for j, (tl, ta, tb) in enumerate(true):
            if not used[j] and tl == lab and a < tb and ta < b:
                used[j] = True
                matched += 1
                break
    return matched, len(pred), len(true)


def _objective(decoded: list[np.ndarray], sequences: list["ScoredSequence"], objective: str) -> float:
    if objective == "frame_accuracy":
        total = sum(len(s.truth) for s in sequences)
        return sum(int(np.sum(d == s.truth)) for d, s in zip(decoded, sequences)) / max(total, 1)
    if objective == "interval_f1":
        m = p = t = 0
        for d, s in zip(decoded, sequences):
            mi, pi, ti = interval_f1(d, s.truth)
            m, p, t = m + mi, p + pi, t + ti
        return 2.0 * m / (p + t) if p + t else 1.0
    raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")


def decode_sequences(sequences: list[ScoredSequence], config: HmmConfig) -> list[np.ndarray]:
    """Decoded label indices per sequence using ``hmm_step`` itself (the reference that the batched
    search must agree with); the HMM restarts from neutral at each sequence."""
    out = []
    for seq in sequences:
        n_labels = seq.scores.shape[1]
        a = transition_matrix(config.params, n_labels)
        state: HmmState = initial_hmm_state(n_labels)
        labels = np.empty(len(seq.truth), dtype=np.int64)
        for i, scores in enumerate(seq.scores):
            state, labels[i] = hmm_step(config, a, state, scores)
        out.append(labels)
    return out


def frame_accuracy(sequences: list[ScoredSequence], config: HmmConfig) -> float:
    """Pooled fraction of frames decoded as their true label."""
    return _objective(decode_sequences(sequences, config), sequences, "frame_accuracy")


def batched_decode(
    candidates: list[TransitionParams], sequences: list[ScoredSequence], thresholds: np.ndarray, temperature: float
) -> tuple[list[np.ndarray], np.ndarray]:
    """Decode every sequence under every candidate at once: (per sequence (G, n) labels, (G,) valid).

    Same arithmetic as ``hmm_step``, vectorised over candidates; invalid candidates (a zero row)
    are decoded with an identity matrix and flagged.
    """
    n_labels = sequences[0].scores.shape[1]
    mats, valid = [], []
    for p in candidates:
        try:
            mats.append(transition_matrix(p, n_labels))
            valid.append(True)
        except ValueError:
            mats.append(np.eye(n_labels))
            valid.append(False)
    a = np.stack(mats)  # (G, L, L)
    # Every sequence at once too (padded to the longest; the padding's labels are dropped): the
    # per-frame recursion is then one short Python loop instead of one per sequence.
    lengths = [len(s.truth) for s in sequences]
    emissions = np.ones((len(sequences), max(lengths, default=0), n_labels))
    for k, seq in enumerate(sequences):
        emissions[k, : lengths[k]] = emission_probabilities(seq.scores, temperature)
    alpha = np.tile(initial_hmm_state(n_labels).posterior, (len(sequences), len(candidates), 1))  # (S, G, L)
    labels = np.empty((len(sequences), len(candidates), emissions.shape[1]), dtype=np.int64)
    for i in range(emissions.shape[1]):
        e = emissions[:, i, None, :]  # (S, 1, L)
        alpha = np.einsum("sgi,gij->sgj", alpha, a) * e
        total = alpha.sum(axis=2, keepdims=True)
        alpha = np.where(total > 0, alpha, e) / np.where(total > 0, total, e.sum(axis=2, keepdims=True))
        top = np.argmax(alpha, axis=2)  # alpha.max() is alpha at top, without an indexing pass
        labels[:, :, i] = np.where((top != 0) & (alpha.max(axis=2) > thresholds[top]), top, 0)
    out = [labels[k, :, : lengths[k]] for k in range(len(sequences))]
    return out, np.array(valid)


def objective_scores(
    candidates: list[TransitionParams],
    sequences: list[ScoredSequence],
    thresholds: np.ndarray,
    temperature: float,
    objective: str = "interval_f1",
) -> np.ndarray:
    """(G,) objective of each candidate; −inf for an invalid one."""
    decoded, valid = batched_decode(candidates, sequences, thresholds, temperature)
    vals = [_objective([d[gi] for d in decoded], sequences, objective) for gi in range(len(candidates))]
    return np.where(valid, np.array(vals), -np.inf)


def fit_transition_params(
    sequences: list[ScoredSequence],
    thresholds: np.ndarray,
    temperature: float,
    *,
    start: TransitionParams = TransitionParams(),
    grid: tuple[float, ...] = DEFAULT_GRID,
    sweeps: int = 3,
    objective: str = "interval_f1",
) -> tuple[TransitionParams, float, float]:
    """Multi-dimensional line search: for each of the four weights in turn, try every grid value
    with the others fixed and keep the best; repeat for ``sweeps`` sweeps or until a sweep changes
    nothing. Ties keep the current value (then the earliest grid value), so the result is
    deterministic and never scores below ``start``.

    Returns (best params, its objective, the objective of ``start``).
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    if not sequences:
        raise ValueError("no held-out sequences to fit on")
    current = list(start.as_tuple())
    base = float(objective_scores([start], sequences, thresholds, temperature, objective)[0])
    best = base
    for _ in range(sweeps):
        changed = False
        for coord in range(4):
            values = [current[coord]] + [v for v in grid if v != current[coord]]
            cands = []
            for v in values:
                c = list(current)
                c[coord] = v
                cands.append(TransitionParams.from_tuple(c))
            vals = objective_scores(cands, sequences, thresholds, temperature, objective)
            pick = int(np.argmax(vals))  # first maximum: the current value wins ties
            if vals[pick] > best:
                best, current[coord], changed = float(vals[pick]), values[pick], True
        if not changed:
            break
    return TransitionParams.from_tuple(current), best, base
