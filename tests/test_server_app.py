"""The app as a browser sees it: API, static files, headers, caching, logs."""

from __future__ import annotations

import gzip
import io
import json
import logging
import sqlite3
from contextlib import closing

import pytest

from tests.server_kit import api_client

from server import __version__, db
from server.app import create_app
from server.headers import SECURITY_HEADERS
from server.logs import configure_logging
from server.settings import Settings

INDEX_HTML = "<!doctype html><title>Mimic</title><div id=root></div>"
SCRIPT_JS = "export const answer = 42;\n" * 200  # over the gzip threshold
WASM_BYTES = b"\x00asm\x01\x00\x00\x00" + bytes(4096)


@pytest.fixture
def web_dist(tmp_path):
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "wasm").mkdir()
    (dist / "models").mkdir()
    (dist / "index.html").write_text(INDEX_HTML)
    (dist / "assets" / "x.js").write_text(SCRIPT_JS)
    (dist / "wasm" / "a.wasm").write_bytes(WASM_BYTES)
    (dist / "models" / "face.task").write_bytes(b"PK\x03\x04" + bytes(100))
    (dist / "models" / "mesh.json").write_text(json.dumps({"vertexCount": 468}))
    return dist


@pytest.fixture
def settings(tmp_path, web_dist):
    return Settings(data_dir=tmp_path / "data", web_dist=web_dist)


@pytest.fixture
def client(settings):
    with api_client(create_app(settings)) as client:
        yield client


def test_health_reports_ok_version_and_schema(client):
    response = client.get("/api/health")
    assert response.status_code == 200
    body = response.json()
    free = body.pop("dataDirFreeBytes")
    assert isinstance(free, int) and free > 0
    assert body == {
        "status": "ok",
        "version": __version__,
        "schemaVersion": db.SCHEMA_VERSION,
        "dataDirWritable": True,
        "webBuilt": True,
    }


def test_health_is_degraded_when_data_dir_cannot_be_written(client, settings, monkeypatch):
    import server.api.health as health

    monkeypatch.setattr(health, "_can_write", lambda folder: False)
    response = client.get("/api/health")
    assert response.status_code == 503
    assert response.json()["status"] == "degraded" and response.json()["dataDirWritable"] is False


def test_database_created_on_first_start_and_kept_on_the_next(settings):
    assert not settings.db_path.exists()
    with api_client(create_app(settings)):
        pass
    with closing(sqlite3.connect(settings.db_path)) as conn:
        assert conn.execute("PRAGMA user_version").fetchone()[0] == db.SCHEMA_VERSION
        with conn:
            conn.execute("INSERT INTO meta (key, value) VALUES ('survives', 'restart')")
    with api_client(create_app(settings)) as client:
        assert client.get("/api/health").json()["schemaVersion"] == db.SCHEMA_VERSION
    with closing(sqlite3.connect(settings.db_path)) as conn:
        assert conn.execute("SELECT value FROM meta WHERE key = 'survives'").fetchone()[0] == "restart"
        assert conn.execute("SELECT count(*) FROM schema_migrations").fetchone()[0] == len(db.MIGRATIONS)


@pytest.mark.parametrize("path", ["/api/unknown", "/api/health/extra", "/api", "/api/"])
def test_unknown_api_path_is_json_404_naming_it(client, path):
    response = client.get(path)
    assert response.status_code == 404
    assert response.headers["content-type"] == "application/json"
    assert path in response.json()["detail"]


def test_wrong_method_on_api_is_405_not_404(client):
    response = client.post("/api/health")
    assert response.status_code == 405
    assert "detail" in response.json()


def test_index_served_at_root_without_caching(client):
    response = client.get("/")
    assert response.status_code == 200
    assert response.text == INDEX_HTML
    assert response.headers["content-type"].startswith("text/html")
    assert response.headers["cache-control"] == "no-cache"


@pytest.mark.parametrize("path", ["/characters", "/record/take-3", "/apiary"])
def test_client_side_routes_fall_back_to_index(client, path):
    response = client.get(path)
    assert response.status_code == 200
    assert response.text == INDEX_HTML
    assert response.headers["cache-control"] == "no-cache"


@pytest.mark.parametrize("path", ["/assets/missing.js", "/wasm/missing.wasm", "/models/nothing", "/favicon.ico"])
def test_missing_files_are_404_not_index(client, path):
    response = client.get(path)
    assert response.status_code == 404
    assert path in response.text


@pytest.mark.parametrize("path", ["/../secret.txt", "/assets/..%2f..%2fsecret.txt", "/%2e%2e/secret.txt"])
def test_paths_cannot_escape_the_build_folder(client, web_dist, path):
    (web_dist.parent / "secret.txt").write_text("secret")
    response = client.get(path)
    assert response.status_code == 404
    assert "secret" not in response.text.replace("secret.txt", "")


@pytest.mark.parametrize("path", ["/", "/api/health", "/api/unknown", "/assets/x.js", "/wasm/a.wasm", "/missing.js"])
def test_security_headers_on_every_response(client, path):
    response = client.get(path)
    for name, value in SECURITY_HEADERS.items():
        assert response.headers[name] == value
    csp = response.headers["content-security-policy"]
    assert "connect-src 'self'" in csp and "'wasm-unsafe-eval'" in csp
    assert response.headers["cross-origin-opener-policy"] == "same-origin"
    assert response.headers["cross-origin-embedder-policy"] == "require-corp"


