"""Reading an expression-set export in pieces, one recording at a time (POST /api/sets/import).

FastAPI would parse the whole file, then pydantic would build a model of every frame of every
recording: many times the file in memory. Here the file (spooled to disk by server.uploads) is
walked with server.json_stream: each recording is read, checked (``RecordingData``, then
``parse_recording`` against the set's blocks), written to its .npz file and dropped before the next
is read, so memory is a few times the largest recording. Everything else in the file is small and
read whole.

The verdict is what the whole-body endpoint gave, in its words and order: not JSON; the schema
(every fault, as a 422 ``RequestValidationError`` the API's handler words); the set-level checks
(feature schema, blocks, names, one neutral); the first recording that is unusable; the model. Any
refusal removes the recording files written so far, so a bad file stores nothing.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, BinaryIO

from fastapi import HTTPException
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError

from common.data_folder import dumps
from recognition.classify.model import ModelFormatError, model_from_json
from recognition.features.schema import BLOCK_NAMES, FEATURE_SCHEMA_VERSION, block_size
from server.api.schemas import NEUTRAL, ExportedExpression, ExportedSet, ExpressionSetExport, RecordingData
from server.json_stream import JsonReader, JsonSyntaxError, TooLarge, first_invalid_utf8
from server.queries.recordings import StoredFile
from server.recordings import UploadError, parse_recording
from server.storage import RecordingArrays

MAX_PART_BYTES = 128 * 1024**2  # any part but a recording (the model is a few megabytes)
MAX_LISTED_ERRORS = 100  # schema faults collected (the 422 lists this many)
_WHERE = "\x00expression name\x00"  # a recording's message names its expression, known once it is checked
_STAND_INS = {"an object": {}, "a list": [], "a string": "", "a number": 0, "a boolean": False, "null": None}


def _order(fields: dict) -> dict[str, int]:
    order: dict[str, int] = {}
    for index, (name, info) in enumerate(fields.items()):
        order[name] = index
        if info.alias:
            order[info.alias] = index
    return order


_TOP = _order(ExpressionSetExport.model_fields)
_EXPRESSION = _order(ExportedExpression.model_fields)


def corrupt(message: str) -> HTTPException:
    """422 in the import's words (as server/api/expressions.py words it)."""
    return HTTPException(422, f"import file is not a valid Mimic expression-set export: {message}")


@dataclass
class ImportedExpression:
    name: str
    is_neutral: bool
    files: list[StoredFile]


@dataclass
class ImportedSet:
    """A checked export whose recordings are written (files not yet referenced by any row)."""

    name: str
    blocks: list[str]
    expressions: list[ImportedExpression]
    model_bytes: bytes | None
    model_metadata: dict[str, Any] | None
    files: list[str] = field(default_factory=list)  # every file written, to remove on a later failure


def _blocks_of(raw_set: Any) -> list[str] | None:
    """The blocks recordings are checked against, when the file's ``set`` allows any to be stored."""
    try:
        exported = ExportedSet.model_validate(raw_set)
    except ValidationError:
        return None
    if exported.feature_schema_version != FEATURE_SCHEMA_VERSION:
        return None
    chosen = set(exported.feature_blocks)
    blocks = [b for b in BLOCK_NAMES if b in chosen]
    return blocks or None


def _loc_order(loc: tuple) -> tuple:
    if not loc:
        return (-1,)
    top = _TOP.get(loc[0], len(_TOP))
    if loc[0] == "expressions" and len(loc) >= 2 and isinstance(loc[1], int):
        part = _EXPRESSION.get(loc[2], len(_EXPRESSION)) if len(loc) >= 3 else -1
        index = loc[3] if len(loc) >= 4 and loc[2] == "recordings" and isinstance(loc[3], int) else -1
        return (top, loc[1], part, index)
    return (top,)


