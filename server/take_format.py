"""The take format (schema version 1): validation, canonical serialisation and the shared test vectors.

This is the reference of web/src/takes/validate.ts: the same rules, the same limits and the same
messages (tests/vectors/take_v1.json, written by ``python -m server.take_format vectors``, is
checked by both test suites). web/src/takes/format.ts documents every field.

``serialize_take`` writes exactly what ``serializeTake`` writes in the browser (same key order,
JavaScript's number formatting), so a take exported by either side and imported by the other
exports back byte for byte.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from recognition.features.schema import block_size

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
TRACK_ORIGINS = ("live", "edited", "redecoded")
SOURCE_KINDS = ("camera", "file")
CHARACTER_KINDS = ("cutout", "mesh")
RIG_BOOLEANS = ("faceFound", "autoBlink", "mirrored")
RIG_KEYS = (
    "faceFound", "headOffsetX", "headOffsetY", "headScale", "headRollRad", "headYawRad", "headPitchRad",
    "eyeOpenScreenLeft", "eyeOpenScreenRight", "autoBlink", "gazeX", "gazeY", "jawOpen", "mouthSmile",
    "mouthFrown", "mouthPucker", "mouthFunnel", "mouthStretch", "mouthShiftX", "browRaiseScreenLeft",
    "browRaiseScreenRight", "sourceAspect", "mirrored",
)  # fmt: skip
FRAME_KEYS = (
    "tMs", "face", "landmarks", "blendshapes", "rigBlendshapes", "matrix", "headPose", "rig", "features",
    "posterior", "label", "canonical",
)  # fmt: skip
TAKE_KEYS = (
    "format", "schemaVersion", "id", "name", "createdAt", "source", "fps", "durationMs", "character",
    "recognizer", "frames", "track", "video",
)  # fmt: skip


class TakeFormatError(ValueError):
    """The data is not a usable take; the message says where and what to do (shown to the user as is)."""


# --- parsing ---------------------------------------------------------------------------------------


def _byte_offset(text: str, pos: int) -> int:
    return len(text[:pos].encode("utf-8"))


class _Problem(Exception):
    def __init__(self, kind: str, pos: int, token: str = "") -> None:
        super().__init__(kind)
        self.kind, self.pos, self.token = kind, pos, token


_WS = " \t\n\r"
_HEX = "0123456789abcdefABCDEF"
_DIGITS = "0123456789"
_WS_RE = re.compile(r"[ \t\n\r]*")
_STRING_RE = re.compile(r'"(?:[^"\\\x00-\x1f]|\\(?:["\\/bfnrt]|u[0-9a-fA-F]{4}))*"')
_NUMBER_RE = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")


def json_problem(text: str) -> tuple[str, int, str] | None:
    """Where and why ``text`` is not JSON: ("end" | "constant" | "char", position, token), or None.

    A small scanner rather than the parser's own message, so that Python and the browser (whose
    JSON.parse messages differ between engines) say the same thing: a file that stops in the middle
    is "cut off", a NaN / Infinity is named, anything else is an unexpected character at a byte.
    """
    n = len(text)
    i = 0

    def ws() -> None:
        nonlocal i
        i = _WS_RE.match(text, i).end()

    def need(pos: int) -> str:
        if pos >= n:
            raise _Problem("end", n)
        return text[pos]

    def digits() -> None:
        nonlocal i
        if need(i) not in _DIGITS:
            raise _Problem("char", i)
        while i < n and text[i] in _DIGITS:
            i += 1

    def value(depth: int) -> None:
        nonlocal i
        if depth > 512:
            raise _Problem("char", i)
        c = need(i)
        if c == "{":
            i += 1
            ws()
            if need(i) == "}":
                i += 1
                return
            while True:
                if need(i) != '"':
                    raise _Problem("char", i)
                string()
                ws()
                if need(i) != ":":
                    raise _Problem("char", i)
                i += 1
                ws()
                value(depth + 1)
                ws()
                c = need(i)
                i += 1
                if c == "}":
                    return
                if c != ",":
                    raise _Problem("char", i - 1)
                ws()
        elif c == "[":
            i += 1
            ws()
            if need(i) == "]":
                i += 1
                return
            while True:
                value(depth + 1)
                ws()
                c = need(i)
                i += 1
                if c == "]":
                    return
                if c != ",":
                    raise _Problem("char", i - 1)
                ws()
        elif c == '"':
            m = _STRING_RE.match(text, i)
            if m:  # the whole string at once (the common case: a long file scans fast)
                i = m.end()
            else:
                string()
        elif c == "-" or c in _DIGITS:
            m = _NUMBER_RE.match(text, i)
            if m and m.end() < n and text[m.end()] not in ".eE":
                i = m.end()
            else:
                number()
        elif c in "tfn":
            for word in ("true", "false", "null"):
                if word[0] == c:
                    for k, ch in enumerate(word):
                        if need(i + k) != ch:
                            raise _Problem("char", i + k)
                    i += len(word)
                    return
        elif text.startswith("NaN", i) or text.startswith("Infinity", i):
            raise _Problem("constant", i, "NaN" if c == "N" else "Infinity")
        else:
            raise _Problem("char", i)

    def string() -> None:
        nonlocal i
        i += 1
        while True:
            c = need(i)
            if c == '"':
                i += 1
                return
            if c == "\\":
                e = need(i + 1)
                if e == "u":
                    for k in range(2, 6):
                        if need(i + k) not in _HEX:
                            raise _Problem("char", i + k)
                    i += 6
                elif e in '"\\/bfnrt':
                    i += 2
                else:
                    raise _Problem("char", i + 1)
            elif c < " ":
                raise _Problem("char", i)
            else:
                i += 1

    def number() -> None:
        nonlocal i
        start = i
        if text[i] == "-":
            i += 1
            if text.startswith("Infinity", i):
                raise _Problem("constant", start, "-Infinity")
        if need(i) == "0":
            i += 1
        else:
            digits()
        if i < n and text[i] == ".":
            i += 1
            digits()
        if i < n and text[i] in "eE":
            i += 1
            if need(i) in "+-":
                i += 1
            digits()

    try:
        ws()
        value(0)
        ws()
        if i < n:
            raise _Problem("char", i)
    except _Problem as p:
        return p.kind, p.pos, p.token
    return None


def _not_json(text: str, fallback: str) -> TakeFormatError:
    problem = json_problem(text)
    if problem is None:
        return TakeFormatError(f"not JSON: {fallback}")
    kind, pos, token = problem
    if kind == "end":
        return TakeFormatError(f"not JSON (the file is cut off at byte {_byte_offset(text, pos)}?): export the take again")
    if kind == "constant":
        return TakeFormatError(
            f"not JSON: {token} at byte {_byte_offset(text, pos)} is not a JSON number (the file holds a NaN or infinite value)"
        )
    return TakeFormatError(f"not JSON: unexpected {json.dumps(text[pos], ensure_ascii=False)} at byte {_byte_offset(text, pos)}")


def _reject_constant(name: str) -> float:
    raise ValueError(name)


def parse_json_text(text: str) -> Any:
    """JSON text → value, with the parse error said in words (where, and whether the file is cut off)."""
    if text.strip() == "":
        raise TakeFormatError("the file is empty: it holds no take")
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except (ValueError, RecursionError) as exc:
        raise _not_json(text, str(exc)) from None


def parse_take(text: str) -> dict[str, Any]:
    """A take file's text → a validated take (see :func:`validate_take`); raises TakeFormatError."""
    return validate_take(parse_json_text(text))


