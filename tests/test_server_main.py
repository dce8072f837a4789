"""``python -m server`` refuses bad settings with exit code 2 and a message, never a traceback."""

from __future__ import annotations

import socket
import sqlite3
from contextlib import closing


from server import __main__ as cli
from server import db


def test_bad_port_exits_2_naming_port(tmp_path, capsys):
    assert cli.main(["--port", "70000", "--data-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "port (--port / MIMIC_PORT)" in err and "70000" in err
    assert "Traceback" not in err


def test_remote_host_without_opt_in_exits_2(tmp_path, capsys):
    assert cli.main(["--host", "0.0.0.0", "--data-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "'0.0.0.0' is not a loopback address" in err and "--allow-remote" in err


def test_port_in_use_exits_2_with_a_clear_message(tmp_path, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert cli.main(["--port", str(port), "--data-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"port {port} on 127.0.0.1 is already in use" in err and "--port" in err


def test_database_from_newer_version_exits_2(tmp_path, capsys):
    db.migrate(tmp_path / "mimic.sqlite3")
    with closing(sqlite3.connect(tmp_path / "mimic.sqlite3")) as conn:
        conn.execute("PRAGMA user_version = 99")
    assert cli.main(["--port", str(_free_port()), "--data-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "schema version 99" in err and "Traceback" not in err


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_bind_socket_claims_a_free_port():
    port = _free_port()
    sock = cli.bind_socket("127.0.0.1", port)
    try:
        assert sock.getsockname() == ("127.0.0.1", port)
    finally:
        sock.close()
