"""The canonical expression labels and the label conventions of the datasets users have.

Canonical order (the network's 7 outputs, index = position):
    0 anger, 1 disgust, 2 fear, 3 joy, 4 neutral, 5 sadness, 6 surprise
(seed 001's seven classes, alphabetical; seed 000 [0055]: six canonical expressions + neutral).
"""

from __future__ import annotations

CANONICAL_LABELS: tuple[str, ...] = ("anger", "disgust", "fear", "joy", "neutral", "sadness", "surprise")
NUM_CLASSES = len(CANONICAL_LABELS)

#: Other spellings met in dataset folders and label files (lower-case) -> canonical label.
SYNONYMS: dict[str, str] = {
    "angry": "anger", "mad": "anger",
    "disgusted": "disgust", "disgusting": "disgust",
    "fearful": "fear", "afraid": "fear", "scared": "fear",
    "happy": "joy", "happiness": "joy", "smile": "joy", "joyful": "joy",
    "neutrality": "neutral", "calm": "neutral",
    "sad": "sadness",
    "surprised": "surprise", "suprise": "surprise",
}

#: FER2013's `emotion` column: 0=Angry, 1=Disgust, 2=Fear, 3=Happy, 4=Sad, 5=Surprise, 6=Neutral.
FER2013_CODES: dict[int, str] = {0: "anger", 1: "disgust", 2: "fear", 3: "joy", 4: "sadness", 5: "surprise", 6: "neutral"}

#: CK+ Emotion/*_emotion.txt codes. 2 = contempt has no canonical class (see datasets.load_ckplus).
CKPLUS_CODES: dict[int, str] = {0: "neutral", 1: "anger", 2: "contempt", 3: "disgust", 4: "fear", 5: "joy",
                                6: "sadness", 7: "surprise"}


class LabelError(ValueError):
    """A label name that is neither canonical nor a known synonym."""


def canonical_label(name: str) -> str:
    """'Happy' -> 'joy', 'anger' -> 'anger'; raises LabelError for anything unknown."""
    key = str(name).strip().lower().replace("-", "_").replace(" ", "_")
    if key in CANONICAL_LABELS:
        return key
    if key in SYNONYMS:
        return SYNONYMS[key]
    raise LabelError(f"unknown expression label {name!r}; expected one of {', '.join(CANONICAL_LABELS)} "
                     f"or a synonym ({', '.join(sorted(SYNONYMS))})")


def label_index(name: str) -> int:
    """Index of a label (synonyms allowed) in CANONICAL_LABELS."""
    return CANONICAL_LABELS.index(canonical_label(name))
