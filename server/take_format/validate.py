"""Validating a take against schema version 1: the same rules, limits and messages as web/src/takes/validate.ts."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from typing import Any

from recognition.features.schema import block_size

from .limits import (
    BLENDSHAPE_COUNT,
    CANONICAL_LABELS,
    CHARACTER_KINDS,
    LANDMARK_VALUES,
    MATRIX_VALUES,
    MAX_FRAMES,
    MAX_LABELS,
    MAX_NAME_CHARS,
    MAX_SEGMENTS,
    RIG_BOOLEANS,
    RIG_KEYS,
    SOURCE_KINDS,
    TAKE_FEATURE_BLOCKS,
    TAKE_FORMAT,
    TAKE_SCHEMA_VERSION,
    TRACK_ORIGINS,
    TakeFormatError,
)
from .scanner import parse_json_text
from .writer import js_number


def _type_name(v: Any) -> str:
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


def _number(v: Any, where: str) -> float:
    if not _is_number(v):
        raise TakeFormatError(f"{where} must be a number, not {_type_name(v)}")
    if not math.isfinite(v):
        raise TakeFormatError(f"{where} is {'NaN' if v != v else 'infinite'}; values must be finite")
    return v


def _integer(v: Any, where: str, minimum: int = 0) -> int:
    if not _is_number(v) or not math.isfinite(v) or v != int(v):
        raise TakeFormatError(f"{where} must be a whole number, not {_type_name(v) if not _is_number(v) else js_number(v)}")
    if v < minimum:
        raise TakeFormatError(f"{where} must be at least {minimum}, not {js_number(v)}")
    return int(v)


def _optional_id(v: Any, where: str) -> int | None:
    return None if v is None else _integer(v, where, 1)


def _string(v: Any, where: str, *, max_chars: int = MAX_NAME_CHARS, allow_empty: bool = False) -> str:
    if not isinstance(v, str):
        raise TakeFormatError(f"{where} must be a string, not {_type_name(v)}")
    if not allow_empty and v.strip() == "":
        raise TakeFormatError(f"{where} is empty")
    if len(v) > max_chars:
        raise TakeFormatError(f"{where} is {len(v)} characters long; at most {max_chars}")
    return v


def _boolean(v: Any, where: str) -> bool:
    if not isinstance(v, bool):
        raise TakeFormatError(f"{where} must be true or false, not {_type_name(v)}")
    return v


def _object(v: Any, where: str) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise TakeFormatError(f"{where} must be an object, not {_type_name(v)}")
    return v


def _choice(v: Any, where: str, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if v not in allowed:
        shown = json.dumps(v, ensure_ascii=False) if v is None or (isinstance(v, (str, int, float)) and not isinstance(v, bool)) else _type_name(v)
        raise TakeFormatError(f"{where} must be one of {', '.join(allowed)}, not {shown}")
    return v


def _numbers(v: Any, where: str, length: int | None, what: str = "") -> list[float]:
    if not isinstance(v, list):
        raise TakeFormatError(f"{where} must be a list of numbers, not {_type_name(v)}")
    if length is not None and len(v) != length:
        raise TakeFormatError(f"{where} has {len(v)} values; expected {length}{what}")
    # One pass for the common case; the slow pass below only runs to name the first bad value.
    if all(type(x) is float or type(x) is int for x in v) and all(map(math.isfinite, v)):
        return v
    for i, x in enumerate(v):
        _number(x, f"{where}[{i}]")
    return v  # pragma: no cover - the loop above always raises


def _labels(v: Any, where: str) -> list[str]:
    if not isinstance(v, list) or not v:
        raise TakeFormatError(f"{where} must be a non-empty list of label names")
    if len(v) > MAX_LABELS:
        raise TakeFormatError(f"{where} has {len(v)} labels; at most {MAX_LABELS}")
    for i, s in enumerate(v):
        _string(s, f"{where}[{i}]", max_chars=64)
    if len(set(v)) != len(v):
        dup = next(s for s in v if v.count(s) > 1)
        raise TakeFormatError(f"{where} names {json.dumps(dup, ensure_ascii=False)} twice")
    return list(v)


def _source(v: Any) -> dict[str, Any]:
    o = _object(v, "source")
    return {
        "kind": _choice(o.get("kind"), "source.kind", SOURCE_KINDS),
        "label": _string(o.get("label"), "source.label", allow_empty=True),
        "widthPx": _integer(o.get("widthPx"), "source.widthPx"),
        "heightPx": _integer(o.get("heightPx"), "source.heightPx"),
    }


def _character(v: Any) -> dict[str, Any]:
    o = _object(v, "character")
    return {
        "kind": _choice(o.get("kind"), "character.kind", CHARACTER_KINDS),
        "id": _string(o.get("id"), "character.id", max_chars=64),
    }


def _recognizer(v: Any) -> dict[str, Any] | None:
    if v is None:
        return None
    o = _object(v, "recognizer")
    set_name = o.get("setName")
    blocks = o.get("blocks")
    if not isinstance(blocks, list) or not all(isinstance(b, str) for b in blocks):
        raise TakeFormatError("recognizer.blocks must be a list of feature block names")
    return {
        "setId": _optional_id(o.get("setId"), "recognizer.setId"),
        "modelId": _optional_id(o.get("modelId"), "recognizer.modelId"),
        "setName": None if set_name is None else _string(set_name, "recognizer.setName", allow_empty=True),
        "labels": _labels(o.get("labels"), "recognizer.labels"),
        "blocks": list(blocks),
    }


def _video(v: Any) -> dict[str, Any] | None:
    if v is None:
        return None
    o = _object(v, "video")
    mime = _string(o.get("mime"), "video.mime", max_chars=100)
    if not mime.startswith("video/"):
        raise TakeFormatError(f"video.mime must be a video type (video/…), not {json.dumps(mime)}")
    return {"mime": mime, "sizeBytes": _integer(o.get("sizeBytes"), "video.sizeBytes")}


def _head_pose(v: Any, where: str) -> dict[str, Any] | None:
    if v is None:
        return None
    o = _object(v, where)
    return {
        "yawRad": _number(o.get("yawRad"), f"{where}.yawRad"),
        "pitchRad": _number(o.get("pitchRad"), f"{where}.pitchRad"),
        "rollRad": _number(o.get("rollRad"), f"{where}.rollRad"),
        "translationCm": _numbers(o.get("translationCm"), f"{where}.translationCm", 3),
    }


def _rig(v: Any, where: str) -> dict[str, Any] | None:
    if v is None:
        return None
    o = _object(v, where)
    out: dict[str, Any] = {}
    for key in RIG_KEYS:
        if key not in o:
            raise TakeFormatError(f"{where}.{key} is missing")
        out[key] = _boolean(o[key], f"{where}.{key}") if key in RIG_BOOLEANS else _number(o[key], f"{where}.{key}")
    return out


def _features(v: Any, where: str) -> dict[str, list[float]] | None:
    if v is None:
        return None
    o = _object(v, where)
    for name in o:
        if name not in TAKE_FEATURE_BLOCKS:
            raise TakeFormatError(
                f"{where} has an unknown block {json.dumps(name, ensure_ascii=False)}; a take keeps only {', '.join(TAKE_FEATURE_BLOCKS)}"
            )
    # Schema order, so a serialised take does not depend on the order the blocks were computed in.
    return {
        name: _numbers(o[name], f"{where}.{name}", block_size(name)) for name in TAKE_FEATURE_BLOCKS if name in o
    }


def _canonical(v: Any, where: str) -> dict[str, Any] | None:
    if v is None:
        return None
    o = _object(v, where)
    return {
        "label": _choice(o.get("label"), f"{where}.label", CANONICAL_LABELS),
        "probabilities": _numbers(o.get("probabilities"), f"{where}.probabilities", len(CANONICAL_LABELS)),
    }


def validate_name(v: Any, where: str = "name") -> str:
    """A take's name: a non-empty string of at most MAX_NAME_CHARS."""
    return _string(v, where)


