"""Dependencies shared by API routers, as ``Annotated`` aliases: ``def handler(db: Db, settings: AppSettings)``."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from server.db import Db
from server.settings import Settings
from server.training import JobRunner

__all__ = ["AppSettings", "Db", "Jobs", "get_job_runner", "get_settings"]


def get_settings(request: Request) -> Settings:
    """The settings the running app was created with (put in request state by the lifespan)."""
    return request.state.settings


def get_job_runner(request: Request) -> JobRunner:
    """The app's training-job runner (started and stopped by the lifespan)."""
    return request.state.jobs


AppSettings = Annotated[Settings, Depends(get_settings)]
Jobs = Annotated[JobRunner, Depends(get_job_runner)]
"""Endpoint parameter type for the training-job runner: ``def handler(jobs: Jobs)``."""