class _Expressions:
    """The ``expressions`` list as it streams by: a skeleton without recordings, and the recordings written."""

    def __init__(self, write: Callable[[RecordingArrays], StoredFile], remove: Callable[[list[str]], None], max_recording_bytes: int) -> None:
        self.write, self.remove, self.limit = write, remove, max_recording_bytes
        self.written: list[str] = []
        self.reset(None, None)

    def reset(self, raw_set: Any, offset: int | None) -> None:
        self.remove(self.written)
        self.written = []
        self.raw_set = raw_set  # the `set` the recordings were checked against
        self.blocks = _blocks_of(raw_set)
        self.offset = offset
        self.skeleton: Any = None
        self.files: dict[int, list[StoredFile]] = {}
        self.errors: list[dict[str, Any]] = []
        self.too_large: str | None = None
        self.upload_error: tuple[int, str] | None = None

    def read(self, reader: JsonReader) -> None:
        """Walk the list at the cursor."""
        if reader.peek() != "[":
            self.skeleton = _part(reader, MAX_PART_BYTES)
            return
        self.skeleton = []
        for i in reader.items():
            if reader.peek() != "{":
                self.skeleton.append(_part(reader, MAX_PART_BYTES))
                continue
            expression: dict[str, Any] = {}
            for key in reader.members(MAX_PART_BYTES):
                if key == "recordings" and reader.peek() == "[":
                    expression[key] = []  # checked one by one below, not with the skeleton
                    self._drop_files(i)  # a repeated key: the last one counts
                    for j in reader.items():
                        self._recording(reader, i, j)
                elif key in _EXPRESSION:
                    expression[key] = _part(reader, MAX_PART_BYTES)
                else:
                    reader.skip(MAX_PART_BYTES)
            self.skeleton.append(expression)

    def _drop_files(self, i: int) -> None:
        dropped = [s.file for s in self.files.pop(i, [])]
        self.remove(dropped)
        self.written = [f for f in self.written if f not in dropped]

    def _recording(self, reader: JsonReader, i: int, j: int) -> None:
        try:
            raw = reader.value(self.limit)
        except TooLarge:
            self.too_large = self.too_large or (
                f"expressions[{i}] recordings[{j}] is over {self.limit} bytes; a recording is uploaded in one "
                "request, so no export holds one this large"
            )
            reader.skip(self.limit)
            return
        try:
            data = RecordingData.model_validate(raw)
        except ValidationError as err:
            for e in err.errors(include_url=False):
                if len(self.errors) < MAX_LISTED_ERRORS:
                    self.errors.append({**e, "loc": ("expressions", i, "recordings", j, *e["loc"])})
            return
        del raw
        if self.errors or self.too_large or self.upload_error is not None or self.blocks is None:
            return  # refused whatever follows: check the schema only, store nothing more
        try:
            rec = parse_recording(data, self.blocks, f"expressions[{i}] ({_WHERE}) recordings[{j}]")
        except UploadError as exc:
            self.upload_error = (i, str(exc))
            return
        del data
        stored = self.write(rec)
        self.written.append(stored.file)
        self.files.setdefault(i, []).append(stored)


def _part(reader: JsonReader, limit: int) -> Any:
    """A small part of the file, whole; one over ``limit`` stands in as an empty value of its type."""
    try:
        return reader.value(limit)
    except TooLarge:
        kind = reader.kind_here()
        reader.skip(limit)
        return _STAND_INS[kind]


def _json_error(problem: JsonSyntaxError) -> RequestValidationError:
    if problem.kind == "end":
        reason = f"the file is cut off at byte {problem.byte}"
    else:
        reason = f"{problem.reason or 'unexpected character'} at byte {problem.byte}"
    return RequestValidationError([{"type": "json_invalid", "loc": ("body", problem.byte), "msg": "JSON decode error", "input": {}, "ctx": {"error": reason}}])


def read_set_export(
    f: BinaryIO,
    total_bytes: int,
    *,
    write_recording: Callable[[RecordingArrays], StoredFile],
    remove: Callable[[list[str]], None],
    max_recording_bytes: int,
) -> ImportedSet:
    """Check the export in ``f`` and write its recordings (``write_recording``); raises the 422 to send.

    On any refusal the files written are removed (``remove``) before the exception leaves.
    """
    expressions = _Expressions(write_recording, remove, max_recording_bytes)
    try:
        return _read(f, total_bytes, expressions)
    except BaseException:
        remove(expressions.written)
        raise