validate_source = _source
validate_character = _character
validate_recognizer = _recognizer


def validate_frame(v: Any, i: int, labels: list[str] | None) -> dict[str, Any]:
    """Frame ``i`` checked and rebuilt in canonical key order; ``labels`` are the recognizer's (or None)."""
    where = f"frame {i}"
    o = _object(v, where)
    for key in ("tMs", "face"):
        if key not in o:
            raise TakeFormatError(f"{where}: {key} is missing")
    face = _boolean(o["face"], f"{where}: face")

    def arr(key: str, length: int, what: str = "") -> list[float] | None:
        value = o.get(key)
        return None if value is None else _numbers(value, f"{where}: {key}", length, what)

    landmarks = arr("landmarks", LANDMARK_VALUES, " (478 points × x, y, z)")
    if not face and landmarks is not None:
        raise TakeFormatError(f"{where}: face is false but landmarks are given")
    posterior = o.get("posterior")
    if posterior is not None:
        if labels is None:
            raise TakeFormatError(f"{where}: posterior is given but the take has no recognizer")
        posterior = _numbers(posterior, f"{where}: posterior", len(labels), " (one per recognizer label)")
    label = o.get("label")
    if label is not None:
        _string(label, f"{where}: label", max_chars=64)
        if labels is not None and label not in labels:
            raise TakeFormatError(f"{where}: label {json.dumps(label, ensure_ascii=False)} is not one of the recognizer's labels ({', '.join(labels)})")
    return {
        "tMs": _number(o["tMs"], f"{where}: tMs"),
        "face": face,
        "landmarks": landmarks,
        "blendshapes": arr("blendshapes", BLENDSHAPE_COUNT),
        "rigBlendshapes": arr("rigBlendshapes", BLENDSHAPE_COUNT),
        "matrix": arr("matrix", MATRIX_VALUES, " (4×4)"),
        "headPose": _head_pose(o.get("headPose"), f"{where}: headPose"),
        "rig": _rig(o.get("rig"), f"{where}: rig"),
        "features": _features(o.get("features"), f"{where}: features"),
        "posterior": posterior,
        "label": label,
        "canonical": _canonical(o.get("canonical"), f"{where}: canonical"),
    }


