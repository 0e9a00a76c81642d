"""Named dependencies: a route's signature says what it needs."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from service.settings import Settings, get_settings
from service.store import Store

__all__ = ["SettingsDep", "StoreDep"]


def get_store(request: Request) -> Store:
    return request.app.state.store


SettingsDep = Annotated[Settings, Depends(get_settings)]
StoreDep = Annotated[Store, Depends(get_store)]
