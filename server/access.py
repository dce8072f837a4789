"""Who may talk to the server: only Mimic's own page, and in remote mode only someone with the token.

Three checks, outermost first, on every HTTP request (:class:`AccessMiddleware`):

1. **Host.** The ``Host`` header must name this server: a loopback name (127.0.0.1, localhost,
   [::1]) with its port, the address it was started on, or a name given with ``--allowed-host``.
   A page that rebinds its own DNS name to 127.0.0.1 still sends its own name, so it gets 403.
2. **Cross-site.** An ``Origin`` that is not the server's own, or a ``Sec-Fetch-Site`` other than
   ``same-origin`` / ``none`` (a link the user typed), is refused on every /api request. Browsers
   send these on every cross-site request, so a page elsewhere cannot even trigger one.
3. **Session.** Every /api request (but /api/health, which says only whether the server is up)
   must carry the per-launch secret in an HttpOnly, ``SameSite=Strict`` cookie. Loading one of
   Mimic's pages sets it; no other site can read it or make the browser send it. The cookie's name
   carries the port, so two servers on one machine do not overwrite each other's.

In remote mode (``--allow-remote`` on a non-loopback host) the page does not hand out the cookie:
the visitor signs in once with the token printed at start (or set as ``MIMIC_ACCESS_TOKEN``),
through a sign-in page or a ``?token=`` link, and gets the cookie then.

A refused request gets 403 (401 for a missing sign-in) with a message that says what to do; the
client recognises ``X-Mimic-Session: expired`` and reloads the session once (web/src/api/session.ts).
"""

from __future__ import annotations

import hmac
import html
import ipaddress
import json
import secrets
from urllib.parse import parse_qs, urlencode

from starlette.datastructures import Headers, MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from server.settings import Settings, is_loopback_host
from server.web import is_api_path

LOOPBACK_NAMES = frozenset({"127.0.0.1", "localhost", "::1"})
WILDCARD_HOSTS = frozenset({"0.0.0.0", "::"})
# Paths reachable without a session: whether the server is up (launch scripts and the e2e poll it).
OPEN_API_PATHS = frozenset({"/api/health"})
SIGN_IN_PATH = "/__mimic/sign-in"
SESSION_HEADER = "X-Mimic-Session"
# API responses hold face data and user files: never kept by the browser or anything between.
API_CACHE_CONTROL = "no-store"
MAX_SIGN_IN_BODY = 4096


def parse_host(value: str) -> tuple[str, int | None] | None:
    """``Host`` header → (lower-case name or address without brackets, port or None); None when malformed."""
    value = value.strip().lower()
    if not value:
        return None
    if value.startswith("["):
        end = value.find("]")
        if end < 0:
            return None
        name, rest = value[1:end], value[end + 1 :]
        if rest and not rest.startswith(":"):
            return None
        port_text = rest[1:] if rest else None
    elif value.count(":") == 1:
        name, port_text = value.split(":")
    elif ":" in value:
        return None  # a bare IPv6 address without brackets is not a valid Host
    else:
        name, port_text = value, None
    if port_text is None or port_text == "":
        return (name, None) if port_text is None else None
    if not port_text.isdigit() or len(port_text) > 5:
        return None
    return name, int(port_text)


def _is_ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


