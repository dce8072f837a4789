"""Validating a take against schema version 1: the schema (``schema.py``) first, then the rules it cannot say.

The same rules, limits and messages as web/src/takes/validate.ts. What is left here by hand: the
header (is this a take at all, and one this app reads?), times that start at 0 and increase, a
track that covers the take, labels that are distinct and belong to the recognizer, a posterior with
one value per label, and no landmarks on a frame without a face.
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import TypeAdapter, ValidationError

from .limits import MAX_FPS, MAX_FRAMES, TAKE_FORMAT, TAKE_SCHEMA_VERSION, TakeFormatError
from .problems import Loc, raise_first
from .scanner import parse_json_text
from .schema import (
    ExpressionTrack,
    Name,
    Number,
    Take,
    TakeCharacterRef,
    TakeFrame,
    TakeRecognizerRef,
    TakeSource,
    TakeTime,
    type_name,
)
from .writer import js_number


_NAME = TypeAdapter(Name)
_NUMBER = TypeAdapter(Number)
_TIME = TypeAdapter(TakeTime)
_SOURCE = TypeAdapter(TakeSource)
_CHARACTER = TypeAdapter(TakeCharacterRef)
_RECOGNIZER = TypeAdapter(TakeRecognizerRef | None)
_FRAMES = TypeAdapter(list[TakeFrame])
_TRACK = TypeAdapter(ExpressionTrack)
# The whole take against the schema alone (the vectors use it to check which faults are the schema's).
TAKE_SCHEMA = TypeAdapter(Take)


def _checked(adapter: TypeAdapter, v: Any, prefix: Loc, index_offset: int = 0) -> Any:
    """``v`` through the schema, dumped back to plain JSON values in schema order."""
    try:
        return adapter.dump_python(adapter.validate_python(v))
    except ValidationError as err:
        raise_first(err, prefix, index_offset)


def _distinct(labels: list[str], where: str) -> list[str]:
    if len(set(labels)) != len(labels):
        dup = next(s for s in labels if labels.count(s) > 1)
        raise TakeFormatError(f"{where} names {json.dumps(dup, ensure_ascii=False)} twice")
    return labels


def validate_name(v: Any, where: str = "name") -> str:
    """A take's name: a non-empty string of at most MAX_NAME_CHARS, without control or bidirectional control characters."""
    return _checked(_NAME, v, (where,))


def validate_source(v: Any) -> dict[str, Any]:
    return _checked(_SOURCE, v, ("source",))


def validate_character(v: Any) -> dict[str, Any]:
    return _checked(_CHARACTER, v, ("character",))


def validate_recognizer(v: Any) -> dict[str, Any] | None:
    recognizer = _checked(_RECOGNIZER, v, ("recognizer",))
    if recognizer is not None:
        _distinct(recognizer["labels"], "recognizer.labels")
    return recognizer


def _frame_rules(frame: dict[str, Any], i: int, labels: list[str] | None) -> None:
    where = f"frame {i}"
    if not frame["face"] and frame["landmarks"] is not None:
        raise TakeFormatError(f"{where}: face is false but landmarks are given")
    posterior = frame["posterior"]
    if posterior is not None:
        if labels is None:
            raise TakeFormatError(f"{where}: posterior is given but the take has no recognizer")
        if len(posterior) != len(labels):
            raise TakeFormatError(f"{where}: posterior has {len(posterior)} values; expected {len(labels)} (one per recognizer label)")
    label = frame["label"]
    if label is not None and labels is not None and label not in labels:
        raise TakeFormatError(f"{where}: label {json.dumps(label, ensure_ascii=False)} is not one of the recognizer's labels ({', '.join(labels)})")


def _frames_rules(frames: list[dict[str, Any]], labels: list[str] | None, first_index: int, after_ms: float | None) -> None:
    previous = after_ms
    for j, frame in enumerate(frames):
        i = first_index + j
        _frame_rules(frame, i, labels)
        t = frame["tMs"]
        if previous is None and t != 0:
            raise TakeFormatError(f"frame {i}: tMs is {js_number(t)}; the first frame must be at 0 ms")
        if previous is not None and not t > previous:
            raise TakeFormatError(f"frame {i}: tMs {js_number(t)} is not after the previous frame's {js_number(previous)}; times must increase")
        previous = t


def validate_frame(v: Any, i: int, labels: list[str] | None) -> dict[str, Any]:
    """Frame ``i`` checked and rebuilt in canonical key order; ``labels`` are the recognizer's (or None)."""
    return validate_frames([v], labels, first_index=i, after_ms=float("-inf"))[0]


def validate_frames(frames: Any, labels: list[str] | None, *, first_index: int = 0, after_ms: float | None = None) -> list[dict[str, Any]]:
    """A list of frames (a whole take's, or one appended chunk's) with strictly increasing tMs.

    ``first_index`` numbers frames in messages as in the whole take; ``after_ms`` is the last stored
    frame's time (a chunk must continue after it); with neither, the first frame must be at 0 ms.
    """
    if not isinstance(frames, list):
        raise TakeFormatError(f"frames must be a list, not {type_name(frames)}")
    if first_index + len(frames) > MAX_FRAMES:
        raise TakeFormatError(f"the take would have {first_index + len(frames)} frames; at most {MAX_FRAMES} (two hours at 30 fps)")
    out = _checked(_FRAMES, frames, ("frames",), first_index)
    _frames_rules(out, labels, first_index, after_ms)
    return out


