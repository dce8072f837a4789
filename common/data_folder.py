"""The server's data folder as every program sees it: the database's file name, and how a file in it is written.

A file is written next to its final name as ``.tmp-*``, fsynced, renamed into place and the folder
fsynced, so a reader sees the old file or the new one, never half of one. Files are named at random
(:func:`new_file_name`), so writing one never collides with a file a committed row names.
"""

from __future__ import annotations

import json
import os
import tempfile
import uuid
from pathlib import Path
from typing import Any

DATABASE_FILENAME = "mimic.sqlite3"
TMP_PREFIX = ".tmp-"


def fsync_dir(folder: Path) -> None:
    """Make a rename or a new file in ``folder`` durable; not possible (nor needed) on every platform."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that a crash leaves either the old content or the new, whole."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=TMP_PREFIX)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)


def new_file_name(folder: str, suffix: str) -> str:
    """A fresh relative path; random so that writing it never collides with a committed file."""
    return f"{folder}/{uuid.uuid4().hex}{suffix}"


def dumps(data: Any) -> bytes:
    """Compact JSON without NaN (a model or sidecar must stay readable by browsers' JSON.parse)."""
    return json.dumps(data, separators=(",", ":"), allow_nan=False).encode()
