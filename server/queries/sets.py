"""Expression sets (``expression_sets``)."""

from __future__ import annotations

import json
import sqlite3

from server.db import now_iso


def get(db: sqlite3.Connection, set_id: int) -> sqlite3.Row | None:
    """The set's row."""
    return db.execute("SELECT * FROM expression_sets WHERE id = ?", (set_id,)).fetchone()


def all_sets(db: sqlite3.Connection) -> list[sqlite3.Row]:
    """Every set, oldest first."""
    return db.execute("SELECT * FROM expression_sets ORDER BY id").fetchall()


def blocks(row: sqlite3.Row) -> list[str]:
    """The set's feature block names, in schema order."""
    return json.loads(row["feature_blocks"])


def insert(db: sqlite3.Connection, name: str, feature_blocks: list[str], feature_schema_version: int, now: str) -> int:
    """A new set (without expressions); returns its id."""
    return db.execute(
        "INSERT INTO expression_sets (name, feature_blocks, feature_schema_version, created_at, updated_at)"
        " VALUES (?, ?, ?, ?, ?)",
        (name, json.dumps(feature_blocks), feature_schema_version, now, now),
    ).lastrowid


def rename(db: sqlite3.Connection, set_id: int, name: str) -> None:
    db.execute("UPDATE expression_sets SET name = ?, updated_at = ? WHERE id = ?", (name, now_iso(), set_id))


def touch(db: sqlite3.Connection, set_id: int, now: str | None = None) -> None:
    """Mark the set changed (its expressions or recordings were)."""
    db.execute("UPDATE expression_sets SET updated_at = ? WHERE id = ?", (now or now_iso(), set_id))


def set_current_model(db: sqlite3.Connection, set_id: int, model_id: int) -> None:
    db.execute("UPDATE expression_sets SET current_model_id = ?, updated_at = ? WHERE id = ?", (model_id, now_iso(), set_id))


def delete(db: sqlite3.Connection, set_id: int) -> None:
    """Delete the set; its expressions, recordings, models and jobs go with it (ON DELETE CASCADE)."""
    db.execute("DELETE FROM expression_sets WHERE id = ?", (set_id,))
