"""Expression label vocabulary: normalisation and the canonical seven (seed 001; issue 3 item 12)."""

from __future__ import annotations

import re

__all__ = ["NEUTRAL", "CANONICAL_LABELS", "SYNONYMS", "normalise_label", "is_canonical"]

NEUTRAL = "neutral"

CANONICAL_LABELS: tuple[str, ...] = ("anger", "disgust", "fear", "joy", "neutral", "sadness", "surprise")

# Only unambiguous everyday words are mapped; anything else is a custom expression and passes through,
# because a performer's "smirk" or "tongue out" must never be folded into a canonical class.
SYNONYMS: dict[str, str] = {
    "happy": "joy",
    "happiness": "joy",
    "angry": "anger",
    "sad": "sadness",
    "surprised": "surprise",
    "fearful": "fear",
    "scared": "fear",
    "disgusted": "disgust",
}

_SPACES = re.compile(r"\s+")


def normalise_label(label: str) -> str:
    """Lower-cased, trimmed label with inner whitespace runs collapsed to one space and canonical
    synonyms mapped (``" Happy "`` → ``"joy"``); custom labels pass through otherwise unchanged.
    Idempotent. An empty result means the label was blank."""
    text = _SPACES.sub(" ", label.strip().lower())
    return SYNONYMS.get(text, text)


def is_canonical(label: str) -> bool:
    """Whether ``label`` (after normalisation) is one of the seven canonical classes."""
    return normalise_label(label) in CANONICAL_LABELS
