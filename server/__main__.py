"""``python -m server``: validate settings, claim the port, and serve until Ctrl-C.

Exit codes: 0 after a normal shutdown, 2 when settings, the port or the database are unusable
(with a one-paragraph message on stderr, never a traceback), 3 if the app fails during startup.
"""

from __future__ import annotations

import argparse
import errno
import socket
import sys
from pathlib import Path

import uvicorn
from pydantic import ValidationError

from server import db
from server.access import Access
from server.app import create_app
from server.logs import configure_logging
from server.settings import Settings, format_settings_error

EXIT_BAD_SETTINGS = 2


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Command-line overrides; anything left out comes from MIMIC_* variables or the defaults."""
    parser = argparse.ArgumentParser(prog="python -m server", description="Run the Mimic server.")
    parser.add_argument("--host", help="interface to listen on (default 127.0.0.1)")
    parser.add_argument("--port", help="TCP port (default 8000)")
    parser.add_argument(
        "--data-dir", type=Path, help="folder for the database and user data (default data/ in the Mimic folder)"
    )
    parser.add_argument("--web-dist", type=Path, help="built web app to serve (default web/dist in the Mimic folder)")
    parser.add_argument("--log-level", help="DEBUG, INFO, WARNING or ERROR (default INFO)")
    parser.add_argument("--log-format", help="json or text (default json)")
    parser.add_argument(
        "--allow-remote",
        action="store_true",
        default=None,
        help="allow a non-loopback --host, making Mimic reachable from other machines; browsers there sign in "
        "with the access token printed at start",
    )
    parser.add_argument(
        "--allowed-host",
        action="append",
        dest="allowed_hosts",
        metavar="NAME",
        help="a host name browsers may use to reach this server besides its address (repeatable), e.g. behind a proxy",
    )
    return parser.parse_args(argv)


def bind_socket(host: str, port: int) -> socket.socket:
    """Bind the listening socket before starting uvicorn, so "port in use" is a clean error, not a traceback."""
    family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)[0]
    # The protocol from getaddrinfo (IPPROTO_TCP), not 0: asyncio sets TCP_NODELAY on accepted
    # connections only when the listener says TCP, and without it every keep-alive request waited
    # ~40 ms for Nagle's algorithm (found by the soak suite).
    sock = socket.socket(family, kind, proto)
    try:
        # Lets a restart reuse the port while old connections sit in TIME_WAIT; on Linux and macOS
        # it does not allow two listeners, so a running instance is still detected.
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
    except OSError:
        sock.close()
        raise
    sock.set_inheritable(True)
    return sock


def _bind_error_message(exc: OSError, settings: Settings) -> str:
    where = f"{settings.host}:{settings.port}"
    if exc.errno == errno.EADDRINUSE:
        return (
            f"port {settings.port} on {settings.host} is already in use; is Mimic already running at "
            f"{settings.url}? Stop it, or choose another port with --port or MIMIC_PORT"
        )
    if exc.errno == errno.EACCES:
        return f"not permitted to listen on {where}; ports below 1024 need privileges, choose another with --port"
    if exc.errno == errno.EADDRNOTAVAIL:
        return f"cannot listen on {settings.host}: this machine has no such address"
    if isinstance(exc, socket.gaierror):
        return f"cannot resolve host {settings.host!r}: {exc.strerror}"
    return f"cannot listen on {where}: {exc.strerror or exc}"


class _Server(uvicorn.Server):
    """Prints the address once the app has started, so the line never appears for a failed start."""

    def __init__(self, config: uvicorn.Config, url: str, access: Access) -> None:
        super().__init__(config)
        self.url = url
        self.access = access

    async def startup(self, sockets: list[socket.socket] | None = None) -> None:
        await super().startup(sockets=sockets)
        if self.started:
            print(f"Mimic is running at {self.url}", flush=True)
            if self.access.remote:
                # On stdout only (never in the log): whoever can read this terminal may sign in.
                print(f"access token: {self.access.token}  (browsers on other machines sign in with it once)", flush=True)
                print(f"or open {self.access.sign_in_url(self.url)}", flush=True)


def main(argv: list[str] | None = None) -> int:
    """Run the server; returns the process exit code."""
    args = parse_args(argv)
    overrides = {
        "host": args.host,
        "port": args.port,
        "data_dir": args.data_dir,
        "web_dist": args.web_dist,
        "log_level": args.log_level,
        "log_format": args.log_format,
        "allow_remote": args.allow_remote,
        "allowed_hosts": args.allowed_hosts,
    }
    try:
        settings = Settings(**{key: value for key, value in overrides.items() if value is not None})
    except ValidationError as exc:
        print(f"mimic: {format_settings_error(exc)}", file=sys.stderr)
        return EXIT_BAD_SETTINGS

    try:
        sock = bind_socket(settings.host, settings.port)
    except OSError as exc:
        print(f"mimic: {_bind_error_message(exc, settings)}", file=sys.stderr)
        return EXIT_BAD_SETTINGS

    try:
        # Also done by the lifespan; doing it here first turns a bad database into a clean exit 2.
        db.migrate(settings.db_path)
    except db.DatabaseError as exc:
        sock.close()
        print(f"mimic: {exc}", file=sys.stderr)
        return EXIT_BAD_SETTINGS

    configure_logging(settings.log_level, settings.log_format)
    app = create_app(settings)
    config = uvicorn.Config(
        app,
        log_config=None,  # keep configure_logging's structured handler
        access_log=False,  # RequestLogMiddleware writes the per-request line
        lifespan="on",
        server_header=False,
    )
    server = _Server(config, settings.url, app.state.access)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
    return 0 if server.started else 3


if __name__ == "__main__":
    sys.exit(main())
