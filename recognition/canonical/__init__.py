"""Reference of the canonical recogniser as the app runs it (web/src/canonical, web/src/expressions).

- ``labels``: the app's order of the seven canonical expressions (neutral first) and the synonym
  map that names a label canonically (web/src/classify/canonicalLabels.ts).
- ``smoothing``: the network's probabilities through the eq. 14 HMM with ``CANONICAL_HMM``
  (web/src/canonical/smoothing.ts).
- ``blend``: the personal set of "Teach Mimic your face" × the canonical network, a product of
  experts (web/src/classify/decision.ts ``blendWithCanonical``); the whole per-frame decision that
  uses it is recognition.classify.decision.

The TypeScript code is the port; both agree on tests/vectors/canonical_recogniser.v1.json, written
by ``python -m recognition.canonical.vectors``.
"""

from .blend import CANONICAL_PRIOR_WEIGHT, blend_with_canonical
from .labels import CANONICAL_LABELS, canonical_name
from .smoothing import (
    CANONICAL_HMM,
    CanonicalSmoother,
    decide_canonical_frame,
    initial_canonical_smoother,
    smooth_canonical,
)

__all__ = [
    "CANONICAL_HMM", "CANONICAL_LABELS", "CANONICAL_PRIOR_WEIGHT", "CanonicalSmoother", "blend_with_canonical",
    "canonical_name", "decide_canonical_frame", "initial_canonical_smoother", "smooth_canonical",
]
