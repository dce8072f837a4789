"""Canonical probabilities smoothed by the eq. 14 HMM (web/src/canonical/smoothing.ts).

The network's probabilities are the emission: scores = log p (floored at 1e-9) at temperature 1,
so the softmax gives p back, renormalised. The transition weights hold a label for a few frames;
the decided label needs a posterior above 0.5, else neutral ([0084]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from recognition.classify.hmm import HmmConfig, HmmState, TransitionParams, decode_label, hmm_step, initial_hmm_state, transition_matrix

from .labels import CANONICAL_LABELS

__all__ = ["CANONICAL_HMM", "CanonicalSmoother", "initial_canonical_smoother", "smooth_canonical", "decide_canonical_frame"]

# Per frame at 30 fps: leave neutral with 1 % per expression, stay in an expression 95 %.
CANONICAL_HMM = HmmConfig(
    params=TransitionParams(neutral_stay=0.94, neutral_leave=0.01, expression_stay=0.475, expression_switch=0.01),
    thresholds=np.array([0.0] + [0.5] * (len(CANONICAL_LABELS) - 1)),
    temperature=1.0,
)
_FLOOR = 1e-9


@dataclass(frozen=True)
class CanonicalSmoother:
    """The transition matrix (built once) and the forward variable."""

    transition: np.ndarray
    state: HmmState


def initial_canonical_smoother() -> CanonicalSmoother:
    """All mass on neutral, as a session starts."""
    n = len(CANONICAL_LABELS)
    return CanonicalSmoother(transition_matrix(CANONICAL_HMM.params, n), initial_hmm_state(n))


def _probabilities(p) -> np.ndarray:
    x = np.asarray(p, dtype=np.float64)
    if x.shape != (len(CANONICAL_LABELS),):
        raise ValueError(f"need {len(CANONICAL_LABELS)} probabilities in the order {', '.join(CANONICAL_LABELS)}, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("canonical probabilities must be finite")
    return x


def smooth_canonical(s: CanonicalSmoother, probabilities) -> tuple[CanonicalSmoother, np.ndarray, str]:
    """One frame: probabilities in CANONICAL_LABELS order → (smoother, posterior, label)."""
    scores = np.log(np.maximum(_probabilities(probabilities), _FLOOR))
    state, i = hmm_step(CANONICAL_HMM, s.transition, s.state, scores)
    return CanonicalSmoother(s.transition, state), state.posterior, CANONICAL_LABELS[i]


def decide_canonical_frame(probabilities) -> str:
    """One frame without temporal smoothing (a still image): the arg-max if above its threshold, else neutral."""
    return CANONICAL_LABELS[decode_label(_probabilities(probabilities), CANONICAL_HMM.thresholds)]
