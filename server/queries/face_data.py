"""Face data rows: performers with their consent (``face_performers``), capture sessions
(``face_sessions``) and the chunks of frames each upload stored (``face_chunks``).

Reading a session's frames is :func:`common.face_data.session_frames` (training reads them too).
"""

from __future__ import annotations

import sqlite3

from server.db import now_iso


def performer(db: sqlite3.Connection, performer_id: int) -> sqlite3.Row | None:
    return db.execute("SELECT * FROM face_performers WHERE id = ?", (performer_id,)).fetchone()


def performers(db: sqlite3.Connection) -> list[sqlite3.Row]:
    """Every performer, oldest first."""
    return db.execute("SELECT * FROM face_performers ORDER BY id").fetchall()


def insert_performer(db: sqlite3.Connection, name: str, consent_text: str) -> int:
    """A performer and the consent text they agreed to, now; returns the id."""
    return db.execute(
        "INSERT INTO face_performers (name, consent_text, consent_at) VALUES (?, ?, ?)", (name, consent_text, now_iso())
    ).lastrowid


def delete_performer(db: sqlite3.Connection, performer_id: int) -> None:
    """Delete the performer; sessions and chunks go with it (ON DELETE CASCADE)."""
    db.execute("DELETE FROM face_performers WHERE id = ?", (performer_id,))


def session(db: sqlite3.Connection, session_id: int) -> sqlite3.Row | None:
    return db.execute("SELECT * FROM face_sessions WHERE id = ?", (session_id,)).fetchone()


def sessions_of(db: sqlite3.Connection, performer_id: int) -> list[sqlite3.Row]:
    """The performer's sessions, oldest first."""
    return db.execute("SELECT * FROM face_sessions WHERE performer_id = ? ORDER BY id", (performer_id,)).fetchall()


def all_session_ids(db: sqlite3.Connection) -> list[int]:
    return [row[0] for row in db.execute("SELECT id FROM face_sessions")]


def insert_session(db: sqlite3.Connection, performer_id: int) -> int:
    return db.execute(
        "INSERT INTO face_sessions (performer_id, created_at) VALUES (?, ?)", (performer_id, now_iso())
    ).lastrowid


def delete_session(db: sqlite3.Connection, session_id: int) -> None:
    """Delete the session; its chunks go with it (ON DELETE CASCADE)."""
    db.execute("DELETE FROM face_sessions WHERE id = ?", (session_id,))


def insert_chunk(db: sqlite3.Connection, session_id: int, expression: str, file: str, frame_count: int, sha256: str) -> None:
    db.execute(
        "INSERT INTO face_chunks (session_id, expression, file, frame_count, sha256, created_at)"
        " VALUES (?, ?, ?, ?, ?, ?)",
        (session_id, expression, file, frame_count, sha256, now_iso()),
    )


def expression_counts(db: sqlite3.Connection, session_id: int) -> dict[str, int]:
    """Frames per expression name, in the order the expressions were first uploaded."""
    rows = db.execute(
        "SELECT expression, sum(frame_count) AS n FROM face_chunks WHERE session_id = ?"
        " GROUP BY expression ORDER BY min(id)",
        (session_id,),
    )
    return {r["expression"]: r["n"] for r in rows}


def all_chunk_files(db: sqlite3.Connection) -> set[str]:
    """Every chunk file a row names (relative to data_dir)."""
    return {row[0] for row in db.execute("SELECT file FROM face_chunks")}
