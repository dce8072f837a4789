"""The server under test: ``python -m server`` as a child process, started, killed and restarted.

It runs in a process group of its own, so a kill (SIGKILL to the group) takes its training workers
with it, as a crash or a power cut would, and leaves no orphan using the CPU.
"""

from __future__ import annotations

import http.client
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
from contextlib import closing
from pathlib import Path

from common.data_folder import DATABASE_FILENAME

REPO_ROOT = Path(__file__).resolve().parents[2]
START_TIMEOUT_S = 60.0
STOP_TIMEOUT_S = 20.0


class ServerFailed(RuntimeError):
    """The server did not start (or stop) as it should; the message carries its log's tail."""


def free_port() -> int:
    """A TCP port nothing listens on now (the server binds it with SO_REUSEADDR on every start)."""
    with closing(socket.socket(socket.AF_INET, socket.SOCK_STREAM)) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _health(port: int, timeout: float = 2.0) -> int | None:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        conn.request("GET", "/api/health")
        res = conn.getresponse()
        res.read()
        return res.status
    except OSError:
        return None
    finally:
        conn.close()


class ServerProcess:
    """One data folder and port; each :meth:`start` is a new launch (a new session secret)."""

    def __init__(
        self, data_dir: Path, port: int, log_path: Path, python: str = sys.executable, start_timeout_s: float = START_TIMEOUT_S
    ) -> None:
        self.start_timeout_s = start_timeout_s
        self.data_dir = data_dir
        self.port = port
        self.log_path = log_path
        self.python = python
        self.proc: subprocess.Popen | None = None
        self.launches = 0

    @property
    def db_path(self) -> Path:
        return self.data_dir / DATABASE_FILENAME

    def log_tail(self, lines: int = 30) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])
        except OSError:
            return "(no log)"

    def start(self) -> float:
        """Start the server and wait for ``GET /api/health`` 200; returns the seconds that took."""
        env = {k: v for k, v in os.environ.items() if not k.startswith("MIMIC_")}
        env["PYTHONPATH"] = os.pathsep.join([str(REPO_ROOT), *filter(None, [env.get("PYTHONPATH")])])
        self.launches += 1
        started = time.monotonic()
        with open(self.log_path, "ab") as log:
            log.write(f"--- launch {self.launches} ---\n".encode())
            log.flush()
            self.proc = subprocess.Popen(
                [self.python, "-m", "server", "--host", "127.0.0.1", "--port", str(self.port),
                 "--data-dir", str(self.data_dir), "--log-format", "text"],
                cwd=REPO_ROOT, env=env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                start_new_session=True,
            )  # fmt: skip
        while time.monotonic() - started < self.start_timeout_s:
            proc = self.proc
            if proc is None:
                raise ServerFailed("the server was killed while starting (the run was given up)")
            if proc.poll() is not None:
                code, self.proc = proc.returncode, None
                raise ServerFailed(f"the server exited with {code} while starting:\n{self.log_tail()}")
            if _health(self.port) == 200:
                return time.monotonic() - started
            time.sleep(0.05)
        self.kill()
        raise ServerFailed(f"the server did not answer /api/health within {self.start_timeout_s:.0f} s:\n{self.log_tail()}")

    def kill(self) -> None:
        """SIGKILL the server and its workers, and reap it."""
        if self.proc is None:
            return
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.proc.wait()
        self.proc = None

    def stop(self) -> bool:
        """A clean stop (SIGTERM); True when it shut down in time (otherwise it is killed).

        uvicorn shuts down gracefully on SIGTERM and then re-raises the signal, so a clean stop
        ends with exit status -SIGTERM (or 0).
        """
        if self.proc is None:
            return True
        self.proc.send_signal(signal.SIGTERM)
        try:
            code = self.proc.wait(STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.kill()
            return False
        try:  # workers still alive after a clean exit would be a bug; never leave them behind
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        self.proc = None
        return code in (0, -signal.SIGTERM)


def integrity_check(db_path: Path, *, on_copy: bool) -> list[str]:
    """``PRAGMA integrity_check`` (and ``foreign_key_check``); [] when both are clean.

    ``on_copy`` checks a copy of the database and its WAL as they are now (right after a kill), so
    the recovery that opening it does happens on the copy and the server's own restart still meets
    the files exactly as the kill left them.
    """
    scratch = None
    target = db_path
    if on_copy:
        scratch = Path(tempfile.mkdtemp(prefix="mimic-soak-check-"))
        target = scratch / db_path.name
        for suffix in ("", "-wal"):
            source = db_path.with_name(db_path.name + suffix)
            if source.exists():
                shutil.copyfile(source, target.with_name(target.name + suffix))
    try:
        with closing(sqlite3.connect(target)) as conn:
            rows = [r[0] for r in conn.execute("PRAGMA integrity_check")]
            problems = [] if rows == ["ok"] else [f"integrity_check: {r}" for r in rows]
            problems += [f"foreign_key_check: {tuple(r)}" for r in conn.execute("PRAGMA foreign_key_check")]
            return problems
    except sqlite3.DatabaseError as exc:
        return [f"cannot open the database: {exc}"]
    finally:
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
