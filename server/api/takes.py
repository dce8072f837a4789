"""Takes: recorded performances as per-frame results (web/src/takes/format.ts), stored while they are
recorded (a chunk of frames every second), listed, renamed, re-tracked, exported and imported.

Storage and crash safety are in server/takes.py; the format's rules in server/take_format.py (the
same rules as the browser's validate.ts, so a take refused here is refused there with the same words).
Every refusal changes nothing that is stored.
"""

from __future__ import annotations

import os
import sqlite3
import tempfile
from pathlib import Path as FsPath
from typing import IO, Annotated, Any, Literal

from fastapi import APIRouter, HTTPException, Path, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import FileResponse
from pydantic import Field

from common.data_folder import TMP_PREFIX, fsync_dir
from server import db as dbm
from server import takes as store
from server.api.common import ERRORS, ID_RANGE, TOO_LARGE, ErrorResponse, Input, Wire, download_name, found, operation_id
from server.api.deps import AppSettings, Db
from server.queries import takes as rows
from server.db import now_iso
from server.api.errors import DISK_FULL
from server.disk import check_space
from server.storage import tmp_folder
from server.take_format.stream import NotUtf8, parse_take_file
from server.uploads import CHECK_EVERY_BYTES, spool_body
from server.take_format import (
    TakeFormatError,
    to_json,
    validate_character,
    validate_duration,
    validate_fps,
    validate_name,
    validate_recognizer,
    validate_source,
    validate_track,
)

router = APIRouter(tags=["takes"], responses=ERRORS, generate_unique_id_function=operation_id)

TakeId = Annotated[int, Path(alias="takeId", description="Take id.", **ID_RANGE)]
_CONFLICT = {409: {"model": ErrorResponse, "description": "The take's state does not allow this (e.g. it is finished)."}}
_TAKE_JSON = {
    200: {
        "description": "The whole take (web/src/takes/format.ts, schema version 1).",
        "content": {"application/json": {"schema": {"type": "object", "additionalProperties": True}}},
    }
}
_TAKE_BODY = {
    "requestBody": {
        "required": True,
        "description": "A whole take file (format mimic-take, schema version 1), as exported.",
        "content": {"application/json": {"schema": {"type": "object", "additionalProperties": True}}},
    }
}
_VIDEO_BODY = {
    "requestBody": {
        "required": True,
        "description": "The source video, raw bytes, with its own Content-Type (video/webm, video/mp4, …).",
        "content": {"video/*": {"schema": {"type": "string", "format": "binary"}}},
    }
}


class TakeCharacter(Wire):
    """The character a take was recorded with."""

    kind: Literal["cutout", "mesh"]
    id: str


class TakeSummary(Wire):
    """A take as listed (without its frames)."""

    id: int
    name: str
    created_at: str
    updated_at: str
    status: Literal["recording", "ready", "recovered"] = Field(
        description="recording: frames are being appended; ready: finished; recovered: the recording was "
        "interrupted and the take was closed with the frames that had been saved."
    )
    duration_ms: float
    frame_count: int
    fps: float
    source_kind: Literal["camera", "file"]
    character: TakeCharacter
    has_video: bool
    track_origin: Literal["live", "edited", "redecoded"] | None


class TakeCreate(Input):
    """Start a take: what it is recorded from and with (frames follow with appendTakeFrames)."""

    name: Any = Field(description="Shown in the list; 1-200 characters.")
    source: dict[str, Any] = Field(description="TakeSource: {kind: camera|file, label, widthPx, heightPx}.")
    fps: float | None = Field(None, description="Expected frame rate; the measured one comes with finish.")
    character: dict[str, Any] = Field(description="TakeCharacterRef: {kind: cutout|mesh, id}.")
    recognizer: dict[str, Any] | None = Field(None, description="TakeRecognizerRef, or null without a custom model.")


class TakeFramesAppend(Input):
    """The frames recorded since the last append (about one second), in order."""

    frames: list[Any]


class TakeFramesAppended(Wire):
    """Frames stored so far."""

    frame_count: int


class TakeFinish(Input):
    """Close the recording: the measured fps and duration, and the live expression track."""

    track: dict[str, Any]
    duration_ms: Any
    fps: Any


class TakeUpdate(Input):
    """Rename a take, or store an edited / accepted re-decoded track."""

    name: Any = None
    track: dict[str, Any] | None = None


def _unprocessable(exc: TakeFormatError, prefix: str = "") -> HTTPException:
    return HTTPException(422, f"{prefix}{exc}")


def _take_row(db: sqlite3.Connection, take_id: int) -> sqlite3.Row:
    return found(rows.get(db, take_id), "take", take_id)


