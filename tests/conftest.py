"""Fixtures every server test shares (a clean MIMIC_* environment, settings, a running app) and the
skip policy: under `npm test` (MIMIC_NO_SKIPS=1) or CI=true a skipped test fails the run."""

from __future__ import annotations

import os

import pytest

from server.app import create_app
from tests.server_kit import api_client, make_settings
from tests.skip_policy import pytest_configure  # noqa: F401 (a hook: under npm test a skip fails the run)


@pytest.fixture(autouse=True)
def _no_mimic_env(monkeypatch):
    # The developer's own MIMIC_* variables must not change what the tests see.
    for name in [n for n in os.environ if n.startswith("MIMIC_")]:
        monkeypatch.delenv(name)


@pytest.fixture
def settings(tmp_path):
    return make_settings(tmp_path)


@pytest.fixture
def client(settings):
    with api_client(create_app(settings)) as client:
        yield client
