"""A full data-folder disk (server/disk.py): writes refused with 507 naming the free bytes, running
out of space mid-write a 507 with nothing stored, reads and deletes still working, /api/health
saying so — and everything working again once space is back, without a restart.

The disk is simulated: ``server.disk.free_bytes`` (the one place that asks the OS) is replaced, and
writes are made to fail with ENOSPC."""

from __future__ import annotations

import errno
import os
import re
import sqlite3

import numpy as np
import pytest

from server import disk
from server.app import create_app
from server.queries import sets as set_rows
from server.take_format import serialize_take, vector_take
from server.take_format.bench import long_take
from tests.server_kit import api_client, make_settings
from tests.test_server_expressions import create_set, fill_set, frames
from tests.test_server_takes import finish_body, start_take
from tests.test_server_takes import frames as take_frames

JSON = {"content-type": "application/json"}
FULL = re.compile(r"^the data folder's disk is full: (\d+) bytes free.*; free space and retry$")
TAKE_TEXT = serialize_take(vector_take())


def free_space(monkeypatch, free: int) -> None:
    monkeypatch.setattr(disk, "free_bytes", lambda path: free)


def assert_disk_full(res, free: int) -> None:
    assert res.status_code == 507, res.text
    match = FULL.match(res.json()["detail"])
    assert match, res.json()["detail"]
    assert int(match.group(1)) == free


def files(settings) -> dict[str, bytes]:
    """Every file in the data folder but the database's (which a read may touch)."""
    base = settings.data_dir
    return {
        str(p.relative_to(base)): p.read_bytes()
        for p in sorted(base.rglob("*"))
        if p.is_file() and not p.name.startswith("mimic.sqlite3")
    }


def state(client) -> dict:
    """What the API shows is stored."""
    sets = client.get("/api/sets").json()
    takes = client.get("/api/takes").json()
    return {
        "sets": [client.get(f"/api/sets/{s['id']}").json() for s in sets],
        "recordings": [client.get(f"/api/expressions/{e['id']}/recordings").json() for s in sets for e in client.get(f"/api/sets/{s['id']}").json()["expressions"]],
        "takes": takes,
        "take bodies": [client.get(f"/api/takes/{t['id']}").content for t in takes],
    }  # fmt: skip


@pytest.fixture
def stocked(client):
    """A set with recordings, a finished take and a take still recording."""
    s = fill_set(client, create_set(client, expressions=["wink"]), n=12)
    done = start_take(client)
    client.post(f"/api/takes/{done['id']}/frames", json={"frames": take_frames(0, 30)})
    client.post(f"/api/takes/{done['id']}/finish", json=finish_body(30))
    recording = start_take(client, name="still recording")
    client.post(f"/api/takes/{recording['id']}/frames", json={"frames": take_frames(0, 30)})
    return {"set": s, "take": done, "recording": recording}


# Requests that write files (the rest of _writes only change rows).
FILE_WRITES = ("upload a recording", "append frames", "import a take", "import a set", "keep a video")


def _writes(client, stocked, only: tuple[str, ...] | None = None) -> dict:
    """One request of every kind that stores something (or only the ones named)."""
    s, take, live = stocked["set"], stocked["take"], stocked["recording"]
    wink = s["expressions"][1]
    exported = client.get(f"/api/sets/{s['id']}/export").content
    requests = {
        "create a set": lambda: client.post("/api/sets", json={"name": "new"}),
        "upload a recording": lambda: client.post(f"/api/expressions/{wink['id']}/recordings", json=frames(12, np.zeros(103), np.random.default_rng(0))),
        "append frames": lambda: client.post(f"/api/takes/{live['id']}/frames", json={"frames": take_frames(30, 30)}),
        "rename a set": lambda: client.patch(f"/api/sets/{s['id']}", json={"name": "renamed"}),
        "rename a take": lambda: client.patch(f"/api/takes/{take['id']}", json={"name": "renamed"}),
        "import a take": lambda: client.post("/api/takes/import", content=TAKE_TEXT.encode(), headers=JSON),
        "import a set": lambda: client.post("/api/sets/import", content=exported, headers=JSON),
        "keep a video": lambda: client.put(f"/api/takes/{take['id']}/video", content=b"\x1aE\xdf\xa3webm", headers={"content-type": "video/webm"}),
    }  # fmt: skip
    return {what: send() for what, send in requests.items() if only is None or what in only}