def _summary(row: sqlite3.Row) -> TakeSummary:
    return TakeSummary(
        id=row["id"],
        name=row["name"],
        created_at=row["created_at"],
        updated_at=row["updated_at"],
        status=row["status"],
        duration_ms=row["duration_ms"],
        frame_count=row["frame_count"],
        fps=row["fps"],
        source_kind=row["source_kind"],
        character=TakeCharacter(kind=row["character_kind"], id=row["character_id"]),
        has_video=row["video_mime"] is not None,
        track_origin=row["track_origin"],
    )


def _insert(db: sqlite3.Connection, name: str, status: str, source: dict, character: dict, created_at: str, **columns: Any) -> int:
    cols = {
        "name": name,
        "status": status,
        "source_kind": source["kind"],
        "character_kind": character["kind"],
        "character_id": character["id"],
        "created_at": created_at,
        **columns,
    }
    with dbm.transaction(db):
        return rows.insert(db, cols)


def _drop(db: sqlite3.Connection, data_dir, take_id: int) -> None:
    with dbm.transaction(db):
        rows.delete(db, take_id)
    store.remove_take_files(data_dir, take_id)


# --- routes ------------------------------------------------------------------------------------------------


@router.get("/takes", response_model=list[TakeSummary])
def list_takes(db: Db) -> list[TakeSummary]:
    """Every take, newest first (the server closes interrupted recordings as "recovered" in the background)."""
    return [_summary(r) for r in rows.newest_first(db)]


@router.post("/takes", response_model=TakeSummary, status_code=201)
def create_take(body: TakeCreate, db: Db, settings: AppSettings) -> TakeSummary:
    """Start recording a take (status "recording"); frames follow in chunks."""
    try:
        name = validate_name(body.name)
        source = validate_source(body.source)
        character = validate_character(body.character)
        recognizer = validate_recognizer(body.recognizer)
        fps = validate_fps(body.fps) if body.fps is not None else None
    except TakeFormatError as exc:
        raise _unprocessable(exc) from None
    take_id = _insert(db, name, "recording", source, character, now_iso(), fps=fps or 0.0)
    header = {"createdAt": _take_row(db, take_id)["created_at"], "source": source, "fps": fps or store.DEFAULT_FPS,
              "durationMs": 0, "character": character, "recognizer": recognizer, "track": None}  # fmt: skip
    try:
        store.write_header(settings.data_dir, take_id, header)
    except BaseException:
        _drop(db, settings.data_dir, take_id)
        raise
    return _summary(_take_row(db, take_id))


@router.post("/takes/{takeId}/frames", response_model=TakeFramesAppended, responses={**_CONFLICT, **TOO_LARGE})
def append_take_frames(take_id: TakeId, body: TakeFramesAppend, db: Db, settings: AppSettings) -> TakeFramesAppended:
    """Append the next chunk of frames; durable when this returns (a crash loses at most the next chunk)."""
    row = _take_row(db, take_id)
    if row["status"] == "ready":
        raise HTTPException(409, f"take {take_id} is finished; frames can only be added while it is recording")
    header = store.read_header(settings.data_dir, take_id)
    resent = store.already_stored(body.frames, row, header, settings.data_dir)
    try:
        frames = store.check_chunk(body.frames[resent:], row, header)
    except TakeFormatError as exc:
        raise _unprocessable(exc, "frames not added: ") from None
    if not frames:
        return TakeFramesAppended(frame_count=row["frame_count"])
    lines = [to_json(f) for f in frames]
    with dbm.transaction(db):
        # Under the write lock: two appends to one take cannot interleave their bytes.
        row = _take_row(db, take_id)
        if row["status"] == "ready":
            raise HTTPException(409, f"take {take_id} is finished; frames can only be added while it is recording")
        after = row["last_t_ms"] if row["frame_count"] else None
        if after is not None and not frames[0]["tMs"] > after:
            raise HTTPException(409, f"frames not added: they start at {frames[0]['tMs']} ms, not after the stored frames (up to {after} ms); was this chunk sent twice?")
        size = store.append_frame_lines(settings.data_dir, take_id, row["frames_bytes"], lines)
        try:
            rows.appended(db, take_id, row["frame_count"] + len(frames), frames[-1]["tMs"], size)
        except BaseException:
            # Not committed: the file goes back to its committed length (still under the write lock).
            store.truncate_frames(settings.data_dir, take_id, row["frames_bytes"])
            raise
    return TakeFramesAppended(frame_count=row["frame_count"] + len(frames))