class Access:
    """The access rules for one launch: allowed hosts, the session secret, the remote token."""

    def __init__(self, settings: Settings) -> None:
        self.port = settings.port
        bound = settings.host.strip("[]").lower()
        self.remote = settings.allow_remote and not is_loopback_host(settings.host)
        self.wildcard = bound in WILDCARD_HOSTS
        self.names = set(LOOPBACK_NAMES) | {name.lower() for name in settings.allowed_hosts}
        if not self.wildcard:
            self.names.add(bound)
        self.cookie_name = f"mimic_session_{settings.port}"
        self.secret = secrets.token_urlsafe(32)
        # A SecretStr in the settings, so the settings logged at start show it masked.
        self.token = settings.access_token.get_secret_value() if settings.access_token else secrets.token_urlsafe(18)

    # --- the three checks -------------------------------------------------------------------------

    def host_problem(self, headers: Headers) -> str | None:
        """Why the ``Host`` header does not name this server, or None when it does."""
        raw = headers.get("host", "")
        parsed = parse_host(raw)
        if parsed is None:
            return f"the request's Host header {raw!r} is not a host name"
        name, port = parsed
        if port is None:
            port = 80
        # A name from --allowed-host may sit behind a proxy on another port; addresses must match ours.
        by_name = name in self.names and (port == self.port or name in self.allowed_by_setting)
        # Bound to every interface in remote mode: any address of this machine is fine (the token guards it).
        by_address = self.wildcard and self.remote and _is_ip(name) and port == self.port
        if by_name or by_address:
            return None
        return (
            f"the request was addressed to {raw!r}, which is not this Mimic server; open Mimic at "
            f"http://127.0.0.1:{self.port}/ — to reach it under another name, start it with "
            f"--allowed-host NAME"
        )

    @property
    def allowed_by_setting(self) -> set[str]:
        return self.names - LOOPBACK_NAMES

    def cross_site_problem(self, headers: Headers) -> str | None:
        """Why the request comes from another site's page, or None when it does not."""
        own = f"http://{headers.get('host', '').lower()}"
        origin = headers.get("origin")
        if origin is not None and origin.lower() != own:
            return f"a request from another site's page ({origin}) is refused: Mimic's API answers only its own page"
        fetch_site = headers.get("sec-fetch-site")
        if fetch_site is not None and fetch_site not in ("same-origin", "none"):
            return f"a {fetch_site} request is refused: Mimic's API answers only its own page"
        return None

    def has_session(self, headers: Headers) -> bool:
        for part in headers.get("cookie", "").split(";"):
            name, _, value = part.strip().partition("=")
            if name == self.cookie_name:
                return hmac.compare_digest(value.encode(), self.secret.encode())
        return False

    def token_matches(self, candidate: str) -> bool:
        return hmac.compare_digest(candidate.encode(), self.token.encode())

    def session_cookie(self) -> str:
        return f"{self.cookie_name}={self.secret}; Path=/; HttpOnly; SameSite=Strict"

    def sign_in_url(self, base: str) -> str:
        """The link printed at start in remote mode: opening it signs the browser in."""
        return f"{base}/?{urlencode({'token': self.token})}"


def _respond(status: int, body: bytes, content_type: str, extra: dict[str, str] | None = None) -> tuple[Message, Message]:
    headers = [(b"content-type", content_type.encode()), (b"content-length", str(len(body)).encode()),
               (b"cache-control", API_CACHE_CONTROL.encode())]
    headers += [(k.lower().encode(), v.encode()) for k, v in (extra or {}).items()]
    return ({"type": "http.response.start", "status": status, "headers": headers},
            {"type": "http.response.body", "body": body})


def _json(status: int, detail: str, extra: dict[str, str] | None = None) -> tuple[Message, Message]:
    return _respond(status, json.dumps({"detail": detail}).encode(), "application/json", extra)


def _text(status: int, detail: str) -> tuple[Message, Message]:
    return _respond(status, detail.encode(), "text/plain; charset=utf-8")


SIGN_IN_HTML = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width">
<title>Mimic: sign in</title></head>
<body style="font-family: system-ui, sans-serif; max-width: 32rem; margin: 4rem auto; line-height: 1.5">
<h1>Sign in to Mimic</h1>
<p>This Mimic server accepts other machines, so it asks for the access token it printed when it
started (the line <code>access token: …</code>), or the one set as <code>MIMIC_ACCESS_TOKEN</code>.</p>
{problem}
<form method="post" action="{action}">
<label>Access token <input name="token" type="password" autocomplete="current-password" required autofocus
 style="font: inherit; width: 100%"></label>
