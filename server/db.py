"""SQLite storage: schema migrations at startup and one connection per request.

Every write goes through :func:`transaction` (``BEGIN IMMEDIATE`` … ``COMMIT``) on a connection in
autocommit mode, so either the whole change is on disk when the request is acknowledged or none of
it is. WAL with ``synchronous=FULL`` makes a committed transaction survive a crash or power loss.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterator, Sequence
from contextlib import closing, contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Annotated

from fastapi import Depends, Request

BUSY_TIMEOUT_MS = 5000  # a worker process may hold the write lock briefly; wait rather than fail


class DatabaseError(RuntimeError):
    """The database cannot be opened or migrated; the message says why and what to do."""


@dataclass(frozen=True)
class Migration:
    """One schema step; ``statements`` run in order inside the same transaction as the version bump."""

    version: int
    description: str
    statements: Sequence[str]


# Append only: never edit a migration that has shipped, add the next version instead.
MIGRATIONS: tuple[Migration, ...] = (
    Migration(
        1,
        "meta key/value table and migration history",
        (
            "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL) STRICT",
            "CREATE TABLE schema_migrations ("
            " version INTEGER PRIMARY KEY, description TEXT NOT NULL, applied_at TEXT NOT NULL) STRICT",
            "INSERT INTO meta (key, value) VALUES ('created_at', strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))",
        ),
    ),
    Migration(
        2,
        "custom expressions: sets, expressions, recordings, trained models, training jobs",
        (
            # AUTOINCREMENT so an id is never reused: a deleted recording's id must not come back
            # naming another recording's data in a client that still holds the old one.
            "CREATE TABLE expression_sets ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " name TEXT NOT NULL,"
            " feature_blocks TEXT NOT NULL,"  # JSON list of recognition.features block names
            " feature_schema_version INTEGER NOT NULL,"
            " current_model_id INTEGER REFERENCES models (id) ON DELETE SET NULL,"
            " created_at TEXT NOT NULL, updated_at TEXT NOT NULL) STRICT",
            "CREATE TABLE expressions ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " set_id INTEGER NOT NULL REFERENCES expression_sets (id) ON DELETE CASCADE,"
            " name TEXT NOT NULL,"
            " is_neutral INTEGER NOT NULL DEFAULT 0 CHECK (is_neutral IN (0, 1)),"
            " created_at TEXT NOT NULL) STRICT",
            # Names compare case-insensitively so "Wink" and "wink" cannot both be labels.
            "CREATE UNIQUE INDEX expressions_set_name ON expressions (set_id, name COLLATE NOCASE)",
            "CREATE UNIQUE INDEX expressions_one_neutral ON expressions (set_id) WHERE is_neutral = 1",
            "CREATE TABLE recordings ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " expression_id INTEGER NOT NULL REFERENCES expressions (id) ON DELETE CASCADE,"
            " file TEXT NOT NULL UNIQUE,"  # relative to data_dir
            " frame_count INTEGER NOT NULL,"
            " has_landmarks INTEGER NOT NULL, has_crops INTEGER NOT NULL,"
            " duration_ms REAL NOT NULL,"
            " sha256 TEXT NOT NULL,"  # of the canonical content, not the file bytes
            " size_bytes INTEGER NOT NULL,"
            " created_at TEXT NOT NULL, updated_at TEXT NOT NULL) STRICT",
            "CREATE INDEX recordings_expression ON recordings (expression_id)",
            "CREATE TABLE models ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " set_id INTEGER NOT NULL REFERENCES expression_sets (id) ON DELETE CASCADE,"
            " version INTEGER NOT NULL,"
            " file TEXT NOT NULL UNIQUE, meta_file TEXT NOT NULL UNIQUE,"
            " labels TEXT NOT NULL,"  # JSON list, neutral first
            " feature_schema TEXT NOT NULL, feature_schema_version INTEGER NOT NULL,"
            " training_data_hash TEXT NOT NULL, code_version TEXT NOT NULL,"
            " sha256 TEXT NOT NULL, size_bytes INTEGER NOT NULL,"
            " job_id INTEGER REFERENCES training_jobs (id) ON DELETE SET NULL,"
            " created_at TEXT NOT NULL,"
            " UNIQUE (set_id, version)) STRICT",
            "CREATE TABLE training_jobs ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " set_id INTEGER NOT NULL REFERENCES expression_sets (id) ON DELETE CASCADE,"
            " status TEXT NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed')),"
            " progress REAL NOT NULL DEFAULT 0,"
            " stage TEXT NOT NULL,"
            " error TEXT,"
            " training_data_hash TEXT NOT NULL,"
            " config TEXT NOT NULL,"  # JSON: the inputs the worker was given
            " worker_pid INTEGER,"
            " model_id INTEGER REFERENCES models (id) ON DELETE SET NULL,"
            " created_at TEXT NOT NULL, started_at TEXT, finished_at TEXT) STRICT",
            "CREATE INDEX training_jobs_set ON training_jobs (set_id)",
        ),
    ),
    Migration(
        3,
        "takes: recorded performances (rows here, header + frames under data_dir/takes/<id>/)",
        (
            "CREATE TABLE takes ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " name TEXT NOT NULL,"
            " status TEXT NOT NULL CHECK (status IN ('recording', 'ready', 'recovered')),"
            " source_kind TEXT NOT NULL,"
            " character_kind TEXT NOT NULL, character_id TEXT NOT NULL,"
            " frame_count INTEGER NOT NULL DEFAULT 0,"
            " last_t_ms REAL,"
            # Committed length of frames.ndjson: bytes past it are an unacknowledged (torn) write.
            " frames_bytes INTEGER NOT NULL DEFAULT 0,"
            " duration_ms REAL NOT NULL DEFAULT 0,"
            " fps REAL NOT NULL DEFAULT 0,"
            " track_origin TEXT,"
            " video_mime TEXT, video_bytes INTEGER,"
            " created_at TEXT NOT NULL, updated_at TEXT NOT NULL) STRICT",
        ),
    ),
    Migration(
        4,
        "face data: performers, capture sessions",
        (
            # A performer's consent is stored with the exact words they agreed to (server/face_data.py).
            "CREATE TABLE face_performers ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " name TEXT NOT NULL,"
            " consent_text TEXT NOT NULL,"
            " consent_at TEXT NOT NULL) STRICT",
            # One capture session = one identity of the face-model dataset.
            "CREATE TABLE face_sessions ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " performer_id INTEGER NOT NULL REFERENCES face_performers (id) ON DELETE CASCADE,"
            " created_at TEXT NOT NULL) STRICT",
            "CREATE INDEX face_sessions_performer ON face_sessions (performer_id)",
            # One row per upload: a file of float32 frames under face_data/<session id>/.
            "CREATE TABLE face_chunks ("
            " id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " session_id INTEGER NOT NULL REFERENCES face_sessions (id) ON DELETE CASCADE,"
            " expression TEXT NOT NULL,"
            " file TEXT NOT NULL UNIQUE,"  # relative to data_dir
            " frame_count INTEGER NOT NULL,"
            " sha256 TEXT NOT NULL,"
            " created_at TEXT NOT NULL) STRICT",
            "CREATE INDEX face_chunks_session ON face_chunks (session_id, expression)",
        ),
    ),
)

SCHEMA_VERSION = MIGRATIONS[-1].version


def now_iso() -> str:
    """UTC time as stored in the database (millisecond ISO 8601 with Z)."""
    return datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


def connect(db_path: Path) -> sqlite3.Connection:
    """Open a connection in autocommit mode with the pragmas every connection needs.

    ``isolation_level=None`` stops the sqlite3 module from opening transactions implicitly, so the
    only transactions are the explicit ones from :func:`transaction`. ``check_same_thread=False``
    because FastAPI may run a dependency and its endpoint on different threadpool threads; each
    connection still belongs to a single request.
    """
    conn = sqlite3.connect(db_path, isolation_level=None, check_same_thread=False, timeout=BUSY_TIMEOUT_MS / 1000)
    conn.row_factory = sqlite3.Row
    conn.execute("PRAGMA foreign_keys = ON")
    conn.execute("PRAGMA synchronous = FULL")
    conn.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
    # Sorts and temporary indexes stay in memory, so reads keep working on a full disk (server/disk.py).
    conn.execute("PRAGMA temp_store = MEMORY")
    return conn


@contextmanager
def transaction(conn: sqlite3.Connection) -> Iterator[sqlite3.Connection]:
    """Run a block of writes atomically: committed if it returns, rolled back if it raises.

    IMMEDIATE takes the write lock up front, so a read-then-write inside the block cannot be
    invalidated by another writer between the two.
    """
    conn.execute("BEGIN IMMEDIATE")
    try:
        yield conn
    except BaseException:
        # SQLite rolls back by itself after some errors (e.g. disk full); a second ROLLBACK would
        # then raise and hide the original error.
        if conn.in_transaction:
            conn.execute("ROLLBACK")
        raise
    conn.execute("COMMIT")


def schema_version(conn: sqlite3.Connection) -> int:
    """The schema version stored in the database file (0 for a new, empty database)."""
    return conn.execute("PRAGMA user_version").fetchone()[0]


def migrate(db_path: Path, migrations: Sequence[Migration] = MIGRATIONS) -> int:
    """Create the database if needed and apply pending migrations; return the schema version.

    All pending migrations run in one transaction together with their ``PRAGMA user_version``
    updates, so a crash or a failing statement leaves the previous schema intact. Safe to call on
    every start and from several processes at once: the version is re-read under the write lock.
    """
    latest = migrations[-1].version if migrations else 0
    try:
        db_path.parent.mkdir(parents=True, exist_ok=True)
        with closing(connect(db_path)) as conn:
            # WAL is a property of the file and cannot change inside a transaction, so set it first.
            conn.execute("PRAGMA journal_mode = WAL")
            with transaction(conn):
                current = schema_version(conn)
                if current > latest:
                    raise DatabaseError(
                        f"database {db_path} has schema version {current}, but this Mimic only knows up to "
                        f"{latest}; update Mimic, or point --data-dir at another folder"
                    )
                for migration in migrations:
                    if migration.version <= current:
                        continue
                    for statement in migration.statements:
                        conn.execute(statement)
                    conn.execute(
                        "INSERT INTO schema_migrations (version, description, applied_at)"
                        " VALUES (?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))",
                        (migration.version, migration.description),
                    )
                    # PRAGMA takes no parameters; the version is an int from our own list.
                    conn.execute(f"PRAGMA user_version = {int(migration.version)}")
                return schema_version(conn)
    except sqlite3.DatabaseError as exc:
        raise DatabaseError(f"cannot open or migrate database {db_path}: {exc}") from exc
    except OSError as exc:
        raise DatabaseError(f"cannot create database folder {db_path.parent}: {exc}") from exc


def get_db(request: Request) -> Iterator[sqlite3.Connection]:
    """FastAPI dependency: a fresh connection for this request, closed when the response is done."""
    db_path: Path = request.state.db_path  # set by the app's lifespan
    conn = connect(db_path)
    try:
        yield conn
    finally:
        conn.close()


Db = Annotated[sqlite3.Connection, Depends(get_db)]
"""Endpoint parameter type for a per-request database connection: ``def handler(db: Db)``."""
