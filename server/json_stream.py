"""Reading a JSON file piece by piece: the import endpoints' way to take files of hundreds of megabytes.

A :class:`JsonReader` walks the outer structure (an object's members, a list's items) itself and
hands each piece the caller asks for to the json module's C decoder (``raw_decode`` on a window of
the file), so memory holds the window (a megabyte or so) and one piece — a take's frame, a set's
recording — never the whole file. A piece larger than its ``limit`` raises :class:`TooLarge`;
:meth:`JsonReader.skip` walks into such a piece instead of holding it, to check that it is JSON.

Where the file is not JSON, :class:`JsonSyntaxError` says where as the take format's scanner does
(server/take_format/scanner.py ``json_problem``: the same kinds and byte offsets it finds on the
whole text), so a take refused in pieces gets the words the whole-text parser gives.
"""

from __future__ import annotations

import codecs
import json
import re
from typing import Any, BinaryIO

from server.take_format.scanner import json_problem, parse_json_int

CHUNK_CHARS = 1 << 20
_WS_RE = re.compile(r"[ \t\n\r]*")
# A decode error this close to the window's end may only mean the piece goes on in the next chunk.
_NEAR_END = 8
MAX_DEPTH = 512  # as json_problem: deeper nesting is refused


class JsonSyntaxError(Exception):
    """Not JSON: ``kind`` is "end" (cut off), "constant" (NaN / Infinity) or "char"; ``byte`` is where."""

    def __init__(self, kind: str, byte: int, token: str = "", char: str = "", reason: str = "") -> None:
        super().__init__(f"{kind} at byte {byte}")
        self.kind, self.byte, self.token, self.char, self.reason = kind, byte, token, char, reason


class TooLarge(Exception):
    """A piece asked for with :meth:`JsonReader.value` is over its limit (the reader stays before it)."""

    def __init__(self, byte: int, limit: int) -> None:
        super().__init__(f"a value at byte {byte} is over {limit} bytes")
        self.byte, self.limit = byte, limit


def _reject_constant(name: str) -> float:
    raise ValueError(name)


def first_invalid_utf8(f: BinaryIO, chunk_bytes: int = 1 << 20) -> int | None:
    """Byte offset of the first byte that is not UTF-8 in ``f`` (read from its start), or None."""
    f.seek(0)
    decoder = codecs.getincrementaldecoder("utf-8")("strict")
    offset = 0  # bytes handed to the decoder so far
    while True:
        data = f.read(chunk_bytes)
        pending = len(decoder.getstate()[0])
        try:
            decoder.decode(data, final=not data)
        except UnicodeDecodeError as exc:
            # exc.start counts from the bytes the decoder held back from the previous chunk.
            return offset - pending + exc.start
        if not data:
            return None
        offset += len(data)


