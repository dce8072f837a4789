"""The blended decision of "Teach Mimic your face" (web/src/classify/decision.ts blendWithCanonical).

Per label of the personal set: custom^(1−w) · canonical^w, a product of experts, renormalised,
over the labels the canonical network also knows; a label it does not know keeps the custom
posterior. Both posteriors are floored at 1e-9 so a zero never vetoes a label outright.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .labels import canonical_name

__all__ = ["BLEND_THRESHOLD", "CANONICAL_PRIOR_WEIGHT", "blend_with_canonical"]

#: The app's fixed weight of the canonical network's posterior against the personal set's.
CANONICAL_PRIOR_WEIGHT = 0.35
#: A blended label other than neutral must clear this posterior.
BLEND_THRESHOLD = 0.5
_FLOOR = 1e-9


def blend_with_canonical(
    custom_labels: Sequence[str],
    custom_posterior,
    canonical_labels: Sequence[str],
    canonical_posterior,
    weight: float = CANONICAL_PRIOR_WEIGHT,
    threshold: float = BLEND_THRESHOLD,
) -> tuple[np.ndarray, str]:
    """(blended posterior in the custom label order, label): the top label when it clears
    ``threshold`` and is not neutral, else the set's neutral (its first label when it has none)."""
    pc = np.asarray(custom_posterior, dtype=np.float64)
    pn = np.asarray(canonical_posterior, dtype=np.float64)
    if pc.shape != (len(custom_labels),) or pn.shape != (len(canonical_labels),):
        raise ValueError(f"posteriors of shape {pc.shape} and {pn.shape} for {len(custom_labels)} and {len(canonical_labels)} labels")
    if not 0.0 <= weight <= 1.0:
        raise ValueError(f"the blend weight must be in [0, 1], got {weight}")
    known = list(canonical_labels)
    out = np.empty(len(custom_labels))
    for i, lab in enumerate(custom_labels):
        c = canonical_name(lab)
        j = known.index(c) if c in known else -1
        p = max(float(pc[i]), _FLOOR)
        out[i] = p ** (1 - weight) * max(float(pn[j]), _FLOOR) ** weight if j >= 0 else p
    out /= out.sum()
    top = int(np.argmax(out))
    neutral = next((i for i, lab in enumerate(custom_labels) if canonical_name(lab) == "neutral"), -1)
    label = custom_labels[top] if top != neutral and out[top] > threshold else custom_labels[max(0, neutral)]
    return out, label
