"""GET /api/health: is the server up, and can it do its job."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Literal

from fastapi import APIRouter, Response
from server import __version__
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
    """Report version, schema version, and whether data can be saved; 503 when it cannot."""
    writable = _can_write(settings.data_dir)
    if not writable:
        response.status_code = 503
    return Health(
        status="ok" if writable else "degraded",
        version=__version__,
        schema_version=schema_version(db),
        data_dir_writable=writable,
        web_built=(settings.web_dist / "index.html").is_file(),
    )