def test_a_nearly_full_disk_refuses_every_write_with_507_and_keeps_what_is_stored(client, settings, stocked, monkeypatch):
    before, stored = state(client), files(settings)
    free_space(monkeypatch, 150_000)
    for what, res in _writes(client, stocked).items():
        assert res.status_code == 507, what
        assert_disk_full(res, 150_000)
    assert state(client) == before and files(settings) == stored

    # Reads still work, and the health check says why writes fail.
    assert client.get(f"/api/takes/{stocked['take']['id']}/export.json").status_code == 200
    health = client.get("/api/health")
    assert health.status_code == 503
    assert health.json()["status"] == "degraded" and health.json()["dataDirFreeBytes"] == 150_000


def test_deleting_is_never_refused_for_lack_of_space(client, stocked, monkeypatch):
    free_space(monkeypatch, 0)
    assert client.delete(f"/api/takes/{stocked['take']['id']}").status_code == 204
    assert client.delete(f"/api/sets/{stocked['set']['id']}").status_code == 204
    assert client.get("/api/sets").json() == [] and [t["id"] for t in client.get("/api/takes").json()] == [stocked["recording"]["id"]]


def test_once_space_is_back_everything_works_without_a_restart(client, stocked, monkeypatch):
    free_space(monkeypatch, 0)
    assert client.post("/api/sets", json={"name": "new"}).status_code == 507
    monkeypatch.undo()
    for what, res in _writes(client, stocked).items():
        assert res.status_code < 300, (what, res.text)
    health = client.get("/api/health")
    assert health.status_code == 200 and health.json()["status"] == "ok" and health.json()["dataDirFreeBytes"] > 0


def test_running_out_of_space_while_writing_is_507_and_nothing_is_half_stored(client, settings, stocked, monkeypatch):
    before = state(client)
    free_space(monkeypatch, 10**9)  # the check before the write passes; the write itself fails

    def disk_full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", disk_full)
    for what, res in _writes(client, stocked, FILE_WRITES).items():
        assert res.status_code == 507, what
        assert_disk_full(res, 10**9)
    monkeypatch.undo()
    assert state(client) == before
    assert not list(settings.data_dir.rglob(".tmp-*")) and not list((settings.data_dir / "tmp").iterdir())
    # The same requests go through once writing works again.
    for what, res in _writes(client, stocked, FILE_WRITES).items():
        assert res.status_code < 300, (what, res.text)


def test_the_database_running_full_is_507_and_the_rename_is_not_stored(client, stocked, monkeypatch):
    def full(*args, **kwargs):
        exc = sqlite3.OperationalError("database or disk is full")
        exc.sqlite_errorcode = sqlite3.SQLITE_FULL
        raise exc

    free_space(monkeypatch, 20 * 1024**2)
    monkeypatch.setattr(set_rows, "rename", full)
    res = client.patch(f"/api/sets/{stocked['set']['id']}", json={"name": "renamed"})
    assert_disk_full(res, 20 * 1024**2)
    assert client.get(f"/api/sets/{stocked['set']['id']}").json()["name"] == stocked["set"]["name"]


def test_an_import_larger_than_the_space_left_is_refused_before_it_is_read(tmp_path, monkeypatch):
    settings = make_settings(tmp_path, min_free_disk_bytes=1_000_000)
    big = serialize_take(long_take(40)).encode()  # ~430 KB: spooled and stored, about twice that
    assert 250_000 < len(big) < 500_000
    with api_client(create_app(settings)) as c:
        free_space(monkeypatch, 1_500_000)
        res = c.post("/api/takes/import", content=big, headers=JSON)
        assert_disk_full(res, 1_500_000)
        assert f"this needs {2 * len(big)} bytes plus a 1000000-byte margin" in res.json()["detail"]
        assert c.get("/api/takes").json() == []
        small = c.post("/api/takes/import", content=TAKE_TEXT.encode(), headers=JSON)  # ~50 KB fits
        assert small.status_code == 201, small.text
        assert c.get("/api/health").json()["status"] == "ok"


def test_a_write_that_waits_out_the_busy_timeout_is_a_503_to_retry_and_changes_nothing(settings, monkeypatch):
    import sqlite3

    from server import db as dbm
    from server.app import create_app
    from tests.server_kit import api_client

    monkeypatch.setattr(dbm, "BUSY_TIMEOUT_MS", 100)
    with api_client(create_app(settings)) as client:
        before = client.get("/api/sets").json()
        # Another writer holds the lock (a worker process, a long append on a slow disk).
        other = sqlite3.connect(settings.db_path, isolation_level=None)
        other.execute("BEGIN IMMEDIATE")
        try:
            res = client.post("/api/sets", json={"name": "while busy"})
        finally:
            other.execute("ROLLBACK")
            other.close()
        assert res.status_code == 503 and res.headers["retry-after"] == "2"
        assert "busy" in res.json()["detail"] and "retry" in res.json()["detail"]
        assert client.get("/api/sets").json() == before
        assert client.post("/api/sets", json={"name": "while busy"}).status_code == 201
