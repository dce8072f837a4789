"""Settings for server tests (a data folder under the test's tmp_path, no built web app) and a test
client that talks to the app as Mimic's own page does: addressed to 127.0.0.1 on the settings' port,
carrying the launch's session cookie (server/access.py)."""

from __future__ import annotations

from fastapi import FastAPI
from fastapi.testclient import TestClient

from server.settings import Settings


def make_settings(tmp_path, **overrides) -> Settings:
    return Settings(data_dir=tmp_path / "data", web_dist=tmp_path / "no-web", **overrides)


def api_client(app: FastAPI, **kwargs) -> TestClient:
    """A TestClient for ``app`` signed in as Mimic's page: use it as a context manager like TestClient."""
    access = app.state.access
    client = TestClient(app, base_url=f"http://127.0.0.1:{access.port}", **kwargs)
    client.cookies.set(access.cookie_name, access.secret)
    return client