class JsonReader:
    """A cursor over a UTF-8 JSON file (checked with :func:`first_invalid_utf8` first).

    ``strict``: NaN and Infinity are errors, and error positions follow ``json_problem`` (the take
    format); otherwise they are accepted as Python's json module accepts them (an expression-set file).
    """

    def __init__(self, f: BinaryIO, total_bytes: int, *, strict: bool, start_byte: int = 0, chunk_chars: int = CHUNK_CHARS) -> None:
        f.seek(start_byte)
        self._f = f
        self._decoder = codecs.getincrementaldecoder("utf-8")("strict")
        self._text = ""
        self._i = 0
        self._base = start_byte  # byte offset of self._text[0]
        self._eof = False
        self._chunk = chunk_chars
        self.total_bytes = total_bytes
        self.strict = strict
        # Strict reads numbers as the take format's parser does (parse_json_int: huge integers are Infinity).
        decoder = json.JSONDecoder(parse_constant=_reject_constant, parse_int=parse_json_int) if strict else json.JSONDecoder()
        self._decode = decoder.raw_decode

    # --- the window ------------------------------------------------------------------------------

    def _fill(self, want: int) -> None:
        """Read until ``want`` characters lie ahead of the cursor, or the file ends."""
        while not self._eof and len(self._text) - self._i < want:
            data = self._f.read(max(self._chunk, want - (len(self._text) - self._i)))
            tail = self._decoder.decode(data, final=not data)
            self._eof = not data
            if self._i:
                dropped = self._text[: self._i]
                self._base += len(dropped) if dropped.isascii() else len(dropped.encode("utf-8"))
                self._text = self._text[self._i :] + tail
                self._i = 0
            else:
                self._text += tail

    def byte_at(self, pos: int | None = None) -> int:
        """The file's byte offset of window position ``pos`` (the cursor by default)."""
        pos = self._i if pos is None else pos
        head = self._text[:pos]
        return self._base + (len(head) if head.isascii() else len(head.encode("utf-8")))

    def _end(self) -> JsonSyntaxError:
        return JsonSyntaxError("end", self.total_bytes)

    def _char(self, pos: int) -> JsonSyntaxError:
        return JsonSyntaxError("char", self.byte_at(pos), char=self._text[pos] if pos < len(self._text) else "")

    # --- structure -------------------------------------------------------------------------------

    def ws(self) -> None:
        """Skip whitespace (JSON's four characters)."""
        while True:
            self._i = _WS_RE.match(self._text, self._i).end()
            if self._i < len(self._text) or self._eof:
                return
            self._fill(1)

    def peek(self) -> str:
        """The character at the cursor ('' at the end of the file)."""
        if self._i >= len(self._text):
            self._fill(1)
        return self._text[self._i] if self._i < len(self._text) else ""

    def skip_bom(self) -> None:
        """Step over a UTF-8 byte-order mark at the cursor (json.loads accepts one on bytes)."""
        if self.peek() == "\ufeff":
            self._i += 1

    def at_end(self) -> bool:
        """After whitespace, is this the end of the file?"""
        self.ws()
        return self.peek() == ""

    def expect_end(self) -> None:
        """Nothing but whitespace may follow the top-level value."""
        if not self.at_end():
            raise self._char(self._i)

    def _expect(self, ch: str) -> None:
        self.ws()
        c = self.peek()
        if c == "":
            raise self._end()
        if c != ch:
            raise self._char(self._i)
        self._i += 1

    def members(self, limit: int):
        """Iterate an object's keys (the cursor at ``{``); after each key the cursor is at its value,
        which the caller must read (:meth:`value`, :meth:`skip` or a nested walk) before the next."""
        self._expect("{")
        self.ws()
        if self.peek() == "}":
            self._i += 1
            return
        while True:
            self.ws()
            c = self.peek()
            if c == "":
                raise self._end()
            if c != '"':
                raise self._char(self._i)
            key = self.value(limit)
            self._expect(":")
            self.ws()
            yield key
            self.ws()
            c = self.peek()
            if c == "":
                raise self._end()
            self._i += 1
            if c == "}":
                return
            if c != ",":
                raise self._char(self._i - 1)

    def items(self):
        """Iterate a list's items by index (the cursor at ``[``); the caller reads each item."""
        self._expect("[")
        self.ws()
        if self.peek() == "]":
            self._i += 1
            return
        index = 0
        while True:
            self.ws()
            yield index
            index += 1
            self.ws()
            c = self.peek()
            if c == "":
                raise self._end()
            self._i += 1
            if c == "]":
                return
            if c != ",":
                raise self._char(self._i - 1)

    # --- pieces ----------------------------------------------------------------------------------

    def _locate(self, exc: Exception) -> JsonSyntaxError | None:
        """Where the piece at the cursor stops being JSON; None when the window may just be too short."""
        if self.strict:
            problem = json_problem(self._text[self._i :])
            if problem is None:  # pragma: no cover - the decoder and the scanner agree on JSON
                return JsonSyntaxError("char", self.byte_at(), reason=str(exc))
            kind, pos, token = problem
            if kind == "end":
                return self._end() if self._eof else None
            return JsonSyntaxError(kind, self.byte_at(self._i + pos), token, char=self._text[self._i + pos])
        if isinstance(exc, json.JSONDecodeError):
            cut = exc.pos >= len(self._text) - _NEAR_END or exc.msg.startswith("Unterminated string")
            if cut:
                return self._end() if self._eof else None
            return JsonSyntaxError("char", self.byte_at(exc.pos), char=self._text[exc.pos : exc.pos + 1], reason=exc.msg)
        return JsonSyntaxError("char", self.byte_at(), reason=str(exc))

    def value(self, limit: int) -> Any:
        """Decode the value at the cursor (at most ``limit`` bytes of text, else TooLarge) and move past it."""
        self.ws()
        want = min(self._chunk, limit)
        while True:
            self._fill(want)
            if self._i >= len(self._text):
                raise self._end()
            try:
                value, end = self._decode(self._text, self._i)
            except (ValueError, RecursionError) as exc:
                # A decode error near the window's end (or an unterminated string) may only be the cut.
                if isinstance(exc, json.JSONDecodeError) and not self._eof:
                    cut = exc.pos >= len(self._text) - _NEAR_END or exc.msg.startswith("Unterminated string")
                    if cut and len(self._text) - self._i < limit:
                        want = min(max(want * 2, len(self._text) - self._i + self._chunk), limit)
                        continue
                problem = self._locate(exc)
                if problem is not None:
                    raise problem from None
                if len(self._text) - self._i >= limit:
                    raise TooLarge(self.byte_at(), limit) from None
                want = min(max(want * 2, len(self._text) - self._i + self._chunk), limit)
                continue
            if end == len(self._text) and not self._eof:
                # A number may go on in the next chunk ("12" then "34"): read on and decode again.
                if len(self._text) - self._i >= limit:
                    raise TooLarge(self.byte_at(), limit)
                want = min(max(want * 2, len(self._text) - self._i + self._chunk), limit)
                continue
            self._i = end
            return value

    def skip(self, limit: int, depth: int = 0) -> None:
        """Move past the value at the cursor, checking it is JSON, without ever holding more than ``limit``."""
        if depth > MAX_DEPTH:
            raise self._char(self._i)
        try:
            self.value(limit)
            return
        except TooLarge:
            c = self.peek()
            if c == "{":
                for _ in self.members(limit):
                    self.skip(limit, depth + 1)
            elif c == "[":
                for _ in self.items():
                    self.skip(limit, depth + 1)
            else:
                raise  # one string over the limit

    def kind_here(self) -> str:
        """The JSON type of the value at the cursor, by its first character, as messages name it."""
        self.ws()
        c = self.peek()
        return {"{": "an object", "[": "a list", '"': "a string", "t": "a boolean", "f": "a boolean", "n": "null"}.get(c, "a number")
