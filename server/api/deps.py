"""Dependencies shared by API routers, as ``Annotated`` aliases: ``def handler(db: Db, settings: AppSettings)``."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from server.db import Db
from server.settings import Settings

__all__ = ["AppSettings", "Db", "get_settings"]


def get_settings(request: Request) -> Settings:
    """The settings the running app was created with (put in request state by the lifespan)."""
    return request.state.settings


AppSettings = Annotated[Settings, Depends(get_settings)]
