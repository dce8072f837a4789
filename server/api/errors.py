"""Readable 4xx errors: request validation in one sentence, and request bodies capped by size.

Every error body is ``{"detail": str, "errors"?: [...]}`` (schemas.ErrorResponse), so a client
shows ``detail`` as is.
"""

from __future__ import annotations

from fastapi import HTTPException, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from server.api.common import ErrorResponse

# For an endpoint's ``responses``: every write can get this (server/disk.py), the imports name it.
DISK_FULL = {507: {"model": ErrorResponse, "description": "The data folder's disk is full; detail says how much is free."}}

MAX_LISTED_ERRORS = 5
IMPORT_PATH_SUFFIX = "/sets/import"
# Whole-file imports get the larger import limit (a long take is hundreds of megabytes).
LARGE_BODY_PATH_SUFFIXES = (IMPORT_PATH_SUFFIX, "/takes/import")


def _where(loc: tuple) -> str:
    parts = [str(p) for p in loc]
    if parts and parts[0] in ("body", "path", "query"):
        kind, parts = parts[0], parts[1:]
        if not parts:
            return "request body" if kind == "body" else kind
    out = ""
    for p in parts:
        out += f"[{p}]" if p.isdigit() else (f".{p}" if out else p)
    return out


def _sentence(error: dict) -> str:
    loc, kind = tuple(error.get("loc", ())), error.get("type", "")
    if loc == ("body",) and kind == "missing":
        return "request body is missing or empty"
    if kind == "json_invalid":
        reason = (error.get("ctx") or {}).get("error", "")
        return f"request body is not valid JSON ({reason})" if reason else "request body is not valid JSON"
    return f"{_where(loc)}: {error.get('msg', 'invalid')}"


async def validation_error_handler(request: Request, exc: RequestValidationError) -> JSONResponse:
    """422 whose ``detail`` names the first few bad fields; ``errors`` keeps loc/msg/type (no inputs,
    which can be megabytes of features)."""
    errors = list(exc.errors())
    sentences = [_sentence(e) for e in errors[:MAX_LISTED_ERRORS]]
    more = len(errors) - len(sentences)
    detail = "; ".join(sentences) + (f"; and {more} more" if more > 0 else "")
    if request.url.path.endswith(IMPORT_PATH_SUFFIX):
        detail = f"import file is not a valid Mimic expression-set export: {detail}"
    listed = [{"loc": list(e.get("loc", ())), "msg": e.get("msg", ""), "type": e.get("type", "")} for e in errors]
    return JSONResponse({"detail": detail, "errors": listed[:100]}, status_code=422)


# FastAPI's words when a JSON body cannot even be decoded (e.g. binary data, not UTF-8).
_UNPARSABLE_BODY = "There was an error parsing the body"


async def http_error_handler(request: Request, exc: StarletteHTTPException):
    """FastAPI's handler, except that an undecodable body is a 422 saying so, like invalid JSON."""
    if exc.status_code == 400 and exc.detail == _UNPARSABLE_BODY:
        # Python's JSON reader also ends here for an integer over 4300 digits (int parsing's limit).
        detail = "request body is not valid JSON (not UTF-8 text, or a number too long to read)"
        if request.url.path.endswith(IMPORT_PATH_SUFFIX):
            detail = f"import file is not a valid Mimic expression-set export: {detail}"
        return JSONResponse({"detail": detail}, status_code=422)
    return await http_exception_handler(request, exc)


class BodyTooLarge(HTTPException):
    """Raised from ``receive`` once a body passes its limit; FastAPI renders HTTPExceptions as is."""

    def __init__(self, limit: int, setting: str, seen: int | None = None) -> None:
        size = f"is {seen} bytes, more" if seen is not None else "is larger"
        super().__init__(
            status_code=413,
            detail=f"request body {size} than the limit of {limit} bytes ({setting}); send less data at once",
        )


class BodyLimitMiddleware:
    """Refuse bodies over ``max_upload_bytes`` (``max_import_bytes`` for an import) before reading them.

    A declared Content-Length over the limit is refused without reading a byte; a chunked body is
    counted as it arrives and cut off at the limit, so an oversized upload never sits in memory.

    Inside it (create_api adds it second, so a body too large is 413 before anything else) runs
    server.disk's DiskSpaceMiddleware: a write that would fill the data folder's disk, or that runs
    out of space, is 507.
    """

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] in ("GET", "HEAD", "OPTIONS", "DELETE"):
            await self.app(scope, receive, send)
            return
        settings = scope["state"]["settings"]
        if scope["path"].endswith(LARGE_BODY_PATH_SUFFIXES):
            limit, setting = settings.max_import_bytes, "max_import_bytes / MIMIC_MAX_IMPORT_BYTES"
        else:
            limit, setting = settings.max_upload_bytes, "max_upload_bytes / MIMIC_MAX_UPLOAD_BYTES"

        declared = dict(scope["headers"]).get(b"content-length")
        if declared is not None and declared.isdigit() and int(declared) > limit:
            error = BodyTooLarge(limit, setting, int(declared))
            await JSONResponse({"detail": error.detail}, status_code=413)(scope, receive, send)
            return

        seen = 0
        started = False

        async def limited_receive() -> Message:
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > limit:
                    raise BodyTooLarge(limit, setting)
            return message

        async def tracking_send(message: Message) -> None:
            nonlocal started
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, limited_receive, tracking_send)
        except BodyTooLarge as error:
            if started:
                raise
            await JSONResponse({"detail": error.detail}, status_code=413)(scope, receive, send)
