"""Every request body must come with the Content-Type its endpoint declares (415 otherwise).

FastAPI parses a body without a Content-Type as JSON, and a raw-body endpoint reads whatever comes;
so an HTML form on another site (text/plain, application/x-www-form-urlencoded, multipart/form-data —
the types a browser sends without asking the server first) could reach them. A JSON endpoint takes
only ``application/json``; an endpoint that declares its own body types in the OpenAPI schema
(``openapi_extra``: the take import, the take video) takes only those; an endpoint without a body
takes a request without one (an empty JSON body is fine too).
"""

from __future__ import annotations

from email.message import Message

from fastapi import HTTPException, Request
from fastapi.routing import APIRoute

BODY_METHODS = frozenset({"POST", "PUT", "PATCH", "DELETE"})
JSON = "application/json"


def _media_type(header: str) -> str:
    message = Message()
    message["content-type"] = header
    return message.get_content_type()


def declared_types(route: APIRoute) -> tuple[str, ...]:
    """The body media types ``route`` accepts: from its openapi_extra, else JSON when it has a body."""
    extra = (route.openapi_extra or {}).get("requestBody", {}).get("content")
    if extra:
        return tuple(extra)
    return (JSON,) if route.body_field is not None else ()


def _matches(media_type: str, declared: str) -> bool:
    if declared.endswith("/*"):
        return media_type.startswith(declared[:-1])
    return media_type == declared or (declared == JSON and media_type.endswith("+json"))


def _has_body(request: Request) -> bool:
    length = request.headers.get("content-length")
    if length is not None:
        return length.strip() not in ("", "0")
    return "transfer-encoding" in request.headers


async def require_declared_content_type(request: Request) -> None:
    """Router dependency: refuse a body whose Content-Type the endpoint does not declare."""
    if request.method not in BODY_METHODS:
        return
    route = request.scope.get("route")
    if not isinstance(route, APIRoute):
        return
    declared = declared_types(route)
    header = request.headers.get("content-type")
    if header is None:
        if _has_body(request):
            wanted = f"Content-Type {' or '.join(declared)}" if declared else "no body"
            raise HTTPException(415, f"the request body has no Content-Type; this endpoint takes {wanted}")
        return
    media_type = _media_type(header)
    if not declared:
        if media_type == JSON:
            return
        raise HTTPException(415, f"this endpoint takes no body, and not {media_type}; send the request without one")
    if not any(_matches(media_type, d) for d in declared):
        raise HTTPException(415, f"this endpoint takes a body of Content-Type {' or '.join(declared)}, not {media_type}")