@pytest.mark.parametrize(
    ("path", "media_type"),
    [
        ("/wasm/a.wasm", "application/wasm"),
        ("/models/face.task", "application/octet-stream"),
        ("/assets/x.js", "text/javascript; charset=utf-8"),
        ("/models/mesh.json", "application/json"),
    ],
)
def test_media_types(client, path, media_type):
    assert client.get(path).headers["content-type"] == media_type


def test_hashed_assets_are_cached_forever(client):
    assert client.get("/assets/x.js").headers["cache-control"] == "public, max-age=31536000, immutable"


@pytest.mark.parametrize("path", ["/wasm/a.wasm", "/models/face.task"])
def test_large_assets_are_cached_and_revalidate_with_304(client, path):
    first = client.get(path)
    assert first.status_code == 200
    assert "max-age=" in first.headers["cache-control"]
    etag, last_modified = first.headers["etag"], first.headers["last-modified"]

    by_etag = client.get(path, headers={"If-None-Match": etag})
    assert by_etag.status_code == 304
    assert by_etag.content == b""
    assert by_etag.headers["etag"] == etag

    by_date = client.get(path, headers={"If-Modified-Since": last_modified})
    assert by_date.status_code == 304

    stale = client.get(path, headers={"If-None-Match": '"something-else"'})
    assert stale.status_code == 200 and len(stale.content) == len(first.content)


def test_range_requests_are_honoured(client):
    response = client.get("/wasm/a.wasm", headers={"Range": "bytes=0-3"})
    assert response.status_code == 206
    assert response.content == b"\x00asm"


def test_head_returns_headers_only(client):
    response = client.head("/wasm/a.wasm")
    assert response.status_code == 200
    assert response.content == b""
    assert response.headers["content-length"] == str(len(WASM_BYTES))


def test_javascript_is_gzipped_but_wasm_is_not(client):
    script = client.get("/assets/x.js", headers={"Accept-Encoding": "gzip"})
    assert script.headers["content-encoding"] == "gzip"
    assert script.text == SCRIPT_JS  # httpx decodes it transparently
    wasm = client.get("/wasm/a.wasm", headers={"Accept-Encoding": "gzip"})
    assert "content-encoding" not in wasm.headers
    assert wasm.content == WASM_BYTES


def test_non_get_on_web_paths_is_405(client):
    assert client.post("/characters").status_code == 405


def test_missing_web_build_explains_how_to_build(tmp_path):
    settings = Settings(data_dir=tmp_path / "data", web_dist=tmp_path / "no-dist")
    with api_client(create_app(settings)) as client:
        for path in ("/", "/characters"):
            response = client.get(path)
            assert response.status_code == 503
            assert "not built" in response.text and "npm run app" in response.text
        assert client.get("/api/health").json()["webBuilt"] is False
        assert client.get("/api/unknown").status_code == 404


def test_build_appearing_while_running_is_served(tmp_path):
    dist = tmp_path / "dist"
    settings = Settings(data_dir=tmp_path / "data", web_dist=dist)
    with api_client(create_app(settings)) as client:
        assert client.get("/").status_code == 503
        dist.mkdir()
        (dist / "index.html").write_text(INDEX_HTML)
        assert client.get("/").text == INDEX_HTML


@pytest.fixture
def log_stream():
    stream = io.StringIO()
    level = logging.getLogger().level
    handler = configure_logging("INFO", "json", stream)
    yield stream
    logging.getLogger().removeHandler(handler)
    logging.getLogger().setLevel(level)


def _log_lines(stream: io.StringIO) -> list[dict]:
    return [json.loads(line) for line in stream.getvalue().splitlines()]


def test_logs_are_json_lines_with_status_and_duration(settings, log_stream):
    with api_client(create_app(settings)) as client:
        client.get("/api/health")
        client.get("/api/unknown")
    lines = _log_lines(log_stream)  # every line must parse as JSON
    started = next(line for line in lines if line["msg"] == "mimic started")
    assert started["settings"]["host"] == "127.0.0.1"
    assert started["schema_version"] == db.SCHEMA_VERSION
    requests = [line for line in lines if line["logger"] == "mimic.request"]
    assert [(r["method"], r["path"], r["status"]) for r in requests] == [
        ("GET", "/api/health", 200),
        ("GET", "/api/unknown", 404),
    ]
    for request in requests:
        assert isinstance(request["duration_ms"], float) and request["duration_ms"] >= 0
        assert request["level"] == "INFO" and request["ts"].endswith("Z")


def test_text_log_format_keeps_the_fields(settings):
    stream = io.StringIO()
    level = logging.getLogger().level
    handler = configure_logging("INFO", "text", stream)
    try:
        with api_client(create_app(settings)) as client:
            client.get("/api/health")
    finally:
        logging.getLogger().removeHandler(handler)
        logging.getLogger().setLevel(level)
    line = next(line for line in stream.getvalue().splitlines() if "mimic.request" in line)
    assert "GET /api/health 200" in line and "status=200" in line and "duration_ms=" in line


def test_gzip_body_really_is_gzip(client):
    # Guard against double encoding: decompress the raw bytes ourselves.
    with client.stream("GET", "/assets/x.js", headers={"Accept-Encoding": "gzip"}) as response:
        raw = b"".join(response.iter_raw())
    assert gzip.decompress(raw).decode() == SCRIPT_JS