def validate_frames(frames: Any, labels: list[str] | None, *, first_index: int = 0, after_ms: float | None = None) -> list[dict[str, Any]]:
    """A list of frames (a whole take's, or one appended chunk's) with strictly increasing tMs.

    ``first_index`` numbers frames in messages as in the whole take; ``after_ms`` is the last stored
    frame's time (a chunk must continue after it); with neither, the first frame must be at 0 ms.
    """
    if not isinstance(frames, list):
        raise TakeFormatError(f"frames must be a list, not {_type_name(frames)}")
    if first_index + len(frames) > MAX_FRAMES:
        raise TakeFormatError(f"the take would have {first_index + len(frames)} frames; at most {MAX_FRAMES} (two hours at 30 fps)")
    out = []
    previous = after_ms
    for j, raw in enumerate(frames):
        i = first_index + j
        frame = validate_frame(raw, i, labels)
        t = frame["tMs"]
        if previous is None and t != 0:
            raise TakeFormatError(f"frame {i}: tMs is {js_number(t)}; the first frame must be at 0 ms")
        if previous is not None and not t > previous:
            raise TakeFormatError(
                f"frame {i}: tMs {js_number(t)} is not after the previous frame's {js_number(previous)}; times must increase"
            )
        previous = t
        out.append(frame)
    return out


def validate_track(v: Any, duration_ms: float, where: str = "track") -> dict[str, Any]:
    """The expression track: labels, then segments that cover [0, duration_ms] without gaps or overlaps."""
    o = _object(v, where)
    labels = _labels(o.get("labels"), f"{where}.labels")
    origin = _choice(o.get("origin"), f"{where}.origin", TRACK_ORIGINS)
    model_id = _optional_id(o.get("modelId"), f"{where}.modelId")
    segments = o.get("segments")
    if not isinstance(segments, list) or not segments:
        raise TakeFormatError(f"{where}.segments must be a non-empty list")
    if len(segments) > MAX_SEGMENTS:
        raise TakeFormatError(f"{where} has {len(segments)} segments; at most {MAX_SEGMENTS}")
    out = []
    end = 0.0
    for k, raw in enumerate(segments):
        sw = f"{where} segment {k}"
        s = _object(raw, sw)
        start = _number(s.get("startMs"), f"{sw}.startMs")
        stop = _number(s.get("endMs"), f"{sw}.endMs")
        label = _string(s.get("label"), f"{sw}.label", max_chars=64)
        if label not in labels:
            raise TakeFormatError(f"{sw}: label {json.dumps(label, ensure_ascii=False)} is not in {where}.labels ({', '.join(labels)})")
        if k == 0 and start != 0:
            raise TakeFormatError(f"{where} starts at {js_number(start)} ms; it must start at 0 ms")
        if k > 0 and start < end:
            raise TakeFormatError(f"{sw} starts at {js_number(start)} ms, before segment {k - 1} ends ({js_number(end)} ms): segments overlap")
        if k > 0 and start > end:
            raise TakeFormatError(f"{where} has a gap from {js_number(end)} to {js_number(start)} ms before segment {k}")
        if not stop > start:
            raise TakeFormatError(f"{sw} ends at {js_number(stop)} ms, not after its start ({js_number(start)} ms)")
        end = stop
        out.append({"startMs": start, "endMs": stop, "label": label})
    if end != duration_ms:
        raise TakeFormatError(
            f"{where} ends at {js_number(end)} ms but the take lasts {js_number(duration_ms)} ms; it must cover the whole take"
        )
    return {"labels": labels, "segments": out, "origin": origin, "modelId": model_id}


