"""Takes (``takes``): one row per take; its header, frames and video are files (``server/takes.py``)."""

from __future__ import annotations

import sqlite3
from typing import Any

from server.db import now_iso


def get(db: sqlite3.Connection, take_id: int) -> sqlite3.Row | None:
    """The take's row."""
    return db.execute("SELECT * FROM takes WHERE id = ?", (take_id,)).fetchone()


def newest_first(db: sqlite3.Connection) -> list[sqlite3.Row]:
    return db.execute("SELECT * FROM takes ORDER BY id DESC").fetchall()


def recording(db: sqlite3.Connection) -> list[sqlite3.Row]:
    """Takes still recording (some may have been interrupted)."""
    return db.execute("SELECT * FROM takes WHERE status = 'recording'").fetchall()


def insert(db: sqlite3.Connection, columns: dict[str, Any]) -> int:
    """A new take from column values (``updated_at`` is now); returns its id."""
    cols = {**columns, "updated_at": now_iso()}
    return db.execute(
        f"INSERT INTO takes ({', '.join(cols)}) VALUES ({', '.join('?' for _ in cols)})", tuple(cols.values())
    ).lastrowid


def delete(db: sqlite3.Connection, take_id: int) -> None:
    db.execute("DELETE FROM takes WHERE id = ?", (take_id,))


def appended(db: sqlite3.Connection, take_id: int, frame_count: int, last_t_ms: float, frames_bytes: int) -> None:
    """Record a chunk of frames as committed: the new count, last time and committed file length."""
    db.execute(
        "UPDATE takes SET frame_count = ?, last_t_ms = ?, frames_bytes = ?, updated_at = ? WHERE id = ?",
        (frame_count, last_t_ms, frames_bytes, now_iso(), take_id),
    )


def finished(db: sqlite3.Connection, take_id: int, fps: float, duration_ms: float, track_origin: str) -> None:
    db.execute(
        "UPDATE takes SET status = 'ready', fps = ?, duration_ms = ?, track_origin = ?, updated_at = ? WHERE id = ?",
        (fps, duration_ms, track_origin, now_iso(), take_id),
    )


def update(db: sqlite3.Connection, take_id: int, *, name: str | None = None, track_origin: str | None = None) -> None:
    """Rename the take and/or record its track's new origin (None: unchanged); it is changed now either way."""
    db.execute(
        "UPDATE takes SET name = coalesce(?, name), track_origin = coalesce(?, track_origin), updated_at = ? WHERE id = ?",
        (name, track_origin, now_iso(), take_id),
    )


def set_frames_bytes(db: sqlite3.Connection, take_id: int, frames_bytes: int) -> None:
    db.execute("UPDATE takes SET frames_bytes = ? WHERE id = ?", (frames_bytes, take_id))


def set_video(db: sqlite3.Connection, take_id: int, mime: str, size: int) -> None:
    db.execute("UPDATE takes SET video_mime = ?, video_bytes = ?, updated_at = ? WHERE id = ?", (mime, size, now_iso(), take_id))


def mark_recovered(db: sqlite3.Connection, row: sqlite3.Row, duration_ms: float, fps: float, track_origin: str | None) -> bool:
    """Close an interrupted recording unless an append arrived since ``row`` was read; True if it was."""
    return bool(db.execute(
        "UPDATE takes SET status = 'recovered', duration_ms = ?, fps = ?, track_origin = ? "
        "WHERE id = ? AND status = 'recording' AND updated_at = ?",
        (duration_ms, fps, track_origin, row["id"], row["updated_at"]),
    ).rowcount)
