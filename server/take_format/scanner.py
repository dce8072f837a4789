"""Reading take text as strict JSON: where it is not JSON, said as the browser's parser would say it."""

from __future__ import annotations

import json
import re
from typing import Any

from .limits import TakeFormatError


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


def parse_json_int(digits: str) -> int | float:
    """json's ``parse_int`` for take text (also for any reader of take files in pieces)."""
    # An integer too long for a double (over 300 digits) is read as JavaScript reads it, Infinity
    # (the validator then says "is infinite", as the browser does), and no 4300-digit string reaches
    # int(), which refuses it with a ValueError.
    return int(digits) if len(digits) <= 300 else float(digits)


def parse_json_text(text: str) -> Any:
    """JSON text → value, with the parse error said in words (where, and whether the file is cut off)."""
    if text.strip() == "":
        raise TakeFormatError("the file is empty: it holds no take")
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_int=parse_json_int)
    except (ValueError, RecursionError) as exc:
        raise _not_json(text, str(exc)) from None
