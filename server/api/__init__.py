"""The JSON API, mounted at /api as its own FastAPI app so unknown paths under it stay JSON.

Add a feature by writing ``server/api/<feature>.py`` with an ``APIRouter`` and including it in
:func:`create_api`.
"""

from __future__ import annotations

from fastapi import FastAPI
from starlette.requests import Request
from starlette.responses import JSONResponse
from starlette.types import Receive, Scope, Send

from server import __version__
from server.api import health


async def _no_such_endpoint(scope: Scope, receive: Receive, send: Send) -> None:
    # Replaces the router's default "Not Found" so the client learns which path was wrong.
    path = Request(scope).url.path
    await JSONResponse({"detail": f"No API endpoint at {path}"}, status_code=404)(scope, receive, send)


def create_api() -> FastAPI:
    """Build the /api sub-application with every router included."""
    # Swagger UI and ReDoc load scripts from a CDN, which the CSP (rightly) blocks; the schema stays.
    api = FastAPI(title="Mimic API", version=__version__, docs_url=None, redoc_url=None, openapi_url="/openapi.json")
    api.include_router(health.router)
    api.router.default = _no_such_endpoint
    return api