def _read(f: BinaryIO, total_bytes: int, expressions: _Expressions) -> ImportedSet:
    bad = first_invalid_utf8(f)
    if bad is not None:
        raise corrupt(f"request body is not valid JSON (not UTF-8 text: byte {bad})")
    reader = JsonReader(f, total_bytes, strict=False)
    head: dict[str, Any] = {}
    too_large: str | None = None
    try:
        reader.skip_bom()
        if reader.at_end():
            raise RequestValidationError([{"type": "missing", "loc": ("body",), "msg": "Field required", "input": None}])
        if reader.peek() != "{":
            value = _part(reader, MAX_PART_BYTES)
            reader.expect_end()
            try:
                ExpressionSetExport.model_validate(value)
            except ValidationError as err:
                raise RequestValidationError([{**e, "loc": ("body", *e["loc"])} for e in err.errors(include_url=False)]) from None
            raise corrupt("the file holds no expression set")  # pragma: no cover - only an object validates
        present = False
        for key in reader.members(MAX_PART_BYTES):
            if key == "expressions":
                present = True
                expressions.reset(head.get("set"), reader.byte_at())
                expressions.read(reader)
            elif key in _TOP:
                try:
                    head[key] = reader.value(MAX_PART_BYTES)
                except TooLarge:
                    too_large = too_large or f"{key} is over {MAX_PART_BYTES} bytes"
                    reader.skip(MAX_PART_BYTES)
            else:
                reader.skip(MAX_PART_BYTES)
        reader.expect_end()
        if present and head.get("set") != expressions.raw_set and _blocks_of(head.get("set")) is not None:
            # The recordings came before the `set` that says how to check them (or it changed): again.
            offset = expressions.offset
            expressions.reset(head.get("set"), offset)
            expressions.read(JsonReader(f, total_bytes, strict=False, start_byte=offset))
    except JsonSyntaxError as problem:
        raise _json_error(problem) from None

    if too_large or expressions.too_large:
        raise corrupt(too_large or expressions.too_large)
    skeleton = dict(head)
    if present:
        skeleton["expressions"] = expressions.skeleton
    errors = list(expressions.errors)
    body = None
    try:
        body = ExpressionSetExport.model_validate(skeleton)
    except ValidationError as err:
        errors += err.errors(include_url=False)
    if errors:
        errors.sort(key=lambda e: _loc_order(tuple(e["loc"])))
        raise RequestValidationError([{**e, "loc": ("body", *e["loc"])} for e in errors])
    return _check(body, expressions)


def _check(body: ExpressionSetExport, expressions: _Expressions) -> ImportedSet:
    """The checks the schema cannot make, in the order the whole-body endpoint made them."""
    if body.set.feature_schema_version != FEATURE_SCHEMA_VERSION:
        raise corrupt(
            f"its features follow feature schema {body.set.feature_schema_version}, this server uses "
            f"{FEATURE_SCHEMA_VERSION}; it cannot be trained here"
        )
    chosen = set(body.set.feature_blocks)
    blocks = [b for b in BLOCK_NAMES if b in chosen]
    if not blocks:
        raise corrupt("set.featureBlocks is empty")
    names = [e.name.casefold() for e in body.expressions]
    if len(set(names)) != len(names):
        raise corrupt("two expressions have the same name")
    neutrals = [e for e in body.expressions if e.is_neutral]
    if len(neutrals) != 1 or neutrals[0].name != NEUTRAL or NEUTRAL not in names:
        raise corrupt(f"it must hold exactly one neutral expression, named {NEUTRAL!r}")
    if expressions.upload_error is not None:
        i, text = expressions.upload_error
        raise corrupt(text.replace(_WHERE, repr(body.expressions[i].name)))

    model_bytes = metadata = None
    if body.model is not None:
        document = body.model.document.model_dump(mode="json")
        try:
            model = model_from_json(document)
        except ModelFormatError as exc:
            raise corrupt(f"model: {exc}") from None
        if set(model.labels) - {e.name for e in body.expressions} or model.labels[0] != NEUTRAL:
            raise corrupt(f"model labels {list(model.labels)} do not match the file's expressions")
        if model.n_features != sum(block_size(b) for b in blocks):
            raise corrupt(f"model expects {model.n_features} features, the set's blocks give {sum(block_size(b) for b in blocks)}")
        model_bytes = dumps(document)
        metadata = {**body.model.metadata.model_dump(mode="json", by_alias=True), "modelSha256": hashlib.sha256(model_bytes).hexdigest()}

    imported = [
        ImportedExpression(e.name, e.is_neutral, expressions.files.get(i, [])) for i, e in enumerate(body.expressions)
    ]
    return ImportedSet(body.set.name, blocks, imported, model_bytes, metadata, files=list(expressions.written))
