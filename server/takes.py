"""Takes on disk: a database row plus a folder, appended to while recording.

Layout under ``data_dir``::

    takes/<id>/take.json        the take without its frames (format, source, recognizer, track, …)
    takes/<id>/frames.ndjson    one frame per line, in the canonical text of server.take_format
    takes/<id>/video            the source video, when kept (its MIME type is in the row)

Crash safety while recording. The browser sends the frames of the last second as one chunk; the
chunk's lines are written after the committed end of ``frames.ndjson`` (cutting off whatever an
earlier, unacknowledged write left there), fsynced, and only then is the new committed length
(``frames_bytes``) stored in the row. A crash mid-chunk therefore leaves at worst a half-written
tail past ``frames_bytes``, which every read ignores: the take loses that chunk, never an earlier
one, and a resent chunk cannot be stored twice. A take whose recording stopped without "finish"
(the tab closed, the machine died) becomes "recovered" once it has been idle for
``RECORDING_STALE_S``: its duration, fps and track are computed from the frames that were saved,
as the browser would have (web/src/takes/builder.ts).
"""

from __future__ import annotations

import json
import os
import shutil
import sqlite3
import statistics
import time
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from common.data_folder import atomic_write, fsync_dir
from server import db as dbm
from server.queries import takes as rows
from server.take_format import (
    CANONICAL_LABELS,
    TAKE_FORMAT,
    TAKE_KEYS,
    TAKE_SCHEMA_VERSION,
    to_json,
    validate_frame,
    validate_frames,
)

TAKES_DIR = "takes"
HEADER_FILE = "take.json"
FRAMES_FILE = "frames.ndjson"
VIDEO_FILE = "video"
# A recording appends every second; one silent for this long was interrupted.
RECORDING_STALE_S = 15.0
#: How often the server looks for recordings gone stale (server/app.py _recover_recordings).
RECOVERY_POLL_S = 1.0
DEFAULT_FPS = 30.0
NEUTRAL = "neutral"
DECIMALS = 5  # web/src/takes/format.ts TAKE_DECIMALS


def take_folder(data_dir: Path, take_id: int) -> Path:
    """The take's folder."""
    return data_dir / TAKES_DIR / str(take_id)


@dataclass(frozen=True)
class StoredFrames:
    """What a read of ``frames.ndjson`` found: the committed frame lines, and whether a tail was dropped."""

    lines: list[bytes]
    tail_dropped: bool


def read_frame_lines(data_dir: Path, take_id: int, committed_bytes: int) -> StoredFrames:
    """The committed frames as canonical JSON lines (not parsed: an export just joins them).

    Bytes past ``committed_bytes`` (a chunk whose write a crash interrupted) are ignored; a file
    shorter than that (a disk that lost its tail) gives the complete lines it still has.
    """
    path = take_folder(data_dir, take_id) / FRAMES_FILE
    try:
        with open(path, "rb") as f:
            data = f.read(committed_bytes)
            tail = bool(f.read(1))
    except FileNotFoundError:
        return StoredFrames([], committed_bytes > 0)
    lines = data.split(b"\n")
    # A complete file ends with a newline, so the last piece is empty; otherwise it is cut off.
    cut = lines.pop() != b""
    return StoredFrames(lines, tail or cut or len(data) < committed_bytes)


def parse_frame_lines(lines: list[bytes]) -> list[dict[str, Any]]:
    """Stored lines → frame dicts (only for what needs the values: recovery, provisional tracks)."""
    return [json.loads(line) for line in lines]


def append_frame_lines(data_dir: Path, take_id: int, committed_bytes: int, lines: list[str]) -> int:
    """Write ``lines`` after the committed end of the frames file, durably; returns the new committed length.

    A write that fails (a full disk, an I/O error) cuts the file back to ``committed_bytes`` before
    the error goes on, so a refused chunk leaves nothing behind.
    """
    folder = take_folder(data_dir, take_id)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / FRAMES_FILE
    created = not path.exists()
    data = "".join(line + "\n" for line in lines).encode("utf-8")
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        # Cut off what an unacknowledged write may have left: the client sends that chunk again.
        os.ftruncate(fd, committed_bytes)
        os.lseek(fd, committed_bytes, os.SEEK_SET)
        try:
            view = memoryview(data)
            while view:
                written = os.write(fd, view)
                view = view[written:]
            os.fsync(fd)
        except BaseException:
            _cut_back(fd, committed_bytes)
            raise
    finally:
        os.close(fd)
    if created:
        fsync_dir(folder)
    return committed_bytes + len(data)


