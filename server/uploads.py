"""Taking a large request body (an import file) off the wire into a temporary file, not into memory.

:func:`spool_body` streams ``request.stream()`` into a ``SpooledTemporaryFile`` in the data folder's
``tmp/`` (server/storage.py): the first megabyte stays in memory, the rest goes to an unnamed file on
the data folder's disk, gone when it is closed (or the process ends). The body's size limit is the
one BodyLimitMiddleware (server/api/errors.py) already enforces as the body arrives: an oversized
import is cut off at the limit with 413. Free space is checked before (the declared length counted
``factor`` times: the spooled file plus what the import stores) and while it arrives; running out
of space is 507 with nothing stored.
"""

from __future__ import annotations

import tempfile
from typing import IO

from fastapi import Request

from common.data_folder import TMP_PREFIX
from server import disk
from server.settings import Settings
from server.storage import tmp_folder

SPOOL_MEMORY_BYTES = 1024**2  # smaller bodies never touch the disk
CHECK_EVERY_BYTES = 16 * 1024**2  # how often free space is asked again while a body arrives
# An import needs room for the file itself while it is read, plus what it stores (about as much).
IMPORT_SPACE_FACTOR = 2


def declared_length(request: Request) -> int | None:
    """The body's Content-Length, when the client sent one."""
    value = request.headers.get("content-length", "")
    return int(value) if value.isdigit() else None


async def spool_body(request: Request, settings: Settings, factor: int = IMPORT_SPACE_FACTOR) -> tuple[IO[bytes], int]:
    """The request body in a temporary file (at its start) and its length; the caller closes the file."""
    declared = declared_length(request)
    margin = settings.min_free_disk_bytes
    disk.check_space(settings.data_dir, margin, factor * (declared or 0))
    spool = tempfile.SpooledTemporaryFile(max_size=SPOOL_MEMORY_BYTES, dir=tmp_folder(settings.data_dir), prefix=TMP_PREFIX)
    size = checked = 0
    try:
        async for chunk in request.stream():
            spool.write(chunk)
            size += len(chunk)
            if declared is None and size - checked >= CHECK_EVERY_BYTES:
                # Unknown length: what has arrived is counted (twice, as above) against what is left.
                disk.check_space(settings.data_dir, margin, (factor - 1) * size)
                checked = size
        spool.flush()
        spool.seek(0)
    except BaseException as exc:
        spool.close()
        if disk.is_disk_full(exc):
            raise disk.DiskFull(disk.free_bytes(settings.data_dir)) from None
        raise
    return spool, size
