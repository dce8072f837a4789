"""Recordings of an expression (``recordings``): one row per stored file of frames."""

from __future__ import annotations

import sqlite3
from typing import NamedTuple


class StoredFile(NamedTuple):
    """A recording's file and what the row says about it, in column order (booleans bind as 0 / 1)."""

    file: str  # relative to data_dir
    frame_count: int
    has_landmarks: bool
    has_crops: bool
    duration_ms: float
    sha256: str  # of the canonical content, not the file bytes
    size_bytes: int


def get(db: sqlite3.Connection, recording_id: int) -> sqlite3.Row | None:
    """The recording's row, with its expression's ``set_id``."""
    return db.execute(
        "SELECT r.*, e.set_id FROM recordings r JOIN expressions e ON e.id = r.expression_id WHERE r.id = ?",
        (recording_id,),
    ).fetchone()


def of_expression(db: sqlite3.Connection, expression_id: int) -> list[sqlite3.Row]:
    """The expression's recordings, oldest first."""
    return db.execute("SELECT * FROM recordings WHERE expression_id = ? ORDER BY id", (expression_id,)).fetchall()


def training_inputs(db: sqlite3.Connection, set_id: int) -> list[sqlite3.Row]:
    """Every recording of the set with its expression's name (``label``), in a stable order."""
    return db.execute(
        "SELECT r.id, r.file, r.sha256, r.frame_count, e.name AS label FROM recordings r"
        " JOIN expressions e ON e.id = r.expression_id WHERE e.set_id = ? ORDER BY e.id, r.id",
        (set_id,),
    ).fetchall()


def all_files(db: sqlite3.Connection) -> set[str]:
    """Every file a recording row names (relative to data_dir)."""
    return {row[0] for row in db.execute("SELECT file FROM recordings")}


def insert(db: sqlite3.Connection, expression_id: int, stored: StoredFile, now: str) -> int:
    """A new recording of the expression; returns its id."""
    return db.execute(
        "INSERT INTO recordings (expression_id, file, frame_count, has_landmarks, has_crops, duration_ms,"
        " sha256, size_bytes, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        (expression_id, *stored, now, now),
    ).lastrowid


def replace(db: sqlite3.Connection, recording_id: int, stored: StoredFile, now: str) -> None:
    """Point the recording at a new file (a retake), keeping its id."""
    db.execute(
        "UPDATE recordings SET file = ?, frame_count = ?, has_landmarks = ?, has_crops = ?, duration_ms = ?,"
        " sha256 = ?, size_bytes = ?, updated_at = ? WHERE id = ?",
        (*stored, now, recording_id),
    )


def delete(db: sqlite3.Connection, recording_id: int) -> None:
    db.execute("DELETE FROM recordings WHERE id = ?", (recording_id,))