def _track_rules(track: dict[str, Any], duration_ms: float, where: str) -> None:
    labels = _distinct(track["labels"], f"{where}.labels")
    end = 0.0
    for k, s in enumerate(track["segments"]):
        sw = f"{where} segment {k}"
        start, stop = s["startMs"], s["endMs"]
        if s["label"] not in labels:
            raise TakeFormatError(f"{sw}: label {json.dumps(s['label'], ensure_ascii=False)} is not in {where}.labels ({', '.join(labels)})")
        if k == 0 and start != 0:
            raise TakeFormatError(f"{where} starts at {js_number(start)} ms; it must start at 0 ms")
        if k > 0 and start < end:
            raise TakeFormatError(f"{sw} starts at {js_number(start)} ms, before segment {k - 1} ends ({js_number(end)} ms): segments overlap")
        if k > 0 and start > end:
            raise TakeFormatError(f"{where} has a gap from {js_number(end)} to {js_number(start)} ms before segment {k}")
        if not stop > start:
            raise TakeFormatError(f"{sw} ends at {js_number(stop)} ms, not after its start ({js_number(start)} ms)")
        end = stop
    if end != duration_ms:
        raise TakeFormatError(f"{where} ends at {js_number(end)} ms but the take lasts {js_number(duration_ms)} ms; it must cover the whole take")


def validate_track(v: Any, duration_ms: float, where: str = "track") -> dict[str, Any]:
    """The expression track: labels, then segments that cover [0, duration_ms] without gaps or overlaps."""
    track = _checked(_TRACK, v, (where,))
    _track_rules(track, duration_ms, where)
    return track


def validate_header(o: dict[str, Any]) -> None:
    """format and schemaVersion: is this a take at all, and one this app can read?"""
    fmt = o.get("format")
    if fmt != TAKE_FORMAT:
        said = "missing" if fmt is None else json.dumps(fmt) if isinstance(fmt, str) else type_name(fmt)
        hint = " (it is an expression-set export: use Import… in the Expressions panel)" if fmt == "mimic.expression-set" else ""
        raise TakeFormatError(f"this is not a Mimic take (format field is {said}){hint}")
    version = o.get("schemaVersion")
    if type(version) not in (int, float) or version != int(version):
        raise TakeFormatError(f"schemaVersion must be a whole number, not {type_name(version)}")
    if version > TAKE_SCHEMA_VERSION:
        raise TakeFormatError(f"take schema version {int(version)} is newer than this app ({TAKE_SCHEMA_VERSION}): update Mimic")
    if version < 1:
        raise TakeFormatError(f"take schema version {int(version)} is unknown (this app reads version {TAKE_SCHEMA_VERSION})")


def validate_fps(v: Any, where: str = "fps") -> float:
    """Frames per second: finite and in (0, MAX_FPS]."""
    fps = _checked(_NUMBER, v, (where,))
    if not 0 < fps <= MAX_FPS:
        raise TakeFormatError(f"{where} is {js_number(fps)}; it must be above 0 and at most {MAX_FPS}")
    return fps


def _duration_rule(duration: float, frames: list[dict[str, Any]], where: str) -> None:
    last = frames[-1]["tMs"] if frames else 0
    if not duration > last:
        raise TakeFormatError(f"{where} is {js_number(duration)} but the last frame is at {js_number(last)} ms; it must end after it")


def validate_duration(v: Any, frames: list[dict[str, Any]], where: str = "durationMs") -> float:
    """durationMs: after the last frame (the last frame lasts until the take ends), at most MAX_TAKE_MS."""
    duration = _checked(_TIME, v, (where,))
    _duration_rule(duration, frames, where)
    return duration


def validate_take(v: Any) -> dict[str, Any]:
    """A parsed JSON value → the take in canonical shape (known keys, schema order); raises TakeFormatError."""
    if not isinstance(v, dict):
        raise TakeFormatError(f"this is not a Mimic take (the file holds {type_name(v)}, not an object)")
    validate_header(v)
    # The header passed: a version written 1.0 is version 1 (JavaScript has one number type).
    take = _checked(TAKE_SCHEMA, {**v, "schemaVersion": TAKE_SCHEMA_VERSION}, ())
    recognizer = take["recognizer"]
    labels = _distinct(recognizer["labels"], "recognizer.labels") if recognizer else None
    _frames_rules(take["frames"], labels, 0, None)
    _duration_rule(take["durationMs"], take["frames"], "durationMs")
    _track_rules(take["track"], take["durationMs"], "track")
    return take


def parse_take(text: str) -> dict[str, Any]:
    """A take file's text → a validated take (see :func:`validate_take`); raises TakeFormatError."""
    return validate_take(parse_json_text(text))
