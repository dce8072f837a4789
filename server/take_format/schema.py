"""The take format, schema version 1, as pydantic models: the one description of its shape.

These classes are the source of ``schemas/take.v1.schema.json`` (JSON Schema) and of the TypeScript
types in web/src/formats/schema.d.ts (``npm run gen:api`` writes both; ``npm test`` checks they are
current). They say everything a schema can say: types, required fields, enums, fixed lengths, ranges
(limits.py: times within 24 hours, ids and counts JavaScript holds exactly), names without control
or bidirectional control characters.
What it cannot say — times that increase, a track that covers the take, labels that belong to the
recognizer, lengths that depend on another field — is checked in ``validate.py``.

Field names are the wire's camelCase verbatim. Unknown keys are dropped (a newer tool may add some),
except inside ``features`` where an unknown block is an error (a take never keeps HoG or LBP).
"""

from __future__ import annotations

import math
import sys
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field
from pydantic_core import PydanticCustomError

from recognition.features.schema import block_size

from .limits import (
    BLENDSHAPE_COUNT,
    CANONICAL_LABELS,
    LANDMARK_VALUES,
    MATRIX_VALUES,
    FORBIDDEN_NAME_CLASS,
    MAX_FPS,
    MAX_FRAMES,
    MAX_IMAGE_PX,
    MAX_JS_INTEGER,
    MAX_LABELS,
    MAX_NAME_CHARS,
    MAX_SEGMENTS,
    MAX_TAKE_MS,
    TAKE_FORMAT,
    TAKE_SCHEMA_VERSION,
)

MAX_LABEL_CHARS = 64


