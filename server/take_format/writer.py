"""The canonical text of a take: byte-identical with serializeTake in web/src/takes/validate.ts (same key order,
JavaScript's number formatting)."""

from __future__ import annotations

import json
import re
from typing import Any

from .schema import TAKE_KEYS


def js_number(x: float | int) -> str:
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
        s = _EXPONENT.sub(lambda m: js_number(float(m.group())), s)
    return "[" + s + "]"


def _dump(v: Any, out: list[str]) -> None:
    if v is None:
        out.append("null")
    elif v is True:
        out.append("true")
    elif v is False:
        out.append("false")
    elif isinstance(v, (int, float)):
        out.append(js_number(v))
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