def _cut_back(fd: int, committed_bytes: int) -> None:
    try:
        os.ftruncate(fd, committed_bytes)
        os.fsync(fd)
    except OSError:  # the write's own error is the one to report; reads ignore the tail anyway
        pass


def truncate_frames(data_dir: Path, take_id: int, committed_bytes: int) -> None:
    """Cut the frames file back to ``committed_bytes``: a chunk written but not committed (its row
    update failed) leaves nothing behind."""
    path = take_folder(data_dir, take_id) / FRAMES_FILE
    try:
        fd = os.open(path, os.O_RDWR)
    except FileNotFoundError:
        return
    try:
        _cut_back(fd, committed_bytes)
    finally:
        os.close(fd)


def write_header(data_dir: Path, take_id: int, header: dict[str, Any]) -> None:
    """take.json, atomically (the old header or the new one, never half of one)."""
    atomic_write(take_folder(data_dir, take_id) / HEADER_FILE, to_json(header).encode("utf-8"))


def read_header(data_dir: Path, take_id: int) -> dict[str, Any]:
    """take.json as written by :func:`write_header`."""
    return json.loads((take_folder(data_dir, take_id) / HEADER_FILE).read_bytes())


def remove_take_files(data_dir: Path, take_id: int) -> None:
    """Delete the take's folder (after the row is gone)."""
    shutil.rmtree(take_folder(data_dir, take_id), ignore_errors=True)


# --- what the browser computes, for takes that never finished ------------------------------------------


def _round(v: float) -> float:
    return round(v, DECIMALS) + 0.0


def measured_fps_and_duration(times: list[float]) -> tuple[float, float]:
    """Median fps and duration (last frame + one median interval), as TakeBuilder computes them."""
    if not times:
        return DEFAULT_FPS, 0.0
    intervals = [b - a for a, b in zip(times, times[1:], strict=False)]
    if not intervals:
        return DEFAULT_FPS, _round(times[-1] + 1000 / DEFAULT_FPS)
    frame_ms = statistics.median(intervals)
    return round(1000 / frame_ms, 3), _round(times[-1] + frame_ms)


def live_track(frames: list[dict[str, Any]], recognizer: dict[str, Any] | None, duration_ms: float) -> dict[str, Any]:
    """The live expression track from per-frame labels (TakeBuilder.track in the browser)."""
    if recognizer is not None:
        labels = list(recognizer["labels"])
        fallback = NEUTRAL if NEUTRAL in labels else labels[0]
        per_frame = [f.get("label") or fallback for f in frames]
        model_id = recognizer.get("modelId")
    elif any(f.get("canonical") for f in frames):
        labels = list(CANONICAL_LABELS)
        per_frame = [(f.get("canonical") or {}).get("label", NEUTRAL) for f in frames]
        model_id = None
    else:
        return {"labels": [NEUTRAL], "segments": [{"startMs": 0, "endMs": duration_ms, "label": NEUTRAL}], "origin": "live", "modelId": None}
    segments: list[dict[str, Any]] = []
    for i, (frame, label) in enumerate(zip(frames, per_frame, strict=True)):
        if segments and segments[-1]["label"] == label:
            continue
        start = 0 if i == 0 else frame["tMs"]
        if segments:
            segments[-1]["endMs"] = start
        segments.append({"startMs": start, "endMs": duration_ms, "label": label})
    return {"labels": labels, "segments": segments, "origin": "live", "modelId": model_id}


# --- rows ------------------------------------------------------------------------------------------------


def _parse_iso(s: str) -> float:
    return datetime.fromisoformat(s.replace("Z", "+00:00")).timestamp()


def is_stale(row: sqlite3.Row, now_s: float | None = None) -> bool:
    """A take still "recording" that has not been appended to for RECORDING_STALE_S."""
    now_s = time.time() if now_s is None else now_s
    return row["status"] == "recording" and now_s - _parse_iso(row["updated_at"]) >= RECORDING_STALE_S


