"""The data folder's disk running full: refused up front as 507, never a bare 500, and fine again once space returns.

Three parts, all asking the operating system afresh on every request (nothing is cached, so freeing
space needs no restart):

* :func:`free_bytes` — the one place that asks how much space is left (tests replace it).
* :class:`DiskSpaceMiddleware` — before a write request (POST, PUT, PATCH) reaches an endpoint, the disk
  must keep ``min_free_disk_bytes`` (MIMIC_MIN_FREE_DISK_BYTES) free *after* the body is stored
  (its Content-Length, when sent, is counted); otherwise 507. DELETE is never refused up front: it is
  how a user frees space. Whatever still runs out of space (``OSError`` ENOSPC / EDQUOT, SQLite's
  "database or disk is full") becomes the same 507; every write path stores nothing half-way (files
  are written to a temporary name and renamed, rows are committed after their files, see
  server/storage.py), so a refused write leaves what was stored as it was.
* :func:`keep_wal_index` — a connection held open for the server's lifetime. SQLite deletes its WAL
  index (``-shm``) when the last connection closes, and a new connection must write it again: at 0
  bytes free that fails with "disk I/O error" and every read would be a 500. With the index kept,
  reads work on a full disk; ``PRAGMA temp_store = MEMORY`` (server/db.py) keeps sorting off the disk.
"""

from __future__ import annotations

import errno
import shutil
import sqlite3
from pathlib import Path

from fastapi import HTTPException
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

DISK_FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})
WRITE_METHODS = frozenset({"POST", "PUT", "PATCH"})
STATUS = 507  # Insufficient Storage
NAMED_NEED_BYTES = 64 * 1024  # a refusal names what a write needs when it is this large (an upload, an import)


def free_bytes(path: Path) -> int | None:
    """Bytes still free for this process on the disk holding ``path``; None when the OS cannot tell."""
    try:
        return shutil.disk_usage(path).free
    except OSError:
        return None


def disk_full_message(free: int | None, needed: int = 0, margin: int = 0) -> str:
    """What a 507 says: how much is free (and what the refused write needed), and what to do."""
    said = "an unknown number of" if free is None else str(free)
    if needed >= NAMED_NEED_BYTES:
        need = f", and this needs {needed} bytes plus a {margin}-byte margin"
    elif margin:
        need = f" (the server keeps at least {margin} free: min_free_disk_bytes)"
    else:
        need = ""
    return f"the data folder's disk is full: {said} bytes free{need}; free space and retry"


class DiskFull(HTTPException):
    """507 naming the free bytes; FastAPI renders it like every other error (``{"detail": ...}``)."""

    def __init__(self, free: int | None, needed: int = 0, margin: int = 0) -> None:
        super().__init__(status_code=STATUS, detail=disk_full_message(free, needed, margin))


def check_space(data_dir: Path, margin: int, needed: int = 0) -> None:
    """Raise :class:`DiskFull` unless writing ``needed`` bytes leaves ``margin`` free on the data folder's disk."""
    free = free_bytes(data_dir)
    if free is not None and free < margin + needed:
        raise DiskFull(free, needed, margin)


#: A write that waited the whole busy timeout (server/db.py BUSY_TIMEOUT_MS) for the write lock.
BUSY_STATUS = 503
BUSY_RETRY_S = 2


def is_database_busy(exc: BaseException | None) -> bool:
    """True for SQLite's "database is locked": another write held the lock past the busy timeout."""
    return isinstance(exc, sqlite3.OperationalError) and (getattr(exc, "sqlite_errorcode", 0) or 0) & 0xFF == sqlite3.SQLITE_BUSY


def is_disk_full(exc: BaseException | None) -> bool:
    """True for an error that means the disk (or the user's quota) is full, also when it caused another error."""
    if isinstance(exc, BaseExceptionGroup):
        return any(is_disk_full(e) for e in exc.exceptions)
    seen = 0
    while exc is not None and seen < 8:
        if isinstance(exc, OSError) and exc.errno in DISK_FULL_ERRNOS:
            return True
        if isinstance(exc, sqlite3.Error) and (getattr(exc, "sqlite_errorcode", 0) or 0) & 0xFF == sqlite3.SQLITE_FULL:
            return True
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return False


def keep_wal_index(db_path: Path) -> sqlite3.Connection | None:
    """Open a connection that keeps the database's WAL index in place while it is open (see above); close it at shutdown."""
    try:
        conn = sqlite3.connect(db_path, isolation_level=None, check_same_thread=False)
        # Maps the -shm file; read to the end, so no read transaction stays open to hold checkpoints back.
        cursor = conn.execute("SELECT count(*) FROM sqlite_master")
        cursor.fetchall()
        cursor.close()
        return conn
    except sqlite3.Error:
        return None


class DiskSpaceMiddleware:
    """Refuse writes that would fill the data folder's disk, and turn running out of space into 507 (see module doc)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        settings = scope["state"]["settings"]
        if scope["method"] in WRITE_METHODS:
            declared = dict(scope["headers"]).get(b"content-length")
            needed = int(declared) if declared is not None and declared.isdigit() else 0
            try:
                check_space(settings.data_dir, settings.min_free_disk_bytes, needed)
            except DiskFull as full:
                await JSONResponse({"detail": full.detail}, status_code=STATUS)(scope, receive, send)
                return

        started = False

        async def tracking_send(message: Message) -> None:
            nonlocal started
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, receive, tracking_send)
        except Exception as exc:
            if started:
                raise
            if is_database_busy(exc):
                # Many writes at once on a slow disk (each append fsyncs under the lock): nothing was
                # written, so the client may simply send it again.
                detail = "the database is busy with other writes (waited 5 s for it); nothing was changed, retry in a moment"
                await JSONResponse({"detail": detail}, status_code=BUSY_STATUS, headers={"Retry-After": str(BUSY_RETRY_S)})(scope, receive, send)
                return
            if not is_disk_full(exc):
                raise
            detail = disk_full_message(free_bytes(settings.data_dir))
            await JSONResponse({"detail": detail}, status_code=STATUS)(scope, receive, send)