def type_name(v: Any) -> str:
    """How a message names the JSON type of ``v`` (``a number``, ``null``, ...)."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, list):
        return "a list"
    return "an object"


def _is_number(v: Any) -> bool:
    return type(v) in (int, float)


_MAX_DOUBLE = sys.float_info.max


def _whole(v: Any) -> Any:
    # JavaScript has one number type, so 3.0 is a whole number; a boolean is not a number.
    if type(v) is int:
        if abs(v) > _MAX_DOUBLE:  # past any double: JavaScript reads it as Infinity
            raise PydanticCustomError("finite_number", "must be finite", {})
        return v  # the range (le) says what is too large
    if type(v) is float and not math.isfinite(v):
        raise PydanticCustomError("finite_number", "must be finite", {})
    if not _is_number(v) or v != int(v):
        raise PydanticCustomError("whole_number", "must be a whole number", {"got": v})
    return int(v)


def _number_list(length: int | None, what: str = ""):
    """A list of finite numbers, of ``length`` when given; ``what`` explains the length in messages."""

    def check(v: Any) -> Any:
        if not isinstance(v, list):
            raise PydanticCustomError("number_list", "must be a list of numbers", {"got": v})
        if length is not None and len(v) != length:
            raise PydanticCustomError("list_length", "has the wrong length", {"count": len(v), "expected": length, "what": what})
        return v

    schema: dict[str, Any] = {} if length is None else {"min_length": length, "max_length": length}
    return Annotated[list[Number], Field(**schema), BeforeValidator(check)]


def _video_type(v: Any) -> Any:
    if isinstance(v, str) and not v.startswith("video/"):
        raise PydanticCustomError("blank", "is empty", {}) if v.strip() == "" else PydanticCustomError("video_type", "must be a video type", {"got": v})
    return v


def _not_blank(v: Any) -> Any:
    if isinstance(v, str) and v.strip() == "":
        raise PydanticCustomError("blank", "is empty", {})
    return v


class _Part(BaseModel):
    model_config = ConfigDict(extra="ignore", strict=True, json_schema_serialization_defaults_required=True)


# Strict: a string or a boolean is not a number here, as in JavaScript; integers count as numbers.
Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
# A time in a take (limits.MAX_TAKE_MS: a take lasts at most 24 hours).
TakeTime = Annotated[Number, Field(le=MAX_TAKE_MS)]
# Whole numbers JavaScript holds exactly (limits.MAX_JS_INTEGER).
WholeNumber = Annotated[int, Field(ge=0, le=MAX_JS_INTEGER), BeforeValidator(_whole)]
Pixels = Annotated[int, Field(ge=0, le=MAX_IMAGE_PX), BeforeValidator(_whole)]
Id = Annotated[int, Field(ge=1, le=MAX_JS_INTEGER, description="A server id (1, 2, ...)."), BeforeValidator(_whole)]
# Something visible, and none of limits.FORBIDDEN_NAME_CLASS (control and bidirectional control characters).
NAME_PATTERN = rf"^[^{FORBIDDEN_NAME_CLASS}]*[^\s{FORBIDDEN_NAME_CLASS}][^{FORBIDDEN_NAME_CLASS}]*$"
Name = Annotated[str, Field(min_length=1, max_length=MAX_NAME_CHARS, pattern=NAME_PATTERN), BeforeValidator(_not_blank)]
Label = Annotated[str, Field(min_length=1, max_length=MAX_LABEL_CHARS, pattern=r"\S"), BeforeValidator(_not_blank)]
Labels = Annotated[list[Label], Field(min_length=1, max_length=MAX_LABELS, description="Distinct label names, neutral first.")]
Blendshapes = Annotated[_number_list(BLENDSHAPE_COUNT), Field(description="52 scores in BLENDSHAPE_NAMES order (common/blendshapes.json).")]


class TakeSource(_Part):
    """Where the performance came from."""

    kind: Literal["camera", "file"]
    label: Annotated[str, Field(max_length=MAX_NAME_CHARS, description="Camera label or file name, for the list.")]
    widthPx: Pixels
    heightPx: Pixels


class TakeCharacterRef(_Part):
    """The character the take was recorded with (replay may use any other)."""

    kind: Literal["cutout", "mesh"]
    id: Annotated[str, Field(min_length=1, max_length=MAX_LABEL_CHARS, pattern=r"\S"), BeforeValidator(_not_blank)]


class TakeRecognizerRef(_Part):
    """The custom-expression set and model that produced the live labels, when one was active."""

    setId: Id | None = None
    modelId: Id | None = None
    setName: Annotated[str, Field(max_length=MAX_NAME_CHARS)] | None = None
    labels: Annotated[Labels, Field(description="The model's labels, neutral first; frames[i].posterior is in this order.")]
    blocks: Annotated[list[str], Field(description='Feature blocks the model read, e.g. ["eq5", "mesh", "blendshapes"].')]


class TakeHeadPose(_Part):
    yawRad: Number
    pitchRad: Number
    rollRad: Number
    translationCm: Annotated[_number_list(3), Field(json_schema_extra={"prefixItems": [{"type": "number"}] * 3})]


def _absent_if_none(v: Any) -> bool:
    return v is None


def _absent_not_null(schema: dict[str, Any]) -> None:
    for prop in schema["properties"].values():
        if prop.get("default", 0) is None:
            prop.pop("default")  # absent, not null


RETARGET_LABEL_SOURCES = ("construction", "network", "user")
#: Stylised rigs have 12-30 controls (web/src/characters/mesh/stylised/rig.ts); room for a user's character.
MAX_RETARGET_CONTROLS = 64


def _unit_controls(v: Any) -> Any:
    if isinstance(v, list) and any(_is_number(x) and not 0 <= x <= 1 for x in v):
        raise PydanticCustomError("control_range", "must hold control values in [0, 1]", {})
    return v


class TakeRetarget(_Part):
    """The pose perceptual retargeting (seed 001) or the rig regressor (seed 002) gave one character: its controls and the nearest database entry."""

    characterId: Annotated[str, Field(min_length=1, max_length=MAX_LABEL_CHARS, pattern=r"\S"), BeforeValidator(_not_blank)]
    mode: Literal["perceptual", "blend", "regressed"]
    entry: Annotated[WholeNumber, Field(description="The database entry (line of the character's entries.jsonl); in regressed mode the nearest one.")]
    label: Literal[CANONICAL_LABELS]  # type: ignore[valid-type]
    labelSource: Literal[RETARGET_LABEL_SOURCES]  # type: ignore[valid-type]
    controls: Annotated[
        list[Number], Field(min_length=1, max_length=MAX_RETARGET_CONTROLS, description="The character's controls in rig order, each in [0, 1]."), BeforeValidator(_unit_controls)
    ]  # fmt: skip
    expressionUsed: Annotated[bool, Field(description="Whether the expression term took part (false: geometry only).")]


class TakeRig(_Part):
    """RigFrame's scalar channels (web/src/rig/rigFrame.ts), without its time, landmarksScreen and blendshapes."""

    # retarget is absent in geometric mode: optional, never null.
    model_config = ConfigDict(extra="ignore", strict=True, json_schema_serialization_defaults_required=False, json_schema_extra=_absent_not_null)

    faceFound: bool
    headOffsetX: Number
    headOffsetY: Number
    headScale: Number
    headRollRad: Number
    headYawRad: Number
    headPitchRad: Number
    eyeOpenScreenLeft: Number
    eyeOpenScreenRight: Number
    autoBlink: bool
    gazeX: Number
    gazeY: Number
    jawOpen: Number
    mouthSmile: Number
    mouthFrown: Number
    mouthPucker: Number
    mouthFunnel: Number
    mouthStretch: Number
    mouthShiftX: Number
    browRaiseScreenLeft: Number
    browRaiseScreenRight: Number
    sourceAspect: Number
    mirrored: bool
    retarget: Annotated[TakeRetarget, Field(exclude_if=_absent_if_none, description="Perceptual retargeting's pose, when a retrieval mode was on.")] = None  # type: ignore[assignment]


