"""The take format's constants and limits (schema version 1), the bounds the server's API puts on
numbers and names, and the take format's one error type.

Every number a request or a file can carry has a range, so a huge, negative or non-finite value is
refused with a message naming the field instead of reaching SQLite or the disk:

- ``MAX_DB_ID``: ids in API paths and queries (takes, sets, expressions, recordings, models, jobs,
  performers, capture sessions) are 1 … 2**63 - 1, SQLite's INTEGER range.
- ``MAX_JS_INTEGER``: whole numbers inside a take file (ids, sizes, database entries) are at most
  2**53 - 1, the largest integer JavaScript holds exactly (``Number.MAX_SAFE_INTEGER``).
- ``MAX_TAKE_MS``: a take lasts at most 24 hours; every frame time (``tMs``), ``durationMs`` and
  track time is at most this many milliseconds.
- ``MAX_FPS``: a frame rate is above 0 and at most 1000 frames per second.
- ``MAX_IMAGE_PX``: a source's width and height are at most 65535 pixels.
- ``MAX_CLOCK_MS``: an expression recording's capture times (``timestampMs``, a page or video
  clock) are within ± one year of milliseconds.

Names a user gives (takes, expression sets, expressions, performers) refuse the characters in
``FORBIDDEN_NAME_CHARS`` (see :func:`name_character_problem`).
"""

from __future__ import annotations

import unicodedata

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

MAX_DB_ID = 2**63 - 1  # SQLite's INTEGER
MAX_JS_INTEGER = 2**53 - 1  # JavaScript's Number.MAX_SAFE_INTEGER
MAX_TAKE_HOURS = 24
MAX_TAKE_MS = MAX_TAKE_HOURS * 60 * 60 * 1000  # 86_400_000
MAX_FPS = 1000
MAX_IMAGE_PX = 65_535
MAX_CLOCK_MS = 366 * 24 * 60 * 60 * 1000  # one (leap) year of milliseconds

# Characters a name may not hold. Control characters (Unicode category Cc: NUL, tab, newline, …,
# U+007F-U+009F) break the one line a name is shown on; the bidirectional embedding, override and
# isolate characters (U+202A-U+202E, U+2066-U+2069) make the text after them display in another order
# than it is stored in ("txt.exe" shown as "exe.txt"). The left-to-right and right-to-left marks
# (U+200E, U+200F) stay allowed: right-to-left names use them, and they reorder nothing but the
# neutral characters next to them.
BIDI_CONTROLS = frozenset(range(0x202A, 0x202F)) | frozenset(range(0x2066, 0x206A))
# One regular-expression class of them (JSON Schema ``pattern``s; Python, Rust and JavaScript read it alike).
FORBIDDEN_NAME_CLASS = r"\u0000-\u001F\u007F-\u009F\u202A-\u202E\u2066-\u2069"


def name_character_problem(name: str) -> str | None:
    """Why ``name`` cannot be a name, without the field: ``has a control character (U+0000) at
    character 5; remove it …``; None when every character is allowed. Positions count characters
    (code points) from 1, as web/src/takes/validate.ts counts them."""
    for i, ch in enumerate(name):
        cp = ord(ch)
        if unicodedata.category(ch) == "Cc":
            what, why = "a control character", "a name is one line of visible text"
        elif cp in BIDI_CONTROLS:
            what, why = "a bidirectional control character", "it makes the name display in another order than it is written"
        else:
            continue
        return f"has {what} (U+{cp:04X}) at character {i + 1}; remove it ({why})"
    return None


class TakeFormatError(ValueError):
    """The data is not a usable take; the message says where and what to do (shown to the user as is)."""
