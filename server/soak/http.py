"""A small HTTP/1.1 client on asyncio streams, signed in the way Mimic's page is.

The soak runs in the app's virtual environment (``npm run app`` installs no HTTP client), so this is
the standard library only: one keep-alive connection per client, ``Content-Length`` or chunked
bodies, gzip accepted as a browser accepts it.

:meth:`Session.request` is where a client survives the kills: a refused connection (server down)
or a dropped request (connection closed before the whole response arrived) is counted and sent
again once the server answers; a 403 with ``X-Mimic-Session: expired`` (the server restarted, so
the old cookie is no longer its secret) loads a page for a new cookie and sends it again. Any other
response goes back to the caller, which decides what it means.
"""

from __future__ import annotations

import asyncio
import gzip
import json
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Any

JSON = "application/json"
SESSION_HEADER = "x-mimic-session"
# uvicorn closes a keep-alive connection after 5 s idle; one idle longer than this is reopened
# first, so a request never goes out on a socket the server is closing (that would look dropped).
MAX_IDLE_S = 3.0
RETRY_DELAY_S = (0.05, 0.5)  # first and longest wait between tries while the server is down

# Refusals a studio session meets in normal use (a job already running, too many queued, a full
# disk, a value out of range, a state conflict): counted by kind, not failures.
# 503: the database was busy past its timeout (server/disk.py), a refusal that stored nothing.
EXPECTED_STATUSES = frozenset({409, 422, 429, 503, 507})


class Stopped(Exception):
    """The run is over: a request still waiting for the server gives up (nothing was acknowledged)."""


@dataclass
class Response:
    status: int
    headers: dict[str, str]
    cookies: list[str]
    body: bytes
    # Tries of this request that were sent and then lost with the connection (maybe applied).
    dropped_before: int = 0

    def json(self) -> Any:
        return json.loads(self.body)

    @property
    def ok(self) -> bool:
        return 200 <= self.status < 300


@dataclass
class Stats:
    """What every client saw: latency per operation, errors by kind, unexpected answers."""

    latencies_ms: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    errors: Counter = field(default_factory=Counter)
    errors_by_op: Counter = field(default_factory=Counter)  # (kind, operation) -> count
    unexpected: Counter = field(default_factory=Counter)
    samples: Counter = field(default_factory=Counter)  # unexpected answers by message (the first 20 kinds of message)

    def latency(self, op: str, seconds: float) -> None:
        self.latencies_ms[op].append(seconds * 1000.0)

    def error(self, kind: str, op: str = "") -> None:
        self.errors[kind] += 1
        self.errors_by_op[kind, op] += 1

    def surprise(self, kind: str, detail: str) -> None:
        self.unexpected[kind] += 1
        message = f"{kind}: {detail[:300]}"
        if message in self.samples or len(self.samples) < 20:
            self.samples[message] += 1

    @property
    def responses(self) -> int:
        return sum(len(v) for v in self.latencies_ms.values())


class _Dropped(Exception):
    """The connection went away after the request was (maybe partly) sent."""


def _parse_head(head: bytes) -> tuple[int, dict[str, str], list[str]]:
    lines = head.decode("latin-1").split("\r\n")
    parts = lines[0].split(" ", 2)
    if len(parts) < 2 or not parts[0].startswith("HTTP/") or not parts[1].isdigit():
        raise _Dropped(f"not an HTTP status line: {lines[0]!r}")
    headers: dict[str, str] = {}
    cookies: list[str] = []
    for line in lines[1:]:
        if not line:
            continue
        name, _, value = line.partition(":")
        name, value = name.strip().lower(), value.strip()
        if name == "set-cookie":
            cookies.append(value)
        headers[name] = value
    return int(parts[1]), headers, cookies


class Connection:
    """One keep-alive connection to 127.0.0.1:port."""

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        self.reader = reader
        self.writer = writer
        self.last_used = time.monotonic()

    @classmethod
    async def open(cls, port: int) -> Connection:
        reader, writer = await asyncio.open_connection("127.0.0.1", port, limit=1 << 20)
        return cls(reader, writer)

    def usable(self) -> bool:
        return not self.reader.at_eof() and not self.writer.is_closing() and time.monotonic() - self.last_used < MAX_IDLE_S

    def close(self) -> None:
        try:
            self.writer.close()
        except Exception:  # noqa: BLE001 - already gone
            pass

    async def exchange(self, head: bytes, body: bytes) -> tuple[int, dict[str, str], list[str], bytes, bool]:
        """Send one request, read its response; returns (status, headers, cookies, body, keep_alive)."""
        try:
            self.writer.write(head + body)
            await self.writer.drain()
            raw_head = await self.reader.readuntil(b"\r\n\r\n")
            status, headers, cookies = _parse_head(raw_head[:-4])
            if headers.get("transfer-encoding", "").lower() == "chunked":
                data = await self._chunked()
            elif "content-length" in headers:
                data = await self.reader.readexactly(int(headers["content-length"]))
            else:
                data = await self.reader.read()
                headers["connection"] = "close"
        except (asyncio.IncompleteReadError, asyncio.LimitOverrunError, ConnectionError, OSError) as exc:
            raise _Dropped(f"{type(exc).__name__}: {exc}") from None
        self.last_used = time.monotonic()
        return status, headers, cookies, data, headers.get("connection", "").lower() != "close"

    async def _chunked(self) -> bytes:
        parts = []
        while True:
            size_line = await self.reader.readuntil(b"\r\n")
            size = int(size_line.split(b";")[0].strip(), 16)
            if size == 0:
                await self.reader.readuntil(b"\r\n")  # no trailers from uvicorn: just the final CRLF
                return b"".join(parts)
            parts.append(await self.reader.readexactly(size))
            await self.reader.readexactly(2)


