"""Database creation, migrations and atomic writes."""

from __future__ import annotations

import sqlite3
from contextlib import closing

import pytest

from server import db


def test_first_migrate_creates_database_at_latest_schema(tmp_path):
    path = tmp_path / "new" / "mimic.sqlite3"
    assert db.migrate(path) == db.SCHEMA_VERSION
    with closing(db.connect(path)) as conn:
        assert db.schema_version(conn) == db.SCHEMA_VERSION
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        history = conn.execute("SELECT version FROM schema_migrations ORDER BY version").fetchall()
        assert [row["version"] for row in history] == [m.version for m in db.MIGRATIONS]
        assert conn.execute("SELECT value FROM meta WHERE key = 'created_at'").fetchone() is not None


def test_second_migrate_keeps_data_and_applies_nothing(tmp_path):
    path = tmp_path / "mimic.sqlite3"
    db.migrate(path)
    with closing(db.connect(path)) as conn, db.transaction(conn):
        conn.execute("INSERT INTO meta (key, value) VALUES ('kept', 'yes')")
    assert db.migrate(path) == db.SCHEMA_VERSION
    with closing(db.connect(path)) as conn:
        assert conn.execute("SELECT value FROM meta WHERE key = 'kept'").fetchone()[0] == "yes"
        assert conn.execute("SELECT count(*) FROM schema_migrations").fetchone()[0] == len(db.MIGRATIONS)


def test_migration_versions_are_contiguous_from_one():
    assert [m.version for m in db.MIGRATIONS] == list(range(1, len(db.MIGRATIONS) + 1))


def test_failing_migration_leaves_previous_schema_intact(tmp_path):
    path = tmp_path / "mimic.sqlite3"
    db.migrate(path)
    # One past the latest real migration, so the test keeps working as migrations are appended.
    broken = db.Migration(db.SCHEMA_VERSION + 1, "half-applied on purpose", ("CREATE TABLE added (x INTEGER)", "NOT SQL"))
    with pytest.raises(db.DatabaseError, match="cannot open or migrate"):
        db.migrate(path, (*db.MIGRATIONS, broken))
    with closing(db.connect(path)) as conn:
        assert db.schema_version(conn) == db.SCHEMA_VERSION
        tables = {row[0] for row in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        assert "added" not in tables  # the first statement was rolled back with the failing one


def test_database_from_a_newer_mimic_is_refused(tmp_path):
    path = tmp_path / "mimic.sqlite3"
    db.migrate(path)
    with closing(sqlite3.connect(path)) as conn:
        conn.execute("PRAGMA user_version = 99")
    with pytest.raises(db.DatabaseError, match="schema version 99.*only knows up to"):
        db.migrate(path)


def test_file_that_is_not_a_database_is_reported(tmp_path):
    path = tmp_path / "mimic.sqlite3"
    path.write_bytes(b"definitely not sqlite" * 100)
    with pytest.raises(db.DatabaseError, match=str(path)):
        db.migrate(path)


def test_transaction_rolls_back_on_error(tmp_path):
    path = tmp_path / "mimic.sqlite3"
    db.migrate(path)
    with closing(db.connect(path)) as conn:
        with pytest.raises(RuntimeError), db.transaction(conn):
            conn.execute("INSERT INTO meta (key, value) VALUES ('lost', 'x')")
            raise RuntimeError("crash before commit")
        assert conn.execute("SELECT count(*) FROM meta WHERE key = 'lost'").fetchone()[0] == 0
        assert not conn.in_transaction
