"""Settings validation: every bad value is refused with a message naming the setting."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from server.settings import REPO_ROOT, Settings, format_settings_error, is_loopback_host


def _error_text(**kwargs) -> str:
    with pytest.raises(ValidationError) as info:
        Settings(**kwargs)
    return format_settings_error(info.value)


def test_defaults_are_loopback_port_8000_and_repo_folders(tmp_path):
    settings = Settings()
    assert settings.host == "127.0.0.1"
    assert settings.port == 8000
    assert settings.allow_remote is False
    assert settings.data_dir == REPO_ROOT / "data"
    assert settings.web_dist == REPO_ROOT / "web" / "dist"
    assert settings.log_format == "json"
    assert settings.url == "http://127.0.0.1:8000"


@pytest.mark.parametrize("port", [0, -1, 65536, "http"])
def test_bad_port_is_refused_naming_port(port, tmp_path):
    text = _error_text(port=port, data_dir=tmp_path)
    assert "port (--port / MIMIC_PORT)" in text
    assert repr(port) in text


@pytest.mark.parametrize("host", ["0.0.0.0", "192.168.1.20", "::", "example.org"])
def test_non_loopback_host_needs_allow_remote(host, tmp_path):
    text = _error_text(host=host, data_dir=tmp_path)
    assert host in text
    assert "not a loopback address" in text
    assert "--allow-remote" in text and "MIMIC_ALLOW_REMOTE" in text
    assert Settings(host=host, allow_remote=True, data_dir=tmp_path).host == host


@pytest.mark.parametrize("host", ["127.0.0.1", "127.0.0.2", "localhost", "::1", "[::1]"])
def test_loopback_hosts_are_allowed(host):
    assert is_loopback_host(host)


def test_blank_host_is_refused(tmp_path):
    assert "host is empty" in _error_text(host="  ", data_dir=tmp_path)


def test_data_dir_that_is_a_file_is_refused(tmp_path):
    not_a_folder = tmp_path / "file"
    not_a_folder.write_text("x")
    assert "is not a folder" in _error_text(data_dir=not_a_folder)
    assert "cannot be created" in _error_text(data_dir=not_a_folder / "inside")


def test_missing_data_dir_is_allowed_and_not_created(tmp_path):
    target = tmp_path / "a" / "b"
    assert Settings(data_dir=target).data_dir == target
    assert not target.exists()  # validation has no side effects; the app creates it at startup


def test_relative_paths_resolve_against_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert Settings(data_dir=Path("d")).data_dir == tmp_path / "d"


def test_environment_variables_use_the_mimic_prefix(tmp_path, monkeypatch):
    monkeypatch.setenv("MIMIC_PORT", "9123")
    monkeypatch.setenv("MIMIC_DATA_DIR", str(tmp_path))
    monkeypatch.setenv("MIMIC_LOG_LEVEL", "debug")
    monkeypatch.setenv("MIMIC_LOG_FORMAT", "TEXT")
    settings = Settings()
    assert (settings.port, settings.data_dir, settings.log_level, settings.log_format) == (9123, tmp_path, "DEBUG", "text")
    assert settings.db_path == tmp_path / "mimic.sqlite3"


def test_bad_log_format_names_the_choices(tmp_path):
    text = _error_text(log_format="xml", data_dir=tmp_path)
    assert "log_format" in text and "'json' or 'text'" in text


def test_settings_are_immutable(tmp_path):
    settings = Settings(data_dir=tmp_path)
    with pytest.raises(ValidationError):
        settings.port = 1  # type: ignore[misc]


def test_unknown_setting_is_refused(tmp_path):
    assert "Extra inputs are not permitted" in _error_text(data_dir=tmp_path, prot=8000)
