"""The JSON API, mounted at /api as its own FastAPI app so unknown paths under it stay JSON.

Add a feature by writing ``server/api/<feature>.py`` with an ``APIRouter`` and including it in
:func:`create_api`.
"""

from __future__ import annotations

from fastapi import Depends, FastAPI
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.requests import Request
from starlette.responses import JSONResponse
from starlette.types import Receive, Scope, Send

from server import __version__
from server.api import expressions, health, training
from server.api import face_data
from server.api import canonical_models
from server.api import takes
from server.api import characters
from server.api.content_type import require_declared_content_type
from server.disk import DiskSpaceMiddleware
from server.api.errors import BodyLimitMiddleware, http_error_handler, validation_error_handler


async def _no_such_endpoint(scope: Scope, receive: Receive, send: Send) -> None:
    # Replaces the router's default "Not Found" so the client learns which path was wrong.
    path = Request(scope).url.path
    await JSONResponse({"detail": f"No API endpoint at {path}"}, status_code=404)(scope, receive, send)


def create_api() -> FastAPI:
    """Build the /api sub-application with every router included."""
    # Swagger UI and ReDoc load scripts from a CDN, which the CSP (rightly) blocks; the schema stays.
    # One schema per model for requests and responses alike, so generated client types stay simple.
    api = FastAPI(
        title="Mimic API",
        version=__version__,
        docs_url=None,
        redoc_url=None,
        openapi_url="/openapi.json",
        separate_input_output_schemas=False,
        dependencies=[Depends(require_declared_content_type)],
    )
    api.include_router(health.router)
    api.include_router(expressions.router)
    api.include_router(training.router)
    api.include_router(face_data.router)
    api.include_router(canonical_models.router)
    api.include_router(takes.router)
    api.include_router(characters.router)
    api.add_exception_handler(RequestValidationError, validation_error_handler)
    api.add_exception_handler(StarletteHTTPException, http_error_handler)
    # Outermost last: the body limit (413) runs before the free-space check (507).
    api.add_middleware(DiskSpaceMiddleware)
    api.add_middleware(BodyLimitMiddleware)
    api.router.default = _no_such_endpoint
    return api
