"""Structured logs: one JSON object per line on stderr, nothing sent anywhere else.

Use :func:`log_event` for lines with machine-readable fields; plain ``logger.info`` calls (ours,
uvicorn's) come out in the same format with just the message.
"""

from __future__ import annotations

import json
import logging
import sys
import time
from datetime import UTC, datetime
from typing import IO, Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

REQUEST_LOGGER = "mimic.request"
_HANDLER_MARK = "_mimic_handler"  # lets configure_logging replace its own handler and no other


class JsonFormatter(logging.Formatter):
    """``{"ts", "level", "logger", "msg", ...fields}`` on one line."""

    def format(self, record: logging.LogRecord) -> str:
        entry: dict[str, Any] = {
            "ts": datetime.fromtimestamp(record.created, UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z"),
            "level": record.levelname,
            "logger": record.name,
            "msg": record.getMessage(),
        }
        entry.update(getattr(record, "fields", None) or {})
        if record.exc_info:
            entry["exc"] = self.formatException(record.exc_info)
        return json.dumps(entry, default=str, ensure_ascii=False)


class TextFormatter(logging.Formatter):
    """Human-oriented variant: the message followed by ``key=value`` fields."""

    def __init__(self) -> None:
        super().__init__("%(asctime)s %(levelname)s %(name)s: %(message)s")

    def format(self, record: logging.LogRecord) -> str:
        line = super().format(record)
        fields = getattr(record, "fields", None)
        if fields:
            line += " " + " ".join(f"{key}={json.dumps(value, default=str)}" for key, value in fields.items())
        return line


def configure_logging(level: str = "INFO", log_format: str = "json", stream: IO[str] | None = None) -> logging.Handler:
    """Send every logger (ours and uvicorn's) through one handler in the chosen format.

    Calling it again replaces the previous handler rather than adding a second one, so tests can
    point it at a buffer. Returns the handler so a caller can remove it.
    """
    root = logging.getLogger()
    for handler in list(root.handlers):
        if getattr(handler, _HANDLER_MARK, False):
            root.removeHandler(handler)
    handler = logging.StreamHandler(stream or sys.stderr)
    setattr(handler, _HANDLER_MARK, True)
    handler.setFormatter(JsonFormatter() if log_format == "json" else TextFormatter())
    root.addHandler(handler)
    root.setLevel(level)
    for name in ("uvicorn", "uvicorn.error", "uvicorn.access"):
        # uvicorn's own handlers would print a second, unstructured copy of each line.
        logging.getLogger(name).handlers.clear()
        logging.getLogger(name).propagate = True
    return handler


def log_event(logger: logging.Logger, message: str, level: int = logging.INFO, **fields: Any) -> None:
    """Log ``message`` with ``fields`` as top-level keys of the JSON line."""
    logger.log(level, message, extra={"fields": fields})


class RequestLogMiddleware:
    """One log line per HTTP request: method, path, status, duration_ms, response_bytes.

    Pure ASGI rather than BaseHTTPMiddleware so streamed file responses are not buffered. The query
    string is left out on purpose: it is not needed to follow what happened and may carry user data.
    """

    def __init__(self, app: ASGIApp) -> None:
        self.app = app
        self.logger = logging.getLogger(REQUEST_LOGGER)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started_s = time.perf_counter()
        status = 500  # what the client sees if the app raises before starting a response
        response_bytes = 0

        async def send_and_record(message: Message) -> None:
            nonlocal status, response_bytes
            if message["type"] == "http.response.start":
                status = message["status"]
            elif message["type"] == "http.response.body":
                response_bytes += len(message.get("body", b""))
            await send(message)

        try:
            await self.app(scope, receive, send_and_record)
        finally:
            duration_ms = round((time.perf_counter() - started_s) * 1000, 2)
            method, path = scope["method"], scope["path"]
            log_event(
                self.logger,
                f"{method} {path} {status}",
                logging.ERROR if status >= 500 else logging.INFO,
                method=method,
                path=path,
                status=status,
                duration_ms=duration_ms,
                response_bytes=response_bytes,
            )
