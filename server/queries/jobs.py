"""Training jobs (``training_jobs``): their state as the supervisor records it and the API reports it."""

from __future__ import annotations

import json
import sqlite3
from typing import Any

from server.db import now_iso


def get(db: sqlite3.Connection, job_id: int) -> sqlite3.Row | None:
    """The job's row."""
    return db.execute("SELECT * FROM training_jobs WHERE id = ?", (job_id,)).fetchone()


def newest_first(db: sqlite3.Connection, set_id: int | None = None) -> list[sqlite3.Row]:
    """Every job, or only the set's, newest first."""
    if set_id is None:
        return db.execute("SELECT * FROM training_jobs ORDER BY id DESC").fetchall()
    return db.execute("SELECT * FROM training_jobs WHERE set_id = ? ORDER BY id DESC", (set_id,)).fetchall()


def ids_of_set(db: sqlite3.Connection, set_id: int) -> list[int]:
    return [row["id"] for row in db.execute("SELECT id FROM training_jobs WHERE set_id = ?", (set_id,))]


def insert_queued(db: sqlite3.Connection, set_id: int, training_data_hash: str, config: dict[str, Any]) -> int:
    """A job waiting for a worker, with the inputs it will train on; returns its id."""
    return db.execute(
        "INSERT INTO training_jobs (set_id, status, progress, stage, training_data_hash, config, created_at)"
        " VALUES (?, 'queued', 0, 'waiting for a free worker', ?, ?, ?)",
        (set_id, training_data_hash, json.dumps(config), now_iso()),
    ).lastrowid


def mark_running(db: sqlite3.Connection, job_id: int, worker_pid: int) -> None:
    db.execute(
        "UPDATE training_jobs SET status = 'running', worker_pid = ?, started_at = ?,"
        " stage = 'starting the worker process', progress = 0 WHERE id = ?",
        (worker_pid, now_iso(), job_id),
    )


def set_progress(db: sqlite3.Connection, job_id: int, fraction: float, stage: str) -> None:
    db.execute("UPDATE training_jobs SET progress = ?, stage = ? WHERE id = ?", (fraction, stage, job_id))


def mark_succeeded(db: sqlite3.Connection, job_id: int, model_id: int) -> None:
    db.execute(
        "UPDATE training_jobs SET status = 'succeeded', progress = 1, stage = 'done', model_id = ?,"
        " worker_pid = NULL, finished_at = ? WHERE id = ?",
        (model_id, now_iso(), job_id),
    )


def mark_failed(db: sqlite3.Connection, job_id: int, message: str) -> None:
    db.execute(
        "UPDATE training_jobs SET status = 'failed', error = ?, worker_pid = NULL, finished_at = ? WHERE id = ?",
        (message, now_iso(), job_id),
    )


def fail_interrupted(db: sqlite3.Connection) -> int:
    """Mark jobs a previous server run left queued or running as failed; returns how many."""
    return db.execute(
        "UPDATE training_jobs SET status = 'failed', worker_pid = NULL, finished_at = ?,"
        " error = 'the server stopped before this job finished; nothing was saved, start training again'"
        " WHERE status IN ('queued', 'running')",
        (now_iso(),),
    ).rowcount
