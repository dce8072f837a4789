"""A schema violation (pydantic's first error) as the take format's message for the user.

The messages are the ones web/src/takes/validate.ts writes for the same fault ("frame 3: landmarks
has 2 values; expected 1434 (478 points × x, y, z)"), so both sides read alike; the shared vectors
pin them.
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import ValidationError

from .limits import MAX_FRAMES, MAX_TAKE_HOURS, MAX_TAKE_MS, TAKE_FEATURE_BLOCKS, TakeFormatError, name_character_problem
from .schema import type_name
from .writer import js_number

Loc = tuple[str | int, ...]


def where(loc: Loc) -> str:
    """A location as messages name it: ``source.kind``, ``frame 3: landmarks[5]``, ``track segment 1.startMs``."""
    head = ""
    rest: list[str | int] = list(loc)
    if len(rest) >= 2 and rest[0] == "frames" and isinstance(rest[1], int):
        head, rest = f"frame {rest[1]}", rest[2:]
        if rest:
            head += ": "
    elif len(rest) >= 3 and rest[:2] == ["track", "segments"] and isinstance(rest[2], int):
        head, rest = f"track segment {rest[2]}", rest[3:]
        if rest:
            head += "."
    text = ""
    for part in rest:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return head + text


def _shown(v: Any) -> str:
    scalar = v is None or (isinstance(v, (str, int, float)) and not isinstance(v, bool))
    return json.dumps(v, ensure_ascii=False) if scalar else type_name(v)


def _choices(expected: str) -> str:
    # pydantic writes "'live', 'edited' or 'redecoded'"; messages list them plainly.
    return expected.replace("' or '", "', '").replace("'", "")


def _whole_number(v: Any, ctx: dict[str, Any]) -> str:
    got = ctx.get("got")
    return f"must be a whole number, not {js_number(got) if type(got) in (int, float) else type_name(got)}"


def _not_a_number(v: Any, ctx: dict[str, Any]) -> str:
    if type(v) is int:  # too large for a double: JavaScript reads it as Infinity
        return "is infinite; values must be finite"
    return f"must be a number, not {type_name(v)}"


def _bad_name(v: Any, ctx: dict[str, Any]) -> str:
    # The name pattern (schema.NAME_PATTERN) fails on a forbidden character, or on nothing visible.
    return (name_character_problem(v) if isinstance(v, str) else None) or "is empty"


# Times in a take (schema.TakeTime).
_TIME_FIELDS = ("tMs", "durationMs", "startMs", "endMs")

# Error type → the rest of the sentence after the location, from the input and pydantic's context.
_SIMPLE: dict[str, Any] = {
    "missing": lambda v, ctx: "is missing",
    "float_type": _not_a_number,
    "string_pattern_mismatch": _bad_name,
    "finite_number": lambda v, ctx: f"is {'NaN' if v != v else 'infinite'}; values must be finite",
    "whole_number": _whole_number,
    "number_list": lambda v, ctx: f"must be a list of numbers, not {type_name(ctx.get('got'))}",
    "list_length": lambda v, ctx: f"has {ctx['count']} values; expected {ctx['expected']}{ctx['what']}",
    "blank": lambda v, ctx: "is empty",
    "string_too_short": lambda v, ctx: "is empty",
    "video_type": lambda v, ctx: f"must be a video type (video/…), not {json.dumps(ctx.get('got'))}",
    "bool_type": lambda v, ctx: f"must be true or false, not {type_name(v)}",
    "string_type": lambda v, ctx: f"must be a string, not {type_name(v)}",
    "string_too_long": lambda v, ctx: f"is {len(v)} characters long; at most {ctx['max_length']}",
    "model_type": lambda v, ctx: f"must be an object, not {type_name(v)}",
    "model_attributes_type": lambda v, ctx: f"must be an object, not {type_name(v)}",
    "dict_type": lambda v, ctx: f"must be an object, not {type_name(v)}",
    "literal_error": lambda v, ctx: f"must be one of {_choices(ctx['expected'])}, not {_shown(v)}",
    "list_type": lambda v, ctx: f"must be a list, not {type_name(v)}",
    "too_short": lambda v, ctx: "must be a non-empty list",
    "too_long": lambda v, ctx: f"has {ctx.get('actual_length')} entries; at most {ctx['max_length']}",
    "greater_than_equal": lambda v, ctx: f"must be at least {ctx['ge']}, not {js_number(v)}",
    "greater_than": lambda v, ctx: f"is {js_number(v)}; it must be above {ctx['gt']}",
    "less_than_equal": lambda v, ctx: f"is {js_number(v)}; it must be at most {ctx['le']}",
}


def message(error: dict[str, Any], prefix: Loc = (), index_offset: int = 0) -> str:
    """One pydantic error as a sentence; ``prefix`` and ``index_offset`` place a part inside the whole take."""
    loc: Loc = prefix + tuple(error["loc"])
    if index_offset and len(loc) >= 2 and loc[0] == "frames" and isinstance(loc[1], int):
        loc = ("frames", loc[1] + index_offset, *loc[2:])
    kind, v, ctx = error["type"], error.get("input"), error.get("ctx") or {}
    at = where(loc)
    if kind == "extra_forbidden" and len(loc) >= 2 and loc[-2] == "features":
        blocks = ", ".join(TAKE_FEATURE_BLOCKS)
        return f"{where(loc[:-1])} has an unknown block {json.dumps(loc[-1], ensure_ascii=False)}; a take keeps only {blocks}"
    if loc == ("frames",) and kind == "too_short":
        return "the take has no frames: there is nothing to play"
    if kind == "less_than_equal" and loc and loc[-1] in _TIME_FIELDS:
        return f"{at} is {js_number(v)} ms; a take lasts at most {MAX_TAKE_HOURS} hours ({MAX_TAKE_MS} ms)"
    if loc == ("frames",) and kind == "too_long":
        return f"the take would have {ctx.get('actual_length')} frames; at most {MAX_FRAMES} (two hours at 30 fps)"
    simple = _SIMPLE.get(kind)
    if simple is not None:
        return f"{at} {simple(v, ctx)}"
    return f"{at}: {error['msg']}"  # pragma: no cover - every constraint the schema uses is named above


def raise_first(err: ValidationError, prefix: Loc = (), index_offset: int = 0) -> None:
    """Raise the first schema violation as a TakeFormatError (the user fixes one thing at a time)."""
    raise TakeFormatError(message(err.errors(include_url=False)[0], prefix, index_offset)) from None
