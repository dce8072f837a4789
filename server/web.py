"""Serve Vite's build (web/dist) with the caching, MIME types and SPA fallback the page relies on."""

from __future__ import annotations

import mimetypes
import os
from email.utils import parsedate_to_datetime
from pathlib import Path

import anyio.to_thread
from starlette.datastructures import Headers
from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, PlainTextResponse, Response
from starlette.staticfiles import NotModifiedResponse
from starlette.types import Receive, Scope, Send

# Vite puts content-hashed file names here, so a URL's bytes never change.
IMMUTABLE_PREFIX = "assets"
# Large, unhashed files (the ~4 MB landmarker bundle, ~11 MB WASM). Cached for a day so a reload
# does not even revalidate; not for a year because the same URL gets new bytes when setup installs
# a new MediaPipe version, and a stale WASM next to a new loader breaks the page. After a day the
# ETag makes the check a 304 rather than a download.
LARGE_ASSET_PREFIXES = ("models", "wasm")
CACHE_IMMUTABLE = "public, max-age=31536000, immutable"
CACHE_LARGE_ASSET = "public, max-age=86400"
CACHE_REVALIDATE = "no-cache"  # index.html and anything else unhashed: always check the ETag

# Explicit rather than left to the platform's mimetypes database, which varies between machines and
# often lacks .wasm (WebAssembly.instantiateStreaming refuses anything but application/wasm).
MEDIA_TYPES = {
    ".wasm": "application/wasm",
    ".task": "application/octet-stream",
    ".js": "text/javascript",
    ".mjs": "text/javascript",
    ".json": "application/json",
    ".map": "application/json",
    ".html": "text/html",
    ".css": "text/css",
    ".svg": "image/svg+xml",
    ".png": "image/png",
    ".jpg": "image/jpeg",
    ".webp": "image/webp",
    ".ico": "image/x-icon",
    ".txt": "text/plain",
    ".woff2": "font/woff2",
    ".webmanifest": "application/manifest+json",
}

NOT_BUILT_HTML = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Mimic: web app not built</title></head>
<body style="font-family: system-ui, sans-serif; max-width: 40rem; margin: 4rem auto; line-height: 1.5">
<h1>The web app is not built</h1>
<p>The server is running, but there is no built web app in <code>{dist}</code>.</p>
<p>Run <code>npm run app</code> from the Mimic folder: it builds the web app and starts this server.</p>
</body></html>
"""


def media_type_for(path: Path) -> str:
    """The Content-Type for a served file, from its extension."""
    suffix = path.suffix.lower()
    return MEDIA_TYPES.get(suffix) or mimetypes.guess_type(path.name)[0] or "application/octet-stream"


def cache_control_for(parts: list[str]) -> str:
    """The Cache-Control for a served file, from its URL path segments."""
    if len(parts) > 1 and parts[0] == IMMUTABLE_PREFIX:
        return CACHE_IMMUTABLE
    if len(parts) > 1 and parts[0] in LARGE_ASSET_PREFIXES:
        return CACHE_LARGE_ASSET
    return CACHE_REVALIDATE


def _is_not_modified(response_headers: Headers, request_headers: Headers) -> bool:
    # If-None-Match wins over If-Modified-Since when both are sent (RFC 9110 §13.2.2).
    if if_none_match := request_headers.get("if-none-match"):
        if if_none_match.strip() == "*":
            return True
        tags = [tag.strip().removeprefix("W/") for tag in if_none_match.split(",")]
        return response_headers["etag"] in tags
    if if_modified_since := request_headers.get("if-modified-since"):
        try:
            return parsedate_to_datetime(if_modified_since) >= parsedate_to_datetime(response_headers["last-modified"])
        except (TypeError, ValueError):
            return False  # an unparseable date is ignored, as the RFC says
    return False


def is_api_path(path: str) -> bool:
    """True for /api and anything below it, which must never fall back to the web app."""
    return path == "/api" or path.startswith("/api/")


class WebApp:
    """ASGI app serving ``dist_dir``: files with caching headers, index.html for client-side routes.

    Whether the build exists is checked per request, so building while the server runs just works.
    """

    def __init__(self, dist_dir: Path) -> None:
        self.dist_dir = dist_dir

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            return  # no websockets here; returning makes the server close the connection
        request = Request(scope)
        path = request.url.path
        if is_api_path(path):
            # /api itself (the /api mount only matches below it) must still answer as the API would.
            response: Response = JSONResponse({"detail": f"No API endpoint at {path}"}, status_code=404)
        elif request.method not in ("GET", "HEAD"):
            response = PlainTextResponse("Method not allowed", status_code=405, headers={"Allow": "GET, HEAD"})
        else:
            response = await anyio.to_thread.run_sync(self._respond, path, request.headers)
        await response(scope, receive, send)

    def _respond(self, path: str, request_headers: Headers) -> Response:
        parts = [part for part in path.split("/") if part]
        # Reject rather than normalise: a well-behaved client never sends these.
        if any(part in (".", "..") or "\\" in part or "\x00" in part for part in parts):
            return PlainTextResponse(f"Not found: {path}", status_code=404)
        index = self.dist_dir / "index.html"
        candidate = self.dist_dir.joinpath(*parts)
        try:
            if candidate.is_file():
                return self._file(candidate, parts, request_headers)
        except OSError:  # e.g. a name too long for the file system
            return PlainTextResponse(f"Not found: {path}", status_code=404)
        if not index.is_file():
            return HTMLResponse(NOT_BUILT_HTML.format(dist=self.dist_dir), status_code=503)
        looks_like_file = bool(parts) and "." in parts[-1]
        under_static_dir = bool(parts) and parts[0] in (IMMUTABLE_PREFIX, *LARGE_ASSET_PREFIXES)
        if looks_like_file or under_static_dir:
            # A missing script must be a 404, not index.html: HTML served as JS fails far less clearly.
            return PlainTextResponse(f"Not found: {path}", status_code=404)
        return self._file(index, ["index.html"], request_headers)

    def _file(self, file: Path, parts: list[str], request_headers: Headers) -> Response:
        response = FileResponse(
            file,
            stat_result=os.stat(file),
            media_type=media_type_for(file),
            headers={"Cache-Control": cache_control_for(parts)},
        )
        if _is_not_modified(response.headers, request_headers):
            return NotModifiedResponse(response.headers)
        return response
