"""The shared test vectors tests/vectors/take_v1.json (``python -m server.take_format vectors``), checked by pytest
and vitest."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from recognition.features.schema import block_size

from .limits import (
    BLENDSHAPE_COUNT,
    LANDMARK_VALUES,
    MAX_FRAMES,
    MAX_LABELS,
    MAX_NAME_CHARS,
    TAKE_FEATURE_BLOCKS,
    TAKE_FORMAT,
    TAKE_SCHEMA_VERSION,
    TakeFormatError,
)
from .schema import RIG_BOOLEANS, RIG_KEYS
from .validate import TAKE_SCHEMA, parse_take, validate_take
from .writer import serialize_take


VECTORS_FORMAT = "mimic.take-vectors"
VECTORS_VERSION = 1
VECTORS_GENERATOR = "python -m server.take_format vectors"
VECTORS_PATH = Path(__file__).resolve().parents[2] / "tests" / "vectors" / "take_v1.json"


def _vector_frame(i: int, labels: list[str]) -> dict[str, Any]:
    """A small deterministic frame (values from a formula, not a generator, so the file is stable)."""
    face = i != 2  # frame 2: the face was lost
    t = [0, 33.333, 66.667, 100.001][i]
    wave = lambda k, scale=1.0: round(scale * math.sin(0.37 * k + 1.1 * i) * 0.5 + 0.5, 5)  # noqa: E731
    channels = [k for k in RIG_KEYS if k != "retarget"]  # the optional pose is set below
    rig = {key: (i % 2 == 0) if key in RIG_BOOLEANS else round(0.1 * i + 0.01 * n, 5) for n, key in enumerate(channels)}
    rig["faceFound"] = face
    if i == 3:  # frame 3: perceptual retargeting was on (seed 001)
        rig["retarget"] = {"characterId": "pip", "mode": "blend", "entry": 1234, "label": "surprise", "labelSource": "network", "controls": [0, 0.25, 1, 0.33333], "expressionUsed": False}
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
        # frame 0: a take recorded before the smoothed posterior was kept
        "canonical": ({"label": "joy", "probabilities": [0.1, 0, 0, 0, 0.9, 0, 0]} | ({"posterior": [0.2, 0, 0, 0, 0.8, 0, 0]} if i else {})) if face else None,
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
    {"name": "unknown retarget mode", "set": [["frames", 3, "rig", "retarget", "mode"], "magic"], "error": "frame 3: rig.retarget.mode must be one of perceptual, blend, regressed"},
    {"name": "retarget without controls", "delete": ["frames", 3, "rig", "retarget", "controls"], "error": "frame 3: rig.retarget.controls is missing"},
    {"name": "posterior of wrong length", "set": [["frames", 0, "posterior"], [1]], "error": "frame 0: posterior has 1 values; expected 3"},
    {"name": "label not the recognizer's", "set": [["frames", 0, "label"], "smile"], "error": "frame 0: label \"smile\" is not one of the recognizer's labels"},
    {"name": "canonical of 6", "set": [["frames", 0, "canonical", "probabilities"], [0] * 6], "error": "frame 0: canonical.probabilities has 6 values; expected 7"},
    {"name": "canonical posterior of 6", "set": [["frames", 1, "canonical", "posterior"], [0] * 6], "error": "frame 1: canonical.posterior has 6 values; expected 7"},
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
    {"name": "width not whole", "set": [["source", "widthPx"], 3.5], "error": "source.widthPx must be a whole number, not 3.5"},
    {"name": "negative height", "set": [["source", "heightPx"], -1], "error": "source.heightPx must be at least 0, not -1"},
    {"name": "name too long", "set": [["name"], "x" * 201], "error": "name is 201 characters long; at most 200"},
    {"name": "blank name", "set": [["name"], "   "], "error": "name is empty"},
    {"name": "face as a string", "set": [["frames", 2, "face"], "yes"], "error": "frame 2: face must be true or false, not a string"},
    {"name": "segment label a number", "set": [["track", "segments", 1, "label"], 5], "error": "track segment 1.label must be a string, not a number"},
    {"name": "recognizer label twice", "set": [["recognizer", "labels"], ["neutral", "wink", "wink"]], "error": 'recognizer.labels names "wink" twice'},
    {"name": "feature block null", "set": [["frames", 0, "features", "eq5"], None], "error": "frame 0: features.eq5 must be a list of numbers, not null"},
    {"name": "head pose not an object", "set": [["frames", 1, "headPose"], [1, 2]], "error": "frame 1: headPose must be an object, not a list"},
    {"name": "tMs past 24 hours", "set": [["frames", 3, "tMs"], 1e20], "error": "frame 3: tMs is 100000000000000000000 ms; a take lasts at most 24 hours (86400000 ms)"},
    {"name": "duration past 24 hours", "set": [["durationMs"], 86400000.5], "error": "durationMs is 86400000.5 ms; a take lasts at most 24 hours (86400000 ms)"},
    {"name": "segment end past 24 hours", "set": [["track", "segments", 1, "endMs"], 1e20], "error": "track segment 1.endMs is 100000000000000000000 ms; a take lasts at most 24 hours"},
    {"name": "fps too long for a number", "replace": ['"fps":30', '"fps":1' + "0" * 400], "error": "fps is infinite; values must be finite"},
    {"name": "width past 65535", "set": [["source", "widthPx"], 65536], "error": "source.widthPx is 65536; it must be at most 65535"},
    {"name": "id past JavaScript's exact integers", "set": [["recognizer", "setId"], 2**53], "error": "recognizer.setId is 9007199254740992; it must be at most 9007199254740991"},
    {"name": "size past JavaScript's exact integers", "set": [["video"], {"mime": "video/webm", "sizeBytes": 2**53}], "error": "video.sizeBytes is 9007199254740992; it must be at most 9007199254740991"},
    {"name": "NUL in the name", "set": [["name"], "take\u0000one"], "error": "name has a control character (U+0000) at character 5; remove it"},
    {"name": "newline in the name", "set": [["name"], "two\nlines"], "error": "name has a control character (U+000A) at character 4"},
    {"name": "right-to-left override in the name", "set": [["name"], "take\u202egpj.exe"], "error": "name has a bidirectional control character (U+202E) at character 5; remove it"},
    {"name": "bidi isolate in the name", "set": [["name"], "\u2067take"], "error": "name has a bidirectional control character (U+2067) at character 1"},
]


# What refuses each variant: "json" (not JSON at all), "rule" (valid against the schema — times,
# coverage, labels that belong: what validate.py checks by hand), else "schema" (the JSON Schema in
# docs/formats/ refuses it too; both test suites check that split).
# "fps too long for a number" is valid JSON, but a text edit: JSON readers turn it into Infinity.
JSON_VARIANTS = frozenset({"truncated in the frames", "truncated in the name", "empty file", "not JSON at all", "NaN literal", "fps too long for a number"})
RULE_VARIANTS = frozenset({
    "tMs goes back", "tMs repeats", "first frame not at 0", "face false with landmarks", "posterior of wrong length",
    "label not the recognizer's", "duration before last frame", "track does not reach the end", "track does not start at 0",
    "segments overlap", "gap in the track", "segment label not in track.labels", "recognizer label twice",
})  # fmt: skip


def refused_by(name: str) -> str:
    return "json" if name in JSON_VARIANTS else "rule" if name in RULE_VARIANTS else "schema"


def _check_split(variant: dict[str, Any], text: str) -> None:
    """A "schema" variant fails the pydantic models alone; a "rule" variant passes them."""
    if variant["by"] == "json":
        return
    try:
        TAKE_SCHEMA.validate_python(json.loads(text))
    except ValidationError:
        assert variant["by"] == "schema", f"variant {variant['name']!r} is refused by the schema, not only by a rule"
    else:
        assert variant["by"] == "rule", f"variant {variant['name']!r} passes the schema"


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
        v = {**v, "by": refused_by(v["name"])}
        variants.append(v)
        _check_split(v, apply_variant(take, text, v))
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
        "take": json.loads(text),  # as JavaScript reads it back (whole numbers without ".0")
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
    bench = sub.add_parser("bench", help="time reading and writing a long take")
    bench.add_argument("--frames", type=int, default=3000, help="frames in the take (default 3000: 100 s at 30 fps)")
    bench.add_argument("--repeat", type=int, default=3, help="best of this many runs (default 3)")
    args = parser.parse_args(argv)
    if args.command == "bench":
        from .bench import main as bench_main

        if args.frames < 1 or args.repeat < 1:
            parser.error("--frames and --repeat must be at least 1")
        return bench_main(args.frames, args.repeat)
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
