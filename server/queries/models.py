"""Trained expression models (``models``): one row per model file and its metadata sidecar."""

from __future__ import annotations

import json
import sqlite3
from typing import Any

from server.queries import sets


def get(db: sqlite3.Connection, model_id: int) -> sqlite3.Row | None:
    """The model's row, with its set's ``current_model_id``."""
    return db.execute(
        "SELECT m.*, s.current_model_id FROM models m JOIN expression_sets s ON s.id = m.set_id WHERE m.id = ?",
        (model_id,),
    ).fetchone()


def of_set(db: sqlite3.Connection, set_id: int) -> list[sqlite3.Row]:
    """The set's models, newest (highest version) first."""
    return db.execute("SELECT * FROM models WHERE set_id = ? ORDER BY version DESC", (set_id,)).fetchall()


def all_files(db: sqlite3.Connection) -> set[str]:
    """Every model and sidecar file a row names (relative to data_dir)."""
    files: set[str] = set()
    for row in db.execute("SELECT file, meta_file FROM models"):
        files.update(row)
    return files


def insert(
    db: sqlite3.Connection, set_id: int, files: tuple[str, str], size: int, metadata: dict[str, Any], job_id: int | None
) -> int:
    """Add the model row (next version of the set) and make it current; call inside a transaction."""
    version = db.execute("SELECT coalesce(max(version), 0) + 1 FROM models WHERE set_id = ?", (set_id,)).fetchone()[0]
    model_id = db.execute(
        "INSERT INTO models (set_id, version, file, meta_file, labels, feature_schema, feature_schema_version,"
        " training_data_hash, code_version, sha256, size_bytes, job_id, created_at)"
        " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        (
            set_id,
            version,
            *files,
            json.dumps(metadata["labels"]),
            json.dumps(metadata["featureSchema"]),
            metadata["featureSchemaVersion"],
            metadata["trainingDataHash"],
            metadata["codeVersion"],
            metadata["modelSha256"],
            size,
            job_id,
            metadata["createdAt"],
        ),
    ).lastrowid
    sets.set_current_model(db, set_id, model_id)
    return model_id
