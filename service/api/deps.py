"""Named dependencies: a route's signature says what it needs."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from service.api.errors import ProblemError
from service.settings import Settings, get_settings
from service.store import ANONYMOUS, Principal, Store

__all__ = ["PrincipalDep", "SettingsDep", "StoreDep"]


def get_store(request: Request) -> Store:
    return request.app.state.store


SettingsDep = Annotated[Settings, Depends(get_settings)]
StoreDep = Annotated[Store, Depends(get_store)]


def get_principal(request: Request, store: StoreDep, settings: SettingsDep) -> Principal:
    """The caller's API key (``Authorization: Bearer KEY``) when auth is required."""
    if settings.auth == "off":
        return ANONYMOUS
    scheme, _, token = request.headers.get("authorization", "").partition(" ")
    principal = store.keys.authenticate(token.strip()) if scheme.lower() == "bearer" else None
    if principal is None:
        raise ProblemError(
            401,
            "Unauthorized",
            "a valid API key is required: Authorization: Bearer <key> (lunarbeam keys create)",
            headers={"WWW-Authenticate": 'Bearer realm="lunarbeam"'},
        )
    return principal


PrincipalDep = Annotated[Principal, Depends(get_principal)]
