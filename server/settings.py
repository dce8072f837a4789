"""One validated settings object for the server, read from MIMIC_* environment variables.

Command-line flags (see ``server.__main__``) override the environment; both go through the same
validation, so a bad value is reported the same way wherever it came from.
"""

from __future__ import annotations

import ipaddress
import os
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, SecretStr, ValidationError, field_validator, model_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from common.data_folder import DATABASE_FILENAME

REPO_ROOT = Path(__file__).resolve().parents[1]

# Which flag or variable sets each field, so an error can tell the user what to change.
_FIELD_SOURCES = {
    "host": "--host / MIMIC_HOST",
    "port": "--port / MIMIC_PORT",
    "data_dir": "--data-dir / MIMIC_DATA_DIR",
    "web_dist": "--web-dist / MIMIC_WEB_DIST",
    "log_level": "--log-level / MIMIC_LOG_LEVEL",
    "log_format": "--log-format / MIMIC_LOG_FORMAT",
    "allow_remote": "--allow-remote / MIMIC_ALLOW_REMOTE",
    "allowed_hosts": "--allowed-host / MIMIC_ALLOWED_HOSTS",
    "access_token": "MIMIC_ACCESS_TOKEN",
    "max_upload_bytes": "MIMIC_MAX_UPLOAD_BYTES",
    "max_import_bytes": "MIMIC_MAX_IMPORT_BYTES",
    "training_workers": "MIMIC_TRAINING_WORKERS",
    "min_frames_per_expression": "MIMIC_MIN_FRAMES_PER_EXPRESSION",
    "max_queued_jobs": "MIMIC_MAX_QUEUED_JOBS",
    "min_free_disk_bytes": "MIMIC_MIN_FREE_DISK_BYTES",
}