def finalize_from_frames(data_dir: Path, row: sqlite3.Row) -> dict[str, Any]:
    """Duration, fps and track of a take that never finished, from the frames that were saved."""
    header = read_header(data_dir, row["id"])
    frames = parse_frame_lines(read_frame_lines(data_dir, row["id"], row["frames_bytes"]).lines)
    fps, duration = measured_fps_and_duration([f["tMs"] for f in frames])
    header["fps"] = fps
    header["durationMs"] = duration
    header["track"] = live_track(frames, header.get("recognizer"), duration) if frames else None
    return header


def recover_stale(conn: sqlite3.Connection, data_dir: Path, starting: bool = False) -> list[int]:
    """Mark every interrupted recording "recovered", with what its saved frames say; returns their ids.

    ``starting``: the server has just started, so no request of the previous run is in flight and a
    recording without its header is removed at once (otherwise once it is stale).
    """
    recovered = []
    for row in rows.recording(conn):
        headerless = not (take_folder(data_dir, row["id"]) / HEADER_FILE).is_file()
        if not is_stale(row) and not (starting and headerless):
            continue
        if headerless:
            # Killed between inserting the row and writing its header: create_take never answered,
            # so no client holds this take and no frame was acknowledged. Without this, every later
            # listing failed reading the missing header (found by the soak suite).
            with dbm.transaction(conn):
                rows.delete(conn, row["id"])
            remove_take_files(data_dir, row["id"])
            continue
        header = finalize_from_frames(data_dir, row)
        write_header(data_dir, row["id"], header)
        with dbm.transaction(conn):
            # Re-checked under the write lock: an append may have arrived since.
            changed = rows.mark_recovered(conn, row, header["durationMs"], header["fps"], header["track"] and "live")
        if changed:
            recovered.append(row["id"])
    return recovered


def assemble_take_text(header: dict[str, Any], row: sqlite3.Row, frame_lines: list[bytes], take_id: int | None) -> bytes:
    """The whole take as canonical text (serialize_take's bytes) without parsing the stored frames."""
    doc = {
        **header,
        "format": TAKE_FORMAT,
        "schemaVersion": TAKE_SCHEMA_VERSION,
        "id": take_id,
        "name": row["name"],
        "video": {"mime": row["video_mime"], "sizeBytes": row["video_bytes"]} if row["video_mime"] else None,
    }
    parts = []
    for key in TAKE_KEYS:
        if key == "frames":
            value = b"[" + b",\n".join(frame_lines) + b"]"
        else:
            value = to_json(doc[key]).encode("utf-8")
        parts.append(json.dumps(key).encode() + b":" + value)
    return b"{" + b",\n".join(parts) + b"}\n"


def already_stored(frames: Any, row: sqlite3.Row, header: dict[str, Any], data_dir: Path) -> int:
    """How many leading frames of a chunk are the stored take's last frames, byte for byte.

    A chunk whose reply was lost is sent again (with the frames recorded since after it): those
    frames are acknowledged again instead of refused, so the recording goes on. 0 when none.
    """
    if not row["frame_count"] or not isinstance(frames, list):
        return 0
    k = 0
    for f in frames:
        t = f.get("tMs") if isinstance(f, dict) else None
        if type(t) not in (int, float) or t > row["last_t_ms"]:
            break
        k += 1
    if k == 0 or k > row["frame_count"]:
        return 0
    recognizer = header.get("recognizer")
    try:
        lines = [to_json(validate_frame(f, i, recognizer["labels"] if recognizer else None)).encode() for i, f in enumerate(frames[:k])]
    except ValueError:
        return 0
    stored = read_frame_lines(data_dir, row["id"], row["frames_bytes"]).lines
    return k if stored[-k:] == lines else 0


def check_chunk(frames: Any, row: sqlite3.Row, header: dict[str, Any]) -> list[dict[str, Any]]:
    """A chunk to append, validated as frames ``frame_count…`` of the take (raises TakeFormatError)."""
    recognizer = header.get("recognizer")
    after = row["last_t_ms"] if row["frame_count"] else None
    return validate_frames(frames, recognizer["labels"] if recognizer else None, first_index=row["frame_count"], after_ms=after)
