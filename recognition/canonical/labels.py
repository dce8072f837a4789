"""The seven canonical expressions in the app's order, and their synonyms (web/src/classify/canonicalLabels.ts).

The order is the app's, neutral first as the HMM requires; recognition.evaluation.labels keeps the
same seven sorted, for reports. The synonyms here are the app's (they name network outputs and
set labels), a superset of the manifest's (recognition.evaluation.labels.SYNONYMS).
"""

from __future__ import annotations

__all__ = ["CANONICAL_LABELS", "canonical_name"]

CANONICAL_LABELS: tuple[str, ...] = ("neutral", "anger", "disgust", "fear", "joy", "sadness", "surprise")

_SYNONYMS: dict[str, str] = {
    "neutral": "neutral",
    "anger": "anger", "angry": "anger", "mad": "anger",
    "disgust": "disgust", "disgusted": "disgust",
    "fear": "fear", "fearful": "fear", "afraid": "fear", "scared": "fear",
    "joy": "joy", "happy": "joy", "happiness": "joy", "smile": "joy",
    "sadness": "sadness", "sad": "sadness",
    "surprise": "surprise", "surprised": "surprise",
}


def canonical_name(label: str) -> str | None:
    """The canonical name of a label (trimmed, case-insensitive), or None when it is not one of the seven."""
    return _SYNONYMS.get(label.strip().lower())
