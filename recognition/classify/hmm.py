"""Online HMM smoothing of ensemble scores (seed 000, eq. 14, [0069]–[0071], [0084]).

States are the model's labels, neutral first (index 0). The emission is the softmax of the ensemble
scores of eq. 11 at temperature ``temperature``: by Bayes with a uniform prior over expressions
([0071]) p(x_t | s_t) ∝ p(s_t | x_t), and the softmax turns margins into that posterior. The
temperature is in score units: a score gap of ``temperature`` is a factor e in emission.

Transition parameterisation ([0071], "four independent variables"): the matrix has four distinct
values, which are the four free parameters here, as non-negative *weights*; each row is divided by
its sum so it is a distribution whatever the weights are:

    neutral row:      neutral → neutral = neutral_stay,   neutral → each expression = neutral_leave
    expression i row: i → i = i → neutral = expression_stay,   i → other expression = expression_switch

The seed ties an expression's self-transition to its transition to neutral, so an expression row
puts at most 1/2 on staying; persistence of an expression comes from the emission, and flicker is
suppressed mainly by a small neutral → expression probability. The seed also assumes neutral frames
between two expressions, i.e. a small (possibly zero) ``expression_switch``. Because rows are
normalised, only the ratios neutral_stay : neutral_leave and expression_stay : expression_switch
change the matrix; the line search in ``fit`` still searches the four values, as the seed describes.

The forward recursion is kept normalised, so ``posterior`` is p(s_t | x_1..t); the chosen label is
the arg-max posterior if it is above that expression's threshold ([0084]), otherwise neutral.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "TransitionParams",
    "HmmConfig",
    "HmmState",
    "transition_matrix",
    "emission_probabilities",
    "initial_hmm_state",
    "hmm_step",
    "decode_label",
]


@dataclass(frozen=True)
class TransitionParams:
    """The four free transition weights (non-negative; each matrix row is normalised)."""

    # Defaults: neutral → neutral 0.97 and neutral → any expression 0.03 in total for 10 expressions;
    # an expression row 0.5 / 0.5 with no direct expression → expression switch.
    neutral_stay: float = 0.97
    neutral_leave: float = 0.003
    expression_stay: float = 1.0
    expression_switch: float = 0.0

    def as_tuple(self) -> tuple[float, float, float, float]:
        """The four weights in their canonical order (the order ``fit`` searches them in)."""
        return (self.neutral_stay, self.neutral_leave, self.expression_stay, self.expression_switch)

    @staticmethod
    def from_tuple(values: tuple[float, float, float, float] | list[float] | np.ndarray) -> "TransitionParams":
        """Inverse of ``as_tuple``."""
        a, b, c, d = (float(v) for v in values)
        return TransitionParams(a, b, c, d)


@dataclass(frozen=True)
class HmmConfig:
    """Everything the smoother needs besides the scores."""

    params: TransitionParams
    # (L,) posterior threshold per label; entry 0 (neutral) is unused since neutral is the fallback.
    thresholds: np.ndarray
    # Softmax temperature in ensemble-score units.
    temperature: float


@dataclass(frozen=True)
class HmmState:
    """Normalised forward variable α_t = p(s_t | x_1..t), shape (L,)."""

    posterior: np.ndarray


def transition_matrix(params: TransitionParams, n_labels: int) -> np.ndarray:
    """(L, L) row-stochastic matrix A[from, to] for neutral + (L − 1) expressions.

    Raises ValueError for negative or non-finite weights or a row whose weights sum to zero.
    """
    if n_labels < 2:
        raise ValueError(f"need neutral and at least one expression, got {n_labels} labels")
    values = np.array(params.as_tuple(), dtype=np.float64)
    if not np.all(np.isfinite(values)) or np.any(values < 0):
        raise ValueError(f"transition weights must be finite and >= 0, got {params.as_tuple()}")
    n_expr = n_labels - 1
    ns, nl, es, ex = values
    neutral_sum = ns + n_expr * nl
    expr_sum = 2.0 * es + (n_expr - 1) * ex
    if not (neutral_sum > 0 and expr_sum > 0):
        raise ValueError(f"transition weights give a zero row: {params.as_tuple()}")
    a = np.full((n_labels, n_labels), ex / expr_sum)
    a[0, 0] = ns / neutral_sum
    a[0, 1:] = nl / neutral_sum
    a[1:, 0] = es / expr_sum
    idx = np.arange(1, n_labels)
    a[idx, idx] = es / expr_sum
    return a


def emission_probabilities(scores: np.ndarray, temperature: float) -> np.ndarray:
    """Softmax of ensemble scores / temperature over the last axis ((L,) or (n, L));
    max-subtracted so it never overflows."""
    z = np.asarray(scores, dtype=np.float64) / temperature
    e = np.exp(z - np.max(z, axis=-1, keepdims=True))
    return e / np.sum(e, axis=-1, keepdims=True)


def initial_hmm_state(n_labels: int) -> HmmState:
    """All mass on neutral: a session starts from a resting face, which also keeps the very first
    frame from selecting an expression on one frame of evidence."""
    p = np.zeros(n_labels)
    p[0] = 1.0
    return HmmState(p)


def decode_label(posterior: np.ndarray, thresholds: np.ndarray) -> int:
    """[0084]: the arg-max label (lowest index on ties) if its posterior exceeds its threshold,
    else neutral (0)."""
    top = int(np.argmax(posterior))
    if top != 0 and posterior[top] > thresholds[top]:
        return top
    return 0


def hmm_step(
    config: HmmConfig, transition: np.ndarray, state: HmmState, scores: np.ndarray
) -> tuple[HmmState, int]:
    """One forward step of eq. 14: α_t ∝ e_t ⊙ (Aᵀ α_{t−1}). Pure: returns (new state, label index).

    ``transition`` is ``transition_matrix(config.params, L)``, passed in so it is built once per
    session rather than per frame.
    """
    emission = emission_probabilities(scores, config.temperature)
    alpha = emission * (transition.T @ state.posterior)
    total = float(np.sum(alpha))
    if not total > 0:
        # Every state underflowed (evidence against all reachable states): restart from the
        # evidence alone rather than emitting NaN forever.
        alpha, total = emission, float(np.sum(emission))
    posterior = alpha / total
    return HmmState(posterior), decode_label(posterior, config.thresholds)
