"""Settings for server tests: a data folder under the test's tmp_path and no built web app."""

from __future__ import annotations

from server.settings import Settings


def make_settings(tmp_path, **overrides) -> Settings:
    return Settings(data_dir=tmp_path / "data", web_dist=tmp_path / "no-web", **overrides)