# --- validation ------------------------------------------------------------------------------------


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
        raise TakeFormatError(f"{where} must be a whole number, not {_type_name(v) if not _is_number(v) else _js_number(v)}")
    if v < minimum:
        raise TakeFormatError(f"{where} must be at least {minimum}, not {_js_number(v)}")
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
            raise TakeFormatError(f"frame {i}: tMs is {_js_number(t)}; the first frame must be at 0 ms")
        if previous is not None and not t > previous:
            raise TakeFormatError(
                f"frame {i}: tMs {_js_number(t)} is not after the previous frame's {_js_number(previous)}; times must increase"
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
            raise TakeFormatError(f"{where} starts at {_js_number(start)} ms; it must start at 0 ms")
        if k > 0 and start < end:
            raise TakeFormatError(f"{sw} starts at {_js_number(start)} ms, before segment {k - 1} ends ({_js_number(end)} ms): segments overlap")
        if k > 0 and start > end:
            raise TakeFormatError(f"{where} has a gap from {_js_number(end)} to {_js_number(start)} ms before segment {k}")
        if not stop > start:
            raise TakeFormatError(f"{sw} ends at {_js_number(stop)} ms, not after its start ({_js_number(start)} ms)")
        end = stop
        out.append({"startMs": start, "endMs": stop, "label": label})
    if end != duration_ms:
        raise TakeFormatError(
            f"{where} ends at {_js_number(end)} ms but the take lasts {_js_number(duration_ms)} ms; it must cover the whole take"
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
        raise TakeFormatError(f"{where} is {_js_number(fps)}; it must be above 0 and at most 1000")
    return fps


def validate_duration(v: Any, frames: list[dict[str, Any]], where: str = "durationMs") -> float:
    """durationMs: after the last frame (the last frame lasts until the take ends)."""
    duration = _number(v, where)
    last = frames[-1]["tMs"] if frames else 0
    if not duration > last:
        raise TakeFormatError(f"{where} is {_js_number(duration)} but the last frame is at {_js_number(last)} ms; it must end after it")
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


# --- canonical serialisation (byte-identical with serializeTake in validate.ts) -----------------------


def _js_number(x: float | int) -> str:
    """``x`` as JavaScript's JSON.stringify writes it (shortest round trip, JS exponent rules)."""
    if isinstance(x, bool):  # pragma: no cover - callers never pass booleans
        return "true" if x else "false"
    if isinstance(x, int):
        if abs(x) < 10**21:
            return str(x)
        x = float(x)
    if x == 0:
        return "0"
    s = repr(x)
    if "e" not in s and "n" not in s:
        # Python and JS agree on plain decimals except Python's ".0" on integral values.
        return s[:-2] if s.endswith(".0") else s
    # Python switched to exponent form (|x| < 1e-4 or >= 1e16); apply JS's rule (Number::toString).
    sign = "-" if x < 0 else ""
    mantissa, _, exp = repr(abs(x)).partition("e")
    whole, _, frac = mantissa.partition(".")
    digits = (whole + frac).lstrip("0") or "0"
    n = int(exp or 0) + len(whole)  # value = 0.digits × 10^n
    digits = digits.rstrip("0") or "0"
    k = len(digits)
    if k <= n <= 21:
        body = digits + "0" * (n - k)
    elif 0 < n <= 21:
        body = digits[:n] + "." + digits[n:]
    elif -6 < n <= 0:
        body = "0." + "0" * (-n) + digits
    else:
        e = n - 1
        body = digits[0] + ("." + digits[1:] if k > 1 else "") + "e" + ("+" if e >= 0 else "-") + str(abs(e))
    return sign + body


_INTEGRAL_FLOAT = re.compile(r"\.0(?=,|$)")
_MINUS_ZERO = re.compile(r"(?:(?<=,)|^)-0(?=,|$)")
_EXPONENT = re.compile(r"[^,]*e[^,]*")


def _number_list(v: list) -> str:
    """``[a,b,…]`` as JSON.stringify writes it; repr in C for all, JS rules patched in where they differ."""
    s = ",".join(map(repr, v))
    if ".0" in s:
        s = _INTEGRAL_FLOAT.sub("", s)
        if "-0" in s:
            s = _MINUS_ZERO.sub("0", s)
    if "e" in s:
        s = _EXPONENT.sub(lambda m: _js_number(float(m.group())), s)
    return "[" + s + "]"


def _dump(v: Any, out: list[str]) -> None:
    if v is None:
        out.append("null")
    elif v is True:
        out.append("true")
    elif v is False:
        out.append("false")
    elif isinstance(v, (int, float)):
        out.append(_js_number(v))
    elif isinstance(v, str):
        out.append(json.dumps(v, ensure_ascii=False))
    elif isinstance(v, list):
        if v and all(type(x) is float or type(x) is int for x in v):
            out.append(_number_list(v))
            return
        out.append("[")
        for i, item in enumerate(v):
            if i:
                out.append(",")
            _dump(item, out)
        out.append("]")
    else:
        out.append("{")
        for i, (key, item) in enumerate(v.items()):
            if i:
                out.append(",")
            out.append(json.dumps(key, ensure_ascii=False))
            out.append(":")
            _dump(item, out)
        out.append("}")


def to_json(v: Any) -> str:
    """Compact JSON of a validated (canonically ordered) value, numbers as JavaScript writes them."""
    out: list[str] = []
    _dump(v, out)
    return "".join(out)


def serialize_frames(frames: list[dict[str, Any]]) -> str:
    """Validated frames as the JSON list ``serializeTake`` writes inside a take (one frame per line)."""
    return "[" + ",\n".join(to_json(f) for f in frames) + "]"


def serialize_take(take: dict[str, Any]) -> str:
    """A validated take as text: canonical key order, one frame per line, a final newline."""
    parts = []
    for key in TAKE_KEYS:
        value = serialize_frames(take["frames"]) if key == "frames" else to_json(take[key])
        parts.append(f"{json.dumps(key)}:{value}")
    return "{" + ",\n".join(parts) + "}\n"


# --- shared test vectors --------------------------------------------------------------------------

VECTORS_FORMAT = "mimic.take-vectors"
VECTORS_VERSION = 1
VECTORS_GENERATOR = "python -m server.take_format vectors"
VECTORS_PATH = Path(__file__).resolve().parent.parent / "tests" / "vectors" / "take_v1.json"


def _vector_frame(i: int, labels: list[str]) -> dict[str, Any]:
    """A small deterministic frame (values from a formula, not a generator, so the file is stable)."""
    face = i != 2  # frame 2: the face was lost
    t = [0, 33.333, 66.667, 100.001][i]
    wave = lambda k, scale=1.0: round(scale * math.sin(0.37 * k + 1.1 * i) * 0.5 + 0.5, 5)  # noqa: E731
    rig = {key: (i % 2 == 0) if key in RIG_BOOLEANS else round(0.1 * i + 0.01 * n, 5) for n, key in enumerate(RIG_KEYS)}
    rig["faceFound"] = face
    posterior = [0.7, 0.2, 0.1] if i < 2 else [0.05, 0.9, 0.05]
    return {
        "tMs": t,
        "face": face,
        "landmarks": [wave(k) for k in range(LANDMARK_VALUES)] if face else None,
        "blendshapes": [wave(k, 0.5) for k in range(BLENDSHAPE_COUNT)] if face else None,
        "rigBlendshapes": [wave(k, 0.4) for k in range(BLENDSHAPE_COUNT)] if face else None,
        "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, round(0.5 * i, 5), -1.25, -40.00001, 1] if face else None,
        "headPose": {"yawRad": 0.01 * i, "pitchRad": -0.02, "rollRad": 1e-05, "translationCm": [0.5, -1.25, -40]} if face else None,
        "rig": rig,
        "features": {name: [wave(k, 2) for k in range(block_size(name))] for name in TAKE_FEATURE_BLOCKS} if face else None,
        "posterior": posterior if face else None,
        "label": ("neutral" if i < 2 else "wink") if face else None,
        "canonical": {"label": "joy", "probabilities": [0.1, 0, 0, 0, 0.9, 0, 0]} if face else None,
    }


def vector_take() -> dict[str, Any]:
    """The small valid take of the vectors file: 4 frames, a recognizer, a face lost in frame 2."""
    labels = ["neutral", "wink", "tongue out"]
    return validate_take(
        {
            "format": TAKE_FORMAT,
            "schemaVersion": TAKE_SCHEMA_VERSION,
            "id": None,
            "name": "Vector take «ünïcode» \"quoted\"",
            "createdAt": "2026-12-14T10:00:00.000Z",
            "source": {"kind": "file", "label": "performance.mp4", "widthPx": 640, "heightPx": 480},
            "fps": 30,
            "durationMs": 133.334,
            "character": {"kind": "cutout", "id": "fox"},
            "recognizer": {"setId": 3, "modelId": 7, "setName": "mine", "labels": labels, "blocks": ["eq5", "mesh", "blendshapes"]},
            "frames": [_vector_frame(i, labels) for i in range(4)],
            "track": {
                "labels": labels,
                "segments": [
                    {"startMs": 0, "endMs": 50, "label": "neutral"},
                    {"startMs": 50, "endMs": 133.334, "label": "wink"},
                ],
                "origin": "live",
                "modelId": 7,
            },
            "video": None,
        }
    )


# Each invalid variant: a JSON-path edit of the valid take ("set": [path, value] / "delete": path),
# or a text edit of its serialisation ("truncate": n chars kept / "replace": [old, new], first one).
INVALID_VARIANTS: list[dict[str, Any]] = [
    {"name": "truncated in the frames", "truncate": 2000, "error": None},
    {"name": "truncated in the name", "truncate": 62, "error": None},
    {"name": "empty file", "text": "", "error": "the file is empty"},
    {"name": "not JSON at all", "text": "hello", "error": "not JSON"},
    {"name": "NaN literal", "replace": ['"tMs":33.333', '"tMs":NaN'], "error": "NaN"},
    {"name": "a list, not a take", "text": "[1,2,3]", "error": "this is not a Mimic take"},
    {"name": "foreign JSON", "text": '{"format":"something-else","frames":[]}', "error": 'this is not a Mimic take (format field is "something-else")'},
    {"name": "expression-set export", "text": '{"format":"mimic.expression-set","version":1}', "error": "expression-set export"},
    {"name": "no format field", "text": '{"frames":[]}', "error": "format field is missing"},
    {"name": "newer schema", "set": [["schemaVersion"], 7], "error": "take schema version 7 is newer than this app (1): update Mimic"},
    {"name": "missing name", "delete": ["name"], "error": "name is missing"},
    {"name": "landmarks too short", "set": [["frames", 1, "landmarks"], [0.5, 0.5]], "error": "frame 1: landmarks has 2 values; expected 1434"},
    {"name": "51 blendshapes", "set": [["frames", 3, "blendshapes"], [0] * 51], "error": "frame 3: blendshapes has 51 values; expected 52"},
    {"name": "matrix of 9", "set": [["frames", 0, "matrix"], [1] * 9], "error": "frame 0: matrix has 9 values; expected 16"},
    {"name": "string in landmarks", "set": [["frames", 1, "landmarks", 5], "x"], "error": "frame 1: landmarks[5] must be a number"},
    {"name": "feature block of wrong size", "set": [["frames", 0, "features", "eq5"], [1, 2, 3]], "error": "frame 0: features.eq5 has 3 values; expected 10"},
    {"name": "hog kept", "set": [["frames", 0, "features", "hog"], [1]], "error": "unknown block \"hog\""},
    {"name": "tMs goes back", "set": [["frames", 2, "tMs"], 20], "error": "frame 2: tMs 20 is not after the previous frame's 33.333"},
    {"name": "tMs repeats", "set": [["frames", 1, "tMs"], 0], "error": "frame 1: tMs 0 is not after"},
    {"name": "first frame not at 0", "set": [["frames", 0, "tMs"], 5], "error": "the first frame must be at 0 ms"},
    {"name": "face false with landmarks", "set": [["frames", 0, "face"], False], "error": "frame 0: face is false but landmarks are given"},
    {"name": "rig channel missing", "delete": ["frames", 1, "rig", "jawOpen"], "error": "frame 1: rig.jawOpen is missing"},
    {"name": "posterior of wrong length", "set": [["frames", 0, "posterior"], [1]], "error": "frame 0: posterior has 1 values; expected 3"},
    {"name": "label not the recognizer's", "set": [["frames", 0, "label"], "smile"], "error": "frame 0: label \"smile\" is not one of the recognizer's labels"},
    {"name": "canonical of 6", "set": [["frames", 0, "canonical", "probabilities"], [0] * 6], "error": "frame 0: canonical.probabilities has 6 values; expected 7"},
    {"name": "no frames", "set": [["frames"], []], "error": "the take has no frames"},
    {"name": "duration before last frame", "set": [["durationMs"], 100], "error": "durationMs is 100 but the last frame is at 100.001 ms"},
    {"name": "track does not reach the end", "set": [["track", "segments", 1, "endMs"], 120], "error": "track ends at 120 ms but the take lasts 133.334 ms"},
    {"name": "track does not start at 0", "set": [["track", "segments", 0, "startMs"], 10], "error": "track starts at 10 ms"},
    {"name": "segments overlap", "set": [["track", "segments", 1, "startMs"], 40], "error": "track segment 1 starts at 40 ms, before segment 0 ends (50 ms): segments overlap"},
    {"name": "gap in the track", "set": [["track", "segments", 1, "startMs"], 60], "error": "track has a gap from 50 to 60 ms before segment 1"},
    {"name": "segment label not in track.labels", "set": [["track", "segments", 0, "label"], "smile"], "error": "track segment 0: label \"smile\" is not in track.labels"},
    {"name": "empty track", "set": [["track", "segments"], []], "error": "track.segments must be a non-empty list"},
    {"name": "unknown origin", "set": [["track", "origin"], "magic"], "error": "track.origin must be one of live, edited, redecoded"},
    {"name": "fps zero", "set": [["fps"], 0], "error": "fps is 0; it must be above 0"},
    {"name": "bad source kind", "set": [["source", "kind"], "tv"], "error": "source.kind must be one of camera, file"},
    {"name": "video that is not a video", "set": [["video"], {"mime": "image/png", "sizeBytes": 10}], "error": "video.mime must be a video type"},
]


def apply_variant(valid: dict[str, Any], text: str, variant: dict[str, Any]) -> str:
    """The text of one invalid variant (the TS test applies the same edits)."""
    if "text" in variant:
        return variant["text"]
    if "truncate" in variant:
        return text[: variant["truncate"]]
    if "replace" in variant:
        old, new = variant["replace"]
        assert old in text, f"variant {variant['name']}: {old!r} not in the serialised take"
        return text.replace(old, new, 1)
    doc = json.loads(text)
    path, value = (variant["set"][0], variant["set"][1]) if "set" in variant else (variant["delete"], None)
    node = doc
    for key in path[:-1]:
        node = node[key]
    if "set" in variant:
        node[path[-1]] = value
    else:
        del node[path[-1]]
    return json.dumps(doc)


def build_vectors() -> dict[str, Any]:
    """The vectors document: the valid take, its canonical text, and the invalid variants."""
    take = vector_take()
    text = serialize_take(take)
    variants = []
    for v in INVALID_VARIANTS:
        if v["error"] is None:  # a cut-off file: the message names its length in bytes
            v = {**v, "error": f"not JSON (the file is cut off at byte {len(apply_variant(take, text, v).encode())}?)"}
        variants.append(v)
        try:
            parse_take(apply_variant(take, text, v))
        except TakeFormatError as exc:
            assert v["error"] in str(exc), f"variant {v['name']!r}: {str(exc)!r} lacks {v['error']!r}"
        else:
            raise AssertionError(f"variant {v['name']!r} was accepted")
    return {
        "format": VECTORS_FORMAT,
        "version": VECTORS_VERSION,
        "generator": VECTORS_GENERATOR,
        "limits": {"maxFrames": MAX_FRAMES, "maxNameChars": MAX_NAME_CHARS, "maxLabels": MAX_LABELS},
        "take": take,
        "serialized": text,
        "invalid": variants,
    }


def render_vectors(doc: dict[str, Any]) -> str:
    """The vectors file's text (stable: CI regenerates it and fails on a diff)."""
    return json.dumps(doc, ensure_ascii=False, separators=(",", ":")) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m server.take_format", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    vec = sub.add_parser("vectors", help=f"write {VECTORS_PATH.relative_to(VECTORS_PATH.parents[2])}")
    vec.add_argument("--check", action="store_true", help="only compare with the committed file")
    check = sub.add_parser("check", help="validate take files and say what is wrong")
    check.add_argument("files", nargs="+", type=Path)
    args = parser.parse_args(argv)
    if args.command == "check":
        failed = 0
        for path in args.files:
            try:
                take = parse_take(path.read_text(encoding="utf-8"))
            except (TakeFormatError, OSError, UnicodeDecodeError) as exc:
                failed += 1
                print(f"{path}: {exc}", file=sys.stderr)
            else:
                print(f"{path}: valid take, {len(take['frames'])} frames, {take['durationMs']:.0f} ms")
        return 1 if failed else 0
    text = render_vectors(build_vectors())
    if args.check:
        same = VECTORS_PATH.exists() and VECTORS_PATH.read_text(encoding="utf-8") == text
        print(f"{VECTORS_PATH}: {'up to date' if same else 'stale: run ' + VECTORS_GENERATOR}")
        return 0 if same else 1
    VECTORS_PATH.write_text(text, encoding="utf-8")
    print(f"wrote {VECTORS_PATH}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