@router.post("/takes/{takeId}/finish", response_model=TakeSummary, responses=_CONFLICT)
def finish_take(take_id: TakeId, body: TakeFinish, db: Db, settings: AppSettings) -> TakeSummary:
    """Close the recording with its measured fps, duration and live track (status "ready")."""
    row = _take_row(db, take_id)
    if row["status"] == "ready":
        raise HTTPException(409, f"take {take_id} is already finished")
    if row["frame_count"] == 0:
        raise HTTPException(409, f"take {take_id} has no frames: nothing was recorded, so there is nothing to keep; delete it")
    try:
        fps = validate_fps(body.fps)
        duration = validate_duration(body.duration_ms, [{"tMs": row["last_t_ms"]}])
        track = validate_track(body.track, duration)
    except TakeFormatError as exc:
        raise _unprocessable(exc, "take not finished: ") from None
    header = store.read_header(settings.data_dir, take_id)
    store.write_header(settings.data_dir, take_id, {**header, "fps": fps, "durationMs": duration, "track": track})
    with dbm.transaction(db):
        rows.finished(db, take_id, fps, duration, track["origin"])
    return _summary(_take_row(db, take_id))


def _take_text(db: sqlite3.Connection, settings, take_id: int, with_id: bool) -> tuple[sqlite3.Row, bytes]:
    row = _take_row(db, take_id)
    if not (store.take_folder(settings.data_dir, take_id) / store.HEADER_FILE).is_file():
        # The server stopped between creating the row and writing its header: nobody was told the
        # take exists, and the background recovery removes it once it is stale.
        raise HTTPException(404, f"take {take_id} was never completely created (the server stopped while starting it)")
    if row["frame_count"] == 0:
        raise HTTPException(409, f"take {take_id} has no frames (the recording stopped before its first second was saved); delete it")
    # A take still recording gets the duration and track its frames give so far (not stored).
    header = store.finalize_from_frames(settings.data_dir, row) if row["status"] == "recording" else store.read_header(settings.data_dir, take_id)
    frames = store.read_frame_lines(settings.data_dir, take_id, row["frames_bytes"])
    return row, store.assemble_take_text(header, row, frames.lines, take_id if with_id else None)


@router.get("/takes/{takeId}", responses={**_TAKE_JSON, **_CONFLICT})
def get_take(take_id: TakeId, db: Db, settings: AppSettings) -> Response:
    """The whole take (format.ts shape, id set)."""
    _, text = _take_text(db, settings, take_id, with_id=True)
    return Response(text, media_type="application/json")


@router.get("/takes/{takeId}/export.json", responses={**_TAKE_JSON, **_CONFLICT})
def export_take(take_id: TakeId, db: Db, settings: AppSettings) -> Response:
    """The take as a file (id left out: the file belongs to no server); imports back to the same bytes."""
    row, text = _take_text(db, settings, take_id, with_id=False)
    filename = download_name(row["name"], "take", ".mimic-take.json")
    return Response(text, media_type="application/json", headers={"Content-Disposition": f'attachment; filename="{filename}"'})


@router.patch("/takes/{takeId}", response_model=TakeSummary, responses=_CONFLICT)
def update_take(take_id: TakeId, body: TakeUpdate, db: Db, settings: AppSettings) -> TakeSummary:
    """Rename the take and/or replace its track (an edit, or a re-decoded track the user accepted)."""
    row = _take_row(db, take_id)
    try:
        name = validate_name(body.name) if body.name is not None else None
        track = None
        if body.track is not None:
            if row["status"] == "recording":
                raise HTTPException(409, f"take {take_id} is still recording; finish it before editing its track")
            track = validate_track(body.track, row["duration_ms"])
    except TakeFormatError as exc:
        raise _unprocessable(exc, "take not changed: ") from None
    if track is not None:
        header = store.read_header(settings.data_dir, take_id)
        store.write_header(settings.data_dir, take_id, {**header, "track": track})
    with dbm.transaction(db):
        rows.update(db, take_id, name=name, track_origin=track["origin"] if track is not None else None)
    return _summary(_take_row(db, take_id))


@router.delete("/takes/{takeId}", status_code=204, response_class=Response, response_model=None)
def delete_take(take_id: TakeId, db: Db, settings: AppSettings) -> Response:
    """Delete a take, its frames and its video."""
    _take_row(db, take_id)
    _drop(db, settings.data_dir, take_id)
    return Response(status_code=204)