def validate_header(o: dict[str, Any]) -> None:
    """format and schemaVersion: is this a take at all, and one this app can read?"""
    fmt = o.get("format")
    if fmt != TAKE_FORMAT:
        said = "missing" if fmt is None else json.dumps(fmt) if isinstance(fmt, str) else _type_name(fmt)
        hint = " (it is an expression-set export: use Import… in the Expressions panel)" if fmt == "mimic.expression-set" else ""
        raise TakeFormatError(f"this is not a Mimic take (format field is {said}){hint}")
    version = o.get("schemaVersion")
    if not _is_number(version) or version != int(version):
        raise TakeFormatError(f"schemaVersion must be a whole number, not {_type_name(version)}")
    if version > TAKE_SCHEMA_VERSION:
        raise TakeFormatError(f"take schema version {int(version)} is newer than this app ({TAKE_SCHEMA_VERSION}): update Mimic")
    if version < 1:
        raise TakeFormatError(f"take schema version {int(version)} is unknown (this app reads version {TAKE_SCHEMA_VERSION})")


def validate_fps(v: Any, where: str = "fps") -> float:
    """Frames per second: finite and in (0, 1000]."""
    fps = _number(v, where)
    if not 0 < fps <= 1000:
        raise TakeFormatError(f"{where} is {js_number(fps)}; it must be above 0 and at most 1000")
    return fps


def validate_duration(v: Any, frames: list[dict[str, Any]], where: str = "durationMs") -> float:
    """durationMs: after the last frame (the last frame lasts until the take ends)."""
    duration = _number(v, where)
    last = frames[-1]["tMs"] if frames else 0
    if not duration > last:
        raise TakeFormatError(f"{where} is {js_number(duration)} but the last frame is at {js_number(last)} ms; it must end after it")
    return duration


def validate_take(v: Any) -> dict[str, Any]:
    """A parsed JSON value → the take in canonical shape (known keys, schema order); raises TakeFormatError."""
    if not isinstance(v, dict):
        raise TakeFormatError(f"this is not a Mimic take (the file holds {_type_name(v)}, not an object)")
    validate_header(v)
    for key in ("name", "createdAt", "source", "fps", "durationMs", "character", "frames", "track"):
        if key not in v:
            raise TakeFormatError(f"{key} is missing")
    recognizer = _recognizer(v.get("recognizer"))
    frames = validate_frames(v["frames"], recognizer["labels"] if recognizer else None)
    if not frames:
        raise TakeFormatError("the take has no frames: there is nothing to play")
    duration = validate_duration(v["durationMs"], frames)
    return {
        "format": TAKE_FORMAT,
        "schemaVersion": TAKE_SCHEMA_VERSION,
        "id": _optional_id(v.get("id"), "id"),
        "name": _string(v["name"], "name"),
        "createdAt": _string(v["createdAt"], "createdAt", max_chars=64),
        "source": _source(v["source"]),
        "fps": validate_fps(v["fps"]),
        "durationMs": duration,
        "character": _character(v["character"]),
        "recognizer": recognizer,
        "frames": frames,
        "track": validate_track(v["track"], duration),
        "video": _video(v.get("video")),
    }


def parse_take(text: str) -> dict[str, Any]:
    """A take file's text → a validated take (see :func:`validate_take`); raises TakeFormatError."""
    return validate_take(parse_json_text(text))
