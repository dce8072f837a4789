"""The expression decision: the reference of web/src/classify/decision.ts ``decideExpression``.

One pure reducer turns a frame's two recognisers — the active custom set and the canonical network —
into the one expression the app shows (cutout artwork, mesh characters, takes, the plot) and the
eval scores. In order:

- no face: nothing to show (neutral, source ``none``);
- the custom set answered: its label, or with a calibration set and a network answer their blend
  (recognition.canonical.blend, a product of experts);
- a face the set could not decide after it had decided (its ``cnn`` input is on its way, or the
  features failed): the last answer holds;
- the network answered: its label, the label it gave at "Set rest pose" counting as neutral;
- otherwise none.

Both implementations agree on tests/vectors/decision.v1.json (``python -m recognition.classify.decision_vectors``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from recognition.canonical.blend import BLEND_THRESHOLD, CANONICAL_PRIOR_WEIGHT, blend_with_canonical

__all__ = [
    "DecisionSettings",
    "DecisionState",
    "Expression",
    "NO_EXPRESSION",
    "RecogniserAnswer",
    "decide_expression",
    "forget_last_expression",
    "with_rest_pose",
    "without_rest_pose",
]


@dataclass(frozen=True)
class DecisionSettings:
    """``blend_canonical``: the active set is a calibration set ("Teach Mimic your face")."""

    blend_canonical: bool = False
    canonical_weight: float = CANONICAL_PRIOR_WEIGHT
    blend_threshold: float = BLEND_THRESHOLD


@dataclass(frozen=True)
class RecogniserAnswer:
    """One recogniser's answer for a frame: labels, smoothed posterior (in that order), thresholded label."""

    labels: tuple[str, ...]
    posterior: np.ndarray
    label: str

    @staticmethod
    def of(labels: Sequence[str], posterior, label: str) -> RecogniserAnswer:
        return RecogniserAnswer(tuple(labels), np.asarray(posterior, dtype=np.float64), label)


@dataclass(frozen=True)
class Expression:
    """``source``: custom | blend | canonical | none; ``held``: no recogniser decided, the last answer holds."""

    label: str
    source: str
    labels: tuple[str, ...]
    posterior: np.ndarray | None
    held: bool = False


NO_EXPRESSION = Expression("neutral", "none", (), None)


@dataclass(frozen=True)
class DecisionState:
    rest_canonical_label: str | None = None
    last_canonical_label: str | None = None
    last: Expression | None = None


def decide_expression(
    state: DecisionState,
    face: bool,
    recognition: RecogniserAnswer | None,
    canonical: RecogniserAnswer | None,
    settings: DecisionSettings = DecisionSettings(),
) -> tuple[DecisionState, Expression]:
    """One frame: (next state, expression). See the module docstring for the order of the rules."""
    last_canonical = canonical.label if face and canonical is not None else None

    def out(e: Expression) -> tuple[DecisionState, Expression]:
        return replace(state, last_canonical_label=last_canonical, last=e), e

    if not face:
        return out(NO_EXPRESSION)
    if recognition is not None:
        if settings.blend_canonical and canonical is not None:
            posterior, label = blend_with_canonical(recognition.labels, recognition.posterior, canonical.labels,
                                                    canonical.posterior, settings.canonical_weight, settings.blend_threshold)
            return out(Expression(label, "blend", recognition.labels, posterior))
        return out(Expression(recognition.label, "custom", recognition.labels, recognition.posterior.copy()))
    last = state.last
    if last is not None and last.source in ("custom", "blend"):
        return out(last if last.held else replace(last, held=True))
    if canonical is not None:
        label = "neutral" if canonical.label == state.rest_canonical_label else canonical.label
        return out(Expression(label, "canonical", canonical.labels, canonical.posterior.copy()))
    return out(NO_EXPRESSION)


def with_rest_pose(state: DecisionState) -> DecisionState:
    """"Set rest pose": the network's label of the last frame counts as neutral from now on."""
    return replace(state, rest_canonical_label=state.last_canonical_label)


def without_rest_pose(state: DecisionState) -> DecisionState:
    """The rest pose cleared, or the network switched."""
    return replace(state, rest_canonical_label=None)


def forget_last_expression(state: DecisionState) -> DecisionState:
    """A new source or another set: nothing to hold (the rest pose stays)."""
    return replace(state, last=None)
