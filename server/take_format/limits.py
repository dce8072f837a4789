"""The take format's constants and limits (schema version 1) and its one error type."""

from __future__ import annotations


TAKE_FORMAT = "mimic-take"
TAKE_SCHEMA_VERSION = 1
LANDMARK_VALUES = 478 * 3
BLENDSHAPE_COUNT = 52
MATRIX_VALUES = 16
CANONICAL_LABELS = ("neutral", "anger", "disgust", "fear", "joy", "sadness", "surprise")
# Geometric blocks only: HoG / LBP are too large to keep per frame (re-decoding them needs the video).
TAKE_FEATURE_BLOCKS = ("eq5", "mesh", "blendshapes")
MAX_FRAMES = 216_000  # two hours at 30 fps
MAX_NAME_CHARS = 200
MAX_LABELS = 64
MAX_SEGMENTS = MAX_FRAMES


class TakeFormatError(ValueError):
    """The data is not a usable take; the message says where and what to do (shown to the user as is)."""