class TakeFeatures(_Part):
    """Geometric feature blocks (HoG / LBP are not kept: re-decoding a model that reads them needs the video)."""

    # Each block is optional and never null (the default is not validated): written without absent ones.
    model_config = ConfigDict(extra="forbid", strict=True, json_schema_serialization_defaults_required=False, json_schema_extra=_absent_not_null)

    eq5: Annotated[_number_list(block_size("eq5")), Field(exclude_if=_absent_if_none)] = None  # type: ignore[assignment]
    mesh: Annotated[_number_list(block_size("mesh")), Field(exclude_if=_absent_if_none)] = None  # type: ignore[assignment]
    blendshapes: Annotated[_number_list(block_size("blendshapes")), Field(exclude_if=_absent_if_none)] = None  # type: ignore[assignment]


class TakeCanonical(_Part):
    """The canonical network's smoothed label, its 7 probabilities and its smoothed posterior."""

    # posterior may be absent (takes recorded before it was kept): optional, never null.
    model_config = ConfigDict(extra="ignore", strict=True, json_schema_serialization_defaults_required=False, json_schema_extra=_absent_not_null)

    label: Literal[CANONICAL_LABELS]  # type: ignore[valid-type]
    probabilities: Annotated[_number_list(len(CANONICAL_LABELS)), Field(description="The network's output on its latest frame, CANONICAL_LABELS order.")]
    posterior: Annotated[
        _number_list(len(CANONICAL_LABELS)),
        Field(exclude_if=_absent_if_none, description="The smoothed posterior the expression decision read (a calibration set blends with it), CANONICAL_LABELS order."),
    ] = None  # type: ignore[assignment]  # fmt: skip


class TakeFrame(_Part):
    """One processed frame. When ``face`` is false every per-face field is null."""

    tMs: Annotated[TakeTime, Field(description="ms from the take's first frame (0), strictly increasing.")]
    face: bool
    landmarks: Annotated[_number_list(LANDMARK_VALUES, " (478 points × x, y, z)"), Field(description="478 × (x, y, z) normalised image coordinates, unmirrored.")] | None = None
    blendshapes: Annotated[Blendshapes, Field(description="52 raw blendshape scores.")] | None = None
    rigBlendshapes: Annotated[Blendshapes, Field(description="52 rest-calibrated blendshapes the characters used.")] | None = None
    matrix: Annotated[_number_list(MATRIX_VALUES, " (4×4)"), Field(description="4×4 column-major facial transformation matrix.")] | None = None
    headPose: TakeHeadPose | None = None
    rig: TakeRig | None = None
    features: TakeFeatures | None = None
    posterior: Annotated[
        _number_list(None),
        Field(description="The posterior the live expression was decided from, in recognizer.labels order (one per label)."),
    ] | None = None  # fmt: skip
    label: Annotated[Label, Field(description="The live expression (held on a frame it could not decide); one of recognizer.labels.")] | None = None
    canonical: Annotated[
        TakeCanonical,
        Field(description='The canonical network\'s answer when it ran; while it decided the expression, the label as decided ("Set rest pose" face = neutral).'),
    ] | None = None  # fmt: skip


class TrackSegment(_Part):
    startMs: TakeTime
    endMs: TakeTime
    label: Label


class ExpressionTrack(_Part):
    """Segments covering [0, durationMs] without gaps or overlaps, in time order."""

    labels: Labels
    segments: Annotated[list[TrackSegment], Field(min_length=1, max_length=MAX_SEGMENTS)]
    origin: Annotated[Literal["live", "edited", "redecoded"], Field(description="live = as recognised, edited = by hand, redecoded = by a newer model.")]
    modelId: Annotated[Id | None, Field(description="The model that produced it.")] = None


class TakeVideoRef(_Part):
    """The source video kept alongside (stored separately, not inside the JSON)."""

    mime: Annotated[str, Field(max_length=100, pattern=r"^video/", description='e.g. "video/webm"'), BeforeValidator(_video_type)]
    sizeBytes: WholeNumber


class Take(_Part):
    """A recorded performance as per-frame results: replayable on any character, re-decodable, exportable."""

    format: Literal[TAKE_FORMAT]  # type: ignore[valid-type]
    schemaVersion: Literal[TAKE_SCHEMA_VERSION]  # type: ignore[valid-type]
    id: Annotated[Id | None, Field(description="Server id once stored.")] = None
    name: Name
    createdAt: Annotated[str, Field(min_length=1, max_length=64, pattern=r"\S", description="ISO 8601."), BeforeValidator(_not_blank)]
    source: TakeSource
    fps: Annotated[Number, Field(gt=0, le=MAX_FPS, description="Median frame rate of the recording (frames / s).")]
    durationMs: Annotated[TakeTime, Field(description="After the last frame's tMs.")]
    character: TakeCharacterRef
    recognizer: TakeRecognizerRef | None = None
    frames: Annotated[list[TakeFrame], Field(min_length=1, max_length=MAX_FRAMES)]
    track: ExpressionTrack
    video: TakeVideoRef | None = None


# Key orders the canonical text is written in (the models' field order).
TAKE_KEYS = tuple(Take.model_fields)
FRAME_KEYS = tuple(TakeFrame.model_fields)
RIG_KEYS = tuple(TakeRig.model_fields)
RIG_BOOLEANS = tuple(k for k, f in TakeRig.model_fields.items() if f.annotation is bool)
