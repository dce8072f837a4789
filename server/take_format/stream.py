"""Reading a take file in pieces: :func:`parse_take_file` gives what ``parse_take`` gives, frame by frame.

``parse_take`` needs the whole text, its parsed value and the validated take in memory at once:
several times the file. Here the file is walked with server.json_stream: every key but ``frames``
is read whole (they are small), the frames one at a time, checked against the schema a batch at a
time and written out as canonical lines (the ``frames.ndjson`` the take store keeps) as they come.
What the rules need of a frame once it is written (its time, whether it has a face and landmarks,
its posterior's length, its label) is kept: a few dozen bytes a frame. Memory is the read window,
one batch of frames and those facts, however long the take.

The verdict is the one ``parse_take`` gives the whole text, with its words: the first fault in the
same order — not JSON (anywhere in the file), not a take (format, schemaVersion), the schema in the
take's field order (the frames where they stand among the keys), then the rules (recognizer labels,
frames, duration, track). ``tests/test_server_import_stream.py`` holds the two side by side on the
shared vectors' every invalid variant.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from typing import Annotated, Any, BinaryIO

from pydantic import TypeAdapter, ValidationError

from server.json_stream import JsonReader, JsonSyntaxError, TooLarge, first_invalid_utf8

from .limits import MAX_FRAMES, TAKE_SCHEMA_VERSION, TakeFormatError
from .problems import message
from .schema import TAKE_KEYS, Take
from .validate import _FRAMES, TAKE_SCHEMA, _checked, _distinct, _duration_rule, _frames_rules, _track_rules, parse_take, validate_header
from .writer import to_json

BATCH_FRAMES = 256  # frames checked and written at a time
MAX_FRAME_BYTES = 4 * 1024**2  # a frame is ~14 KB; a "frame" this big is not one
MAX_KEY_BYTES = 64 * 1024**2  # any other key's value (the track of a two-hour take is ~15 MB)
WHOLE_TEXT_BYTES = 16 * 1024**2  # a file that is not an object at all is read whole up to this size
_FRAMES_INDEX = TAKE_KEYS.index("frames")
_FRAMES_FIELD = TypeAdapter(Annotated[list[Any], Take.model_fields["frames"]])  # the list's own constraints
_STAND_IN_FRAME = {"tMs": 0, "face": False}  # validates, so the rest of the take is checked alone


class NotUtf8(ValueError):
    """The file is not UTF-8 text; ``byte`` is the first offending byte."""

    def __init__(self, byte: int) -> None:
        super().__init__(f"not UTF-8 at byte {byte}")
        self.byte = byte


@dataclass(frozen=True)
class StreamedTake:
    """A take read by :func:`parse_take_file`: everything but its frames (which went to ``out``)."""

    take: dict[str, Any]  # validate_take's result without "frames"
    frame_count: int
    last_t_ms: float
    frames_bytes: int  # what was written to ``out``


def _syntax(problem: JsonSyntaxError) -> TakeFormatError:
    # scanner._not_json's words, from the position the reader found.
    if problem.kind == "end":
        return TakeFormatError(f"not JSON (the file is cut off at byte {problem.byte}?): export the take again")
    if problem.kind == "constant":
        return TakeFormatError(
            f"not JSON: {problem.token} at byte {problem.byte} is not a JSON number (the file holds a NaN or infinite value)"
        )
    return TakeFormatError(f"not JSON: unexpected {json.dumps(problem.char, ensure_ascii=False)} at byte {problem.byte}")


class _Frames:
    """The frames list as it streams by: checked in batches, written as canonical lines, facts kept."""

    def __init__(self, out: BinaryIO) -> None:
        self.out = out
        self.start = out.tell()
        self.reset()

    def reset(self) -> None:
        # A second "frames" key replaces the first (JSON's last one wins, as in json.loads).
        self.out.seek(self.start)
        self.out.truncate()
        self.count = 0
        self.batch: list[Any] = []
        self.facts: list[tuple[float, bool, bool, int | None, str | None]] = []
        self.error: TakeFormatError | None = None
        self.bytes = 0
        self.raw: Any = None  # the value when it is not a list
        self.is_list = False

    def add(self, frame: Any) -> None:
        if self.error is None and self.count < MAX_FRAMES:
            self.batch.append(frame)
            if len(self.batch) >= BATCH_FRAMES:
                self.flush()
        self.count += 1

    def flush(self) -> None:
        batch, self.batch = self.batch, []
        if not batch or self.error is not None:
            return
        first = len(self.facts)  # the batch's first frame: every earlier one passed
        try:
            checked = _checked(_FRAMES, batch, ("frames",), first)
        except TakeFormatError as exc:
            self.error = exc
            return
        lines = []
        for f in checked:
            posterior = f["posterior"]
            label = f["label"]
            self.facts.append((f["tMs"], f["face"], f["landmarks"] is not None, None if posterior is None else len(posterior),
                               None if label is None else sys.intern(label)))  # fmt: skip
            lines.append(to_json(f))
        data = ("\n".join(lines) + "\n").encode("utf-8")
        self.out.write(data)
        self.bytes += len(data)

    def schema_error(self, present: bool) -> TakeFormatError | None:
        """The frames' first schema fault, as pydantic would report it for the whole take."""
        if not present:
            return TakeFormatError(message({"type": "missing", "loc": ("frames",), "input": None}))
        if not self.is_list:
            try:
                _checked(_FRAMES_FIELD, self.raw, ("frames",))
            except TakeFormatError as exc:
                return exc
            return None  # pragma: no cover - a value that is not a list never passes
        if self.count == 0:
            return TakeFormatError("the take has no frames: there is nothing to play")
        if self.count > MAX_FRAMES:
            return TakeFormatError(f"the take would have {self.count} frames; at most {MAX_FRAMES} (two hours at 30 fps)")
        return self.error

    def rules(self, labels: list[str] | None) -> None:
        """The per-frame rules (times, face vs landmarks, posterior, label) on the kept facts."""
        previous = None
        for start in range(0, len(self.facts), BATCH_FRAMES):
            frames = [
                {"tMs": t, "face": face, "landmarks": () if lm else None, "posterior": None if n is None else range(n), "label": label}
                for t, face, lm, n, label in self.facts[start : start + BATCH_FRAMES]
            ]  # fmt: skip
            _frames_rules(frames, labels, start, previous)
            previous = frames[-1]["tMs"]


