"""Expressions of a set (``expressions``), with their recording and frame counts."""

from __future__ import annotations

import sqlite3


def get(db: sqlite3.Connection, expression_id: int) -> sqlite3.Row | None:
    """The expression's row."""
    return db.execute("SELECT * FROM expressions WHERE id = ?", (expression_id,)).fetchone()


def of_set(db: sqlite3.Connection, set_id: int) -> list[sqlite3.Row]:
    """The set's expressions, neutral first, then in the order they were added."""
    return db.execute("SELECT * FROM expressions WHERE set_id = ? ORDER BY is_neutral DESC, id", (set_id,)).fetchall()


def _counted(db: sqlite3.Connection, where: str, params: tuple) -> list[sqlite3.Row]:
    return db.execute(
        "SELECT e.*, count(r.id) AS recording_count, coalesce(sum(r.frame_count), 0) AS frame_count"
        f" FROM expressions e LEFT JOIN recordings r ON r.expression_id = e.id WHERE {where}"
        " GROUP BY e.id ORDER BY e.is_neutral DESC, e.id",
        params,
    ).fetchall()


def counted_of_set(db: sqlite3.Connection, set_id: int) -> list[sqlite3.Row]:
    """The set's expressions (neutral first) with ``recording_count`` and ``frame_count``."""
    return _counted(db, "e.set_id = ?", (set_id,))


def counted(db: sqlite3.Connection, expression_id: int) -> sqlite3.Row | None:
    """One expression with ``recording_count`` and ``frame_count``."""
    rows = _counted(db, "e.id = ?", (expression_id,))
    return rows[0] if rows else None


def insert(db: sqlite3.Connection, set_id: int, name: str, now: str, *, is_neutral: bool = False) -> int:
    """A new expression; raises sqlite3.IntegrityError when the set has the name already (any case)."""
    return db.execute(
        "INSERT INTO expressions (set_id, name, is_neutral, created_at) VALUES (?, ?, ?, ?)",
        (set_id, name, int(is_neutral), now),
    ).lastrowid


def rename(db: sqlite3.Connection, expression_id: int, name: str) -> None:
    """Raises sqlite3.IntegrityError when the set has the name already (any case)."""
    db.execute("UPDATE expressions SET name = ? WHERE id = ?", (name, expression_id))


def delete(db: sqlite3.Connection, expression_id: int) -> None:
    """Delete the expression; its recordings go with it (ON DELETE CASCADE)."""
    db.execute("DELETE FROM expressions WHERE id = ?", (expression_id,))
