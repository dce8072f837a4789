"""GET /api/health: is the server up, and can it do its job."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Literal

from fastapi import APIRouter, Response
from pydantic import Field
from server import __version__, disk
from server.api.common import Wire
from server.api.deps import AppSettings, Db
from server.db import schema_version

router = APIRouter(tags=["health"])


class Health(Wire):
    """Health report; field names are camelCase on the wire."""

    status: Literal["ok", "degraded"]
    version: str
    schema_version: int
    data_dir_writable: bool
    data_dir_free_bytes: int | None = Field(
        description="Free bytes on the data folder's disk (null when the OS cannot tell); below "
        "min_free_disk_bytes writes get 507 and this report is 503, degraded."
    )
    web_built: bool


def _can_write(folder: Path) -> bool:
    # Actually write a file: os.access ignores read-only mounts and is always true for root.
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".health-"):
            return True
    except OSError:
        return False


@router.get("/health", response_model=Health, operation_id="getHealth")
def health(db: Db, settings: AppSettings, response: Response) -> Health:
    """Report version, schema version, whether data can be saved and the disk's free space; 503 when
    data cannot be saved or the disk is below its free-space margin."""
    writable = _can_write(settings.data_dir)
    free = disk.free_bytes(settings.data_dir)
    ok = writable and (free is None or free >= settings.min_free_disk_bytes)
    if not ok:
        response.status_code = 503
    return Health(
        status="ok" if ok else "degraded",
        version=__version__,
        schema_version=schema_version(db),
        data_dir_writable=writable,
        data_dir_free_bytes=free,
        web_built=(settings.web_dist / "index.html").is_file(),
    )