def _import(db: sqlite3.Connection, settings, spool: IO[bytes], size: int) -> TakeSummary:
    # Read in pieces (server/take_format/stream.py): the frames go to a file in tmp/ as they are
    # checked; only a take that passed everything gets a row, its header and that file renamed in.
    fd, staged = tempfile.mkstemp(dir=tmp_folder(settings.data_dir), prefix=TMP_PREFIX, suffix=".ndjson")
    try:
        with os.fdopen(fd, "w+b") as out:
            try:
                parsed = parse_take_file(spool, size, out)
            except NotUtf8 as exc:
                raise HTTPException(422, f"take not imported: the file is not UTF-8 text (byte {exc.byte}); is it a take file?") from None
            except TakeFormatError as exc:
                raise _unprocessable(exc, "take not imported: ") from None
            out.flush()
            os.fsync(out.fileno())
        take = parsed.take
        take_id = _insert(
            db, take["name"], "ready", take["source"], take["character"], take["createdAt"],
            frame_count=parsed.frame_count, last_t_ms=parsed.last_t_ms, duration_ms=take["durationMs"], fps=take["fps"],
            track_origin=take["track"]["origin"],
        )  # fmt: skip
        try:
            header = {k: take[k] for k in ("createdAt", "source", "fps", "durationMs", "character", "recognizer", "track")}
            store.write_header(settings.data_dir, take_id, header)
            folder = store.take_folder(settings.data_dir, take_id)
            os.replace(staged, folder / store.FRAMES_FILE)
            fsync_dir(folder)
            with dbm.transaction(db):
                rows.set_frames_bytes(db, take_id, parsed.frames_bytes)
        except BaseException:
            _drop(db, settings.data_dir, take_id)
            raise
    finally:
        FsPath(staged).unlink(missing_ok=True)
    return _summary(_take_row(db, take_id))


@router.post("/takes/import", response_model=TakeSummary, status_code=201, responses={**TOO_LARGE, **DISK_FULL}, openapi_extra=_TAKE_BODY)
async def import_take(request: Request, db: Db, settings: AppSettings) -> TakeSummary:
    """Store a take file as a new take (new id); checked first, so a bad file stores nothing. Its video is not in the file.

    The file is spooled to the data folder's disk and read in pieces in a worker thread, so memory
    stays a few frames' worth however long the take, and the server answers meanwhile.
    """
    spool, size = await spool_body(request, settings)
    with spool:
        return await run_in_threadpool(_import, db, settings, spool, size)


def _store_video(db: sqlite3.Connection, settings, take_id: int, path: str, size: int, mime: str) -> TakeSummary:
    folder = store.take_folder(settings.data_dir, take_id)
    os.replace(path, folder / store.VIDEO_FILE)
    fsync_dir(folder)
    with dbm.transaction(db):
        rows.set_video(db, take_id, mime, size)
    return _summary(_take_row(db, take_id))


@router.put("/takes/{takeId}/video", response_model=TakeSummary, responses={**TOO_LARGE, **DISK_FULL, 415: {"model": ErrorResponse, "description": "Not a video."}}, openapi_extra=_VIDEO_BODY)
async def put_take_video(take_id: TakeId, request: Request, db: Db, settings: AppSettings) -> TakeSummary:
    """Keep the take's source video alongside it (replaces an earlier one); the old one stays until the new one is whole."""
    await run_in_threadpool(_take_row, db, take_id)
    mime = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if not mime.startswith("video/"):
        raise HTTPException(415, f"the body must be a video sent with Content-Type video/… (got {mime or 'none'})")
    folder = store.take_folder(settings.data_dir, take_id)
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=TMP_PREFIX)
    size = checked = 0
    try:
        with os.fdopen(fd, "wb") as f:
            async for chunk in request.stream():
                f.write(chunk)
                size += len(chunk)
                if size - checked >= CHECK_EVERY_BYTES:  # a video without Content-Length is checked as it comes
                    check_space(settings.data_dir, settings.min_free_disk_bytes)
                    checked = size
            f.flush()
            os.fsync(f.fileno())
        if size == 0:
            raise HTTPException(422, "the video is empty (0 bytes); send the recorded file")
        return await run_in_threadpool(_store_video, db, settings, take_id, tmp, size, mime)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@router.get(
    "/takes/{takeId}/video",
    response_class=FileResponse,
    responses={200: {"description": "The take's source video.", "content": {"video/*": {"schema": {"type": "string", "format": "binary"}}}}},
)
def get_take_video(take_id: TakeId, db: Db, settings: AppSettings) -> FileResponse:
    """The source video kept with the take."""
    row = _take_row(db, take_id)
    path = store.take_folder(settings.data_dir, take_id) / store.VIDEO_FILE
    if row["video_mime"] is None or not path.exists():
        raise HTTPException(404, f"take {take_id} has no video (it was recorded without keeping one)")
    return FileResponse(path, media_type=row["video_mime"])