class Session:
    """One client's connection and session cookie; retries through kills (see the module docstring)."""

    def __init__(self, port: int, stats: Stats, abort: asyncio.Event, *, timeout_s: float = 60.0) -> None:
        self.port = port
        self.stats = stats
        self.abort = abort
        self.timeout_s = timeout_s
        self.cookie: str | None = None
        self._conn: Connection | None = None
        self._last_dropped = False

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def _head(self, method: str, path: str, body: bytes, content_type: str | None) -> bytes:
        # gzip as a browser asks for it: the server compresses larger answers (a take) for it.
        lines = [f"{method} {path} HTTP/1.1", f"Host: 127.0.0.1:{self.port}", "Accept: */*", "Accept-Encoding: gzip"]
        if self.cookie:
            lines.append(f"Cookie: {self.cookie}")
        if body or method in ("POST", "PUT", "PATCH"):
            lines.append(f"Content-Length: {len(body)}")
        if body and content_type:
            lines.append(f"Content-Type: {content_type}")
        return ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1")

    async def _once(self, method: str, path: str, body: bytes, content_type: str | None) -> Response:
        if self._conn is None or not self._conn.usable():
            self.close()
            self._conn = await asyncio.wait_for(Connection.open(self.port), self.timeout_s)
        conn = self._conn
        try:
            status, headers, cookies, data, keep = await asyncio.wait_for(
                conn.exchange(self._head(method, path, body, content_type), body), self.timeout_s
            )
        except BaseException:
            self.close()
            raise
        if not keep:
            self.close()
        if headers.get("content-encoding", "").lower() == "gzip":
            data = gzip.decompress(data)
        return Response(status, headers, cookies, data)

    async def _wait(self, delay: float) -> float:
        if self.abort.is_set():
            raise Stopped
        try:
            await asyncio.wait_for(self.abort.wait(), delay)
        except TimeoutError:
            return min(delay * 2, RETRY_DELAY_S[1])
        raise Stopped

    async def _refresh_cookie(self) -> None:
        """Load a page, as the browser does, for this launch's session cookie."""
        delay = RETRY_DELAY_S[0]
        self.cookie = None
        while True:
            res = await self._try("load page (cookie)", "GET", "/", b"", None)
            if res is not None:
                for cookie in res.cookies:
                    pair = cookie.split(";", 1)[0].strip()
                    if pair.startswith(f"mimic_session_{self.port}="):
                        self.cookie = pair
                        return
                self.stats.surprise("no session cookie", f"GET / answered {res.status} without Set-Cookie")
            delay = await self._wait(delay)

    async def _try(self, op: str, method: str, path: str, body: bytes, content_type: str | None) -> Response | None:
        """One try; None (after counting it) when the server was down or the request was lost."""
        started = time.perf_counter()
        try:
            res = await self._once(method, path, body, content_type)
        except _Dropped:
            self.stats.error("dropped (connection lost)", op)
            self._last_dropped = True
            return None
        except TimeoutError:
            self.stats.error("timeout", op)
            self.stats.surprise("timeout", f"{method} {path}: no answer in {self.timeout_s:.0f} s")
            self._last_dropped = True
            return None
        except OSError:
            # Raised while connecting (a request's own socket errors are _Dropped): nobody listening.
            self.stats.error("refused (server down)", op)
            return None
        self.stats.latency(op, time.perf_counter() - started)
        return res

    async def request(
        self, op: str, method: str, path: str, body: bytes | None = None, content_type: str | None = JSON
    ) -> Response:
        """Send until the server answers (see the module docstring); raises :class:`Stopped` at the end of the run."""
        body = body or b""
        delay = RETRY_DELAY_S[0]
        dropped = 0
        while True:
            if self.abort.is_set():
                raise Stopped
            if self.cookie is None and path != "/api/health":
                await self._refresh_cookie()
            self._last_dropped = False
            res = await self._try(op, method, path, body, content_type)
            if res is None:
                dropped += self._last_dropped
                delay = await self._wait(delay)
                continue
            if res.status == 403 and res.headers.get(SESSION_HEADER) == "expired":
                self.stats.error("403 session expired", op)
                self.cookie = None
                continue
            res.dropped_before = dropped
            if res.status >= 400:
                kind = f"HTTP {res.status}"
                self.stats.error(kind, op)
                if res.status not in EXPECTED_STATUSES:
                    self.stats.surprise(kind, f"{method} {path}: {res.body[:300].decode('utf-8', 'replace')}")
            return res