def is_loopback_host(host: str) -> bool:
    """True when ``host`` only accepts connections from this machine."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        # A host name other than localhost may resolve to any interface, so treat it as remote.
        return False


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


class Settings(BaseSettings):
    """Everything the server needs to start; immutable once validated."""

    model_config = SettingsConfigDict(env_prefix="MIMIC_", frozen=True, extra="forbid")

    host: str = Field("127.0.0.1", description="Interface to listen on; loopback unless allow_remote.")
    port: int = Field(8000, ge=1, le=65535, description="TCP port to listen on.")
    data_dir: Path = Field(REPO_ROOT / "data", description="Folder holding the database and user data.")
    web_dist: Path = Field(REPO_ROOT / "web" / "dist", description="Vite's build output, served at /.")
    log_level: Literal["DEBUG", "INFO", "WARNING", "ERROR"] = "INFO"
    log_format: Literal["json", "text"] = "json"
    allow_remote: bool = Field(False, description="Explicit opt-in to listen on a non-loopback host.")
    allowed_hosts: Annotated[tuple[str, ...], NoDecode] = Field(
        (),
        description="Host names (besides loopback and --host) that browsers may use to reach the server, "
        "e.g. behind a proxy; comma-separated in MIMIC_ALLOWED_HOSTS.",
    )
    access_token: SecretStr | None = Field(
        None,
        min_length=16,
        description="The token that signs a browser in when remote access is allowed; a fresh one is printed "
        "at start when unset.",
    )
    max_upload_bytes: int = Field(
        64 * 1024**2, ge=1024, description="Largest request body (a recording upload); bigger ones get 413."
    )
    max_import_bytes: int = Field(
        512 * 1024**2, ge=1024, description="Largest expression-set import file; bigger ones get 413."
    )
    training_workers: int = Field(2, ge=1, le=64, description="Training jobs that may run at once, one process each.")
    max_queued_jobs: int = Field(
        8,
        ge=0,
        le=1000,
        description="Training jobs that may wait for a free worker; one more gets 429 with Retry-After.",
    )
    min_free_disk_bytes: int = Field(
        16 * 1024**2,
        ge=0,
        description="Free space the data folder's disk keeps: a write that would leave less (its size counted "
        "when known) gets 507, and /api/health turns 503 (degraded) below it.",
    )
    min_frames_per_expression: int = Field(
        10, ge=1, description="Frames every expression (neutral included) needs before a set can be trained."
    )

    @field_validator("host")
    @classmethod
    def _host_not_blank(cls, host: str) -> str:
        host = host.strip()
        if not host:
            raise ValueError("host is empty; use 127.0.0.1 to listen on this machine only")
        return host

    @field_validator("allowed_hosts", mode="before")
    @classmethod
    def _split_hosts(cls, value: object) -> object:
        # The environment gives one string; the command line a list of --allowed-host values.
        if isinstance(value, str):
            value = value.split(",")
        if isinstance(value, (list, tuple)):
            return tuple(str(v).strip().lower() for v in value if str(v).strip())
        return value

    @field_validator("allowed_hosts")
    @classmethod
    def _plain_host_names(cls, hosts: tuple[str, ...]) -> tuple[str, ...]:
        for host in hosts:
            if any(c in host for c in "/:@ ") or not host.isascii():
                raise ValueError(f"{host!r} is not a plain host name (no scheme, port or path), e.g. mimic.local")
        return hosts

    @field_validator("log_level", "log_format", mode="before")
    @classmethod
    def _normalise_case(cls, value: object, info) -> object:
        if not isinstance(value, str):
            return value
        return value.upper() if info.field_name == "log_level" else value.lower()

    @field_validator("data_dir", "web_dist")
    @classmethod
    def _absolute(cls, path: Path) -> Path:
        # Relative paths from the environment or the command line mean "relative to where I ran it".
        return path.expanduser().absolute()

    @field_validator("data_dir")
    @classmethod
    def _data_dir_writable(cls, path: Path) -> Path:
        # Checked here rather than at first write so a bad folder stops startup with a clear message
        # instead of failing the first recording. Nothing is created: validation has no side effects.
        if path.exists():
            if not path.is_dir():
                raise ValueError(f"data folder {path} exists but is not a folder")
            if not os.access(path, os.W_OK | os.X_OK):
                raise ValueError(f"data folder {path} is not writable")
            return path
        parent = _nearest_existing(path.parent)
        if not parent.is_dir():
            raise ValueError(f"data folder {path} cannot be created: {parent} is not a folder")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise ValueError(f"data folder {path} cannot be created: {parent} is not writable")
        return path

    @model_validator(mode="after")
    def _remote_needs_opt_in(self) -> Settings:
        if not self.allow_remote and not is_loopback_host(self.host):
            raise ValueError(
                f"host {self.host!r} is not a loopback address, so Mimic would be reachable from other "
                "machines; pass --allow-remote (or set MIMIC_ALLOW_REMOTE=true) to listen there on purpose, "
                "or use --host 127.0.0.1"
            )
        return self

    @property
    def db_path(self) -> Path:
        """The SQLite database file inside the data folder."""
        return self.data_dir / DATABASE_FILENAME

    @property
    def url(self) -> str:
        """Where a browser on this machine reaches the server."""
        host = self.host
        if host in ("0.0.0.0", "::"):
            host = "127.0.0.1"  # a wildcard bind is reachable locally through loopback
        if ":" in host and not host.startswith("["):
            host = f"[{host}]"
        return f"http://{host}:{self.port}"


def format_settings_error(exc: ValidationError) -> str:
    """One readable line per problem, naming the setting and how to change it."""
    lines = []
    for error in exc.errors(include_url=False):
        message = error["msg"].removeprefix("Value error, ")
        field = str(error["loc"][0]) if error["loc"] else ""
        if field:
            source = _FIELD_SOURCES.get(field, field)
            got = f" (got {error['input']!r})" if error["type"] != "value_error" else ""
            lines.append(f"{field} ({source}): {message}{got}")
        else:
            lines.append(message)
    return "invalid settings:\n  " + "\n  ".join(lines)
