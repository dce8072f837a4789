"""The application factory: ``create_app(settings)`` wires storage, API, web app and middleware.

The training function is the one thing given by code rather than settings: the default trains the
real recogniser; tests pass their own (slow, failing, never-ending) to exercise the job runner.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager, closing

from fastapi import FastAPI
from starlette.middleware.gzip import DEFAULT_EXCLUDED_CONTENT_TYPES, GZipMiddleware

from server import __version__, db
from server import takes as take_store
from server.access import Access, AccessMiddleware
from server.api import create_api
from server.headers import SecurityHeadersMiddleware
from server.logs import RequestLogMiddleware, log_event
from server.face_data import sweep_face_data
from server.settings import Settings
from server.storage import sweep_leftovers
from server.training import DEFAULT_TRAINING_FUNCTION, JobRunner, TrainingFunction
from server.web import WebApp

log = logging.getLogger("mimic.server")

GZIP_MINIMUM_BYTES = 1024  # below this the gzip header and CPU cost outweigh the saving
GZIP_LEVEL = 6  # measured: level 9 costs ~2x the CPU for <1% smaller JS
# Measured on the 11 MB MediaPipe WASM: gzip takes ~0.55 s per request for a 3.4x saving, far more
# than sending it raw over loopback costs; the .task bundle is already a zip (0.89 ratio).
GZIP_EXCLUDED_TYPES = (*DEFAULT_EXCLUDED_CONTENT_TYPES, "application/wasm", "application/octet-stream")


async def _recover_recordings(settings: Settings) -> None:
    """Close interrupted recordings as "recovered" in the background, so no GET changes data.

    A recording is interrupted once RECORDING_STALE_S pass without an append (the tab closed, the
    browser crashed); checking every RECOVERY_POLL_S costs one indexed query when none is open.
    """

    def once() -> None:
        with closing(db.connect(settings.db_path)) as conn:
            take_store.recover_stale(conn, settings.data_dir)

    while True:
        try:
            await asyncio.to_thread(once)
        except Exception as exc:  # a full disk, a locked database: tried again next time
            log_event(log, "recovering interrupted recordings failed", logging.WARNING, error=str(exc))
        await asyncio.sleep(take_store.RECOVERY_POLL_S)


def create_app(settings: Settings, training_function: TrainingFunction = DEFAULT_TRAINING_FUNCTION) -> FastAPI:
    """Build the ASGI app for ``settings``; the database is created or migrated when it starts.

    Each call is one launch: ``app.state.access`` holds its session secret (and, in remote mode, the
    access token to print), see server/access.py.

    ``training_function`` runs in each training job's worker process, so it must be a module-level
    function (the worker imports it by name).
    """

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[dict]:
        version = db.migrate(settings.db_path)
        with closing(db.connect(settings.db_path)) as conn:
            interrupted = JobRunner.fail_interrupted(conn)
            # Before the first request: takes the last run left half-created go now, stale ones close.
            take_store.recover_stale(conn, settings.data_dir, starting=True)
            swept = sweep_leftovers(settings.data_dir, conn)
            swept_face = sweep_face_data(settings.data_dir, conn)
        jobs = JobRunner(settings.data_dir, settings.db_path, training_function, settings.training_workers)
        log_event(
            log,
            "mimic started",
            version=__version__,
            schema_version=version,
            db_path=str(settings.db_path),
            web_built=(settings.web_dist / "index.html").is_file(),
            settings=settings.model_dump(mode="json"),
            interrupted_jobs=interrupted,
            swept_files=len(swept) + len(swept_face),
        )
        recovery = asyncio.create_task(_recover_recordings(settings))
        try:
            # Lifespan state is copied into every request's scope, the mounted /api app included.
            yield {"settings": settings, "db_path": settings.db_path, "jobs": jobs}
        finally:
            recovery.cancel()
            jobs.close()
        log_event(log, "mimic stopped")

    app = FastAPI(title="Mimic", version=__version__, lifespan=lifespan, docs_url=None, redoc_url=None, openapi_url=None)
    access = Access(settings)
    app.state.access = access
    app.mount("/api", create_api())
    app.mount("/", WebApp(settings.web_dist))
    # add_middleware wraps outermost last: the request log times everything (refusals included),
    # headers cover refusals and gzip output, and nothing refused reaches gzip or the app.
    app.add_middleware(GZipMiddleware, minimum_size=GZIP_MINIMUM_BYTES, compresslevel=GZIP_LEVEL,
                       exclude_content_types=GZIP_EXCLUDED_TYPES)
    app.add_middleware(AccessMiddleware, access=access)
    app.add_middleware(SecurityHeadersMiddleware)
    app.add_middleware(RequestLogMiddleware)
    return app