def _whole_text(f: BinaryIO) -> dict[str, Any]:
    f.seek(0)
    return parse_take(f.read().decode("utf-8"))


def parse_take_file(f: BinaryIO, total_bytes: int, out: BinaryIO, *, chunk_chars: int | None = None) -> StreamedTake:
    """Check the take file ``f`` (``total_bytes`` long) and write its frames' canonical lines to ``out``.

    Raises NotUtf8, or TakeFormatError with ``parse_take``'s message for the same file; ``out`` then
    holds a partial result the caller throws away.
    """
    bad = first_invalid_utf8(f)
    if bad is not None:
        raise NotUtf8(bad)
    options = {"chunk_chars": chunk_chars} if chunk_chars else {}
    reader = JsonReader(f, total_bytes, strict=True, **options)
    try:
        return _walk(reader, f, total_bytes, out)
    except JsonSyntaxError as problem:
        raise _syntax(problem) from None


def _walk(reader: JsonReader, f: BinaryIO, total_bytes: int, out: BinaryIO) -> StreamedTake:
    if reader.at_end():
        raise TakeFormatError("the file is empty: it holds no take")
    if reader.peek() != "{":
        if total_bytes <= WHOLE_TEXT_BYTES:
            _whole_text(f)  # raises: parse_take's words for whatever this is
        kind = reader.kind_here()
        try:
            reader.skip(MAX_KEY_BYTES)
            reader.expect_end()
        except TooLarge:
            pass
        raise TakeFormatError(f"this is not a Mimic take (the file holds {kind}, not an object)")

    head: dict[str, Any] = {}
    frames = _Frames(out)
    frames_present = False
    too_large: TakeFormatError | None = None
    for key in reader.members(MAX_KEY_BYTES):
        if key == "frames":
            if frames_present:
                frames.reset()
            frames_present = True
            if reader.peek() == "[":
                frames.is_list = True
                for i in reader.items():
                    try:
                        frames.add(reader.value(MAX_FRAME_BYTES))
                    except TooLarge:
                        too_large = too_large or TakeFormatError(
                            f"frame {i} is over {MAX_FRAME_BYTES} bytes; a take's frame is tens of kilobytes: is this a take file?"
                        )
                        reader.skip(MAX_FRAME_BYTES)
                frames.flush()
            else:
                try:
                    frames.raw = reader.value(MAX_KEY_BYTES)
                except TooLarge:
                    too_large = too_large or TakeFormatError(f"frames must be a list, not {reader.kind_here()}")
                    reader.skip(MAX_KEY_BYTES)
        elif key in TAKE_KEYS:
            try:
                head[key] = reader.value(MAX_KEY_BYTES)
            except TooLarge:
                too_large = too_large or TakeFormatError(f"{key} is over {MAX_KEY_BYTES} bytes: is this a take file?")
                reader.skip(MAX_KEY_BYTES)
        else:
            reader.skip(MAX_KEY_BYTES)  # unknown keys are dropped, as the schema drops them
    reader.expect_end()

    # The file is JSON. Now parse_take's order: is it a take, the schema, the rules.
    if too_large is not None:
        raise too_large
    validate_header(head)
    head_errors: list[dict[str, Any]] = []
    try:
        whole = TAKE_SCHEMA.validate_python({**head, "schemaVersion": TAKE_SCHEMA_VERSION, "frames": [_STAND_IN_FRAME]})
    except ValidationError as err:
        head_errors = err.errors(include_url=False)
    before = [e for e in head_errors if TAKE_KEYS.index(e["loc"][0]) < _FRAMES_INDEX]
    if before:
        raise TakeFormatError(message(before[0]))
    frames_error = frames.schema_error(frames_present)
    if frames_error is not None:
        raise frames_error
    if head_errors:
        raise TakeFormatError(message(head_errors[0]))

    take = TAKE_SCHEMA.dump_python(whole)
    del take["frames"]
    recognizer = take["recognizer"]
    labels = _distinct(recognizer["labels"], "recognizer.labels") if recognizer else None
    frames.rules(labels)
    last_t = frames.facts[-1][0]
    _duration_rule(take["durationMs"], [{"tMs": last_t}], "durationMs")
    _track_rules(take["track"], take["durationMs"], "track")
    return StreamedTake(take=take, frame_count=frames.count, last_t_ms=last_t, frames_bytes=frames.bytes)