<input type="hidden" name="next" value="{next}">
<p><button type="submit" style="font: inherit">Sign in</button></p>
</form></body></html>
"""


def _sign_in_page(status: int, next_path: str, problem: str | None = None) -> tuple[Message, Message]:
    body = SIGN_IN_HTML.format(
        action=SIGN_IN_PATH,
        next=html.escape(next_path, quote=True),
        problem=f'<p role="alert" style="color: #b00020">{html.escape(problem)}</p>' if problem else "",
    )
    return _respond(status, body.encode(), "text/html; charset=utf-8")


def _safe_next(value: str) -> str:
    # Only a path on this server: "//evil.example" or "https://…" would make sign-in an open redirect.
    return value if value.startswith("/") and not value.startswith("//") and "\\" not in value else "/"


async def _read_body(receive: Receive, limit: int) -> bytes | None:
    body = b""
    while True:
        message = await receive()
        if message["type"] != "http.request":
            return None
        body += message.get("body", b"")
        if len(body) > limit:
            return None
        if not message.get("more_body", False):
            return body


class AccessMiddleware:
    """Apply :class:`Access` to every HTTP request (see the module docstring)."""

    def __init__(self, app: ASGIApp, access: Access) -> None:
        self.app = app
        self.access = access

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        access = self.access
        headers = Headers(scope=scope)
        path: str = scope["path"]
        api = is_api_path(path)
        refusal: tuple[Message, Message] | None = None
        if problem := access.host_problem(headers):
            refusal = _json(403, problem) if api else _text(403, problem)
        elif (api or scope["method"] not in ("GET", "HEAD")) and (problem := access.cross_site_problem(headers)):
            refusal = _json(403, problem) if api else _text(403, problem)
        if refusal:
            for message in refusal:
                await send(message)
            return

        signed_in = access.has_session(headers)
        if api:
            if not signed_in and path not in OPEN_API_PATHS:
                if access.remote:
                    detail = "sign in first: open Mimic's page in this browser and enter the access token"
                    start, body = _json(401, detail, {SESSION_HEADER: "missing"})
                else:
                    detail = ("this request carries no valid Mimic session; reload Mimic's page (the server "
                              "was restarted, or the request did not come from Mimic's page)")
                    start, body = _json(403, detail, {SESSION_HEADER: "expired"})
                await send(start)
                await send(body)
                return
            await self.app(scope, receive, self._with_headers(send, {"cache-control": API_CACHE_CONTROL}, force=True))
            return

        if access.remote and (not signed_in or path == SIGN_IN_PATH):
            await self._remote_gate(scope, receive, send, path)
            return
        give_cookie = not signed_in
        extra = {"set-cookie": access.session_cookie()} if give_cookie else {}
        await self.app(scope, receive, self._with_headers(send, extra, force=False))

    @staticmethod
    def _with_headers(send: Send, extra: dict[str, str], force: bool) -> Send:
        if not extra:
            return send

        async def wrapped(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                for name, value in extra.items():
                    if name == "set-cookie":
                        headers.append(name, value)
                    elif force or name not in headers:
                        headers[name] = value
            await send(message)

        return wrapped

    async def _remote_gate(self, scope: Scope, receive: Receive, send: Send, path: str) -> None:
        """Remote mode without a session: the sign-in page, the sign-in form's post, or a ?token= link."""
        access = self.access
        method = scope["method"]
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        if path == SIGN_IN_PATH and method == "POST":
            body = await _read_body(receive, MAX_SIGN_IN_BODY)
            form = parse_qs(body.decode("utf-8", "replace")) if body is not None else {}
            token = (form.get("token") or [""])[0]
            next_path = _safe_next((form.get("next") or ["/"])[0])
            if token and access.token_matches(token):
                start, end = _respond(303, b"", "text/plain", {"location": next_path, "set-cookie": access.session_cookie()})
            else:
                start, end = _sign_in_page(401, next_path, "That is not this server's access token; check the line it printed at start.")
        elif method in ("GET", "HEAD") and (token := (query.get("token") or [""])[0]):
            if access.token_matches(token):
                start, end = _respond(303, b"", "text/plain", {"location": path, "set-cookie": access.session_cookie()})
            else:
                start, end = _sign_in_page(401, path, "The link's access token is not this server's; enter the token it printed at start.")
        elif method in ("GET", "HEAD"):
            start, end = _sign_in_page(401, _safe_next(path))
        else:
            start, end = _text(401, "sign in first: open Mimic's page and enter the access token")
        await send(start)
        await send(end)
