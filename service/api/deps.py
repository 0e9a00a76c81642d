"""Named dependencies: a route's signature says what it needs."""

from __future__ import annotations

import hashlib
import json
from typing import Annotated, Any

from fastapi import Depends, Header, Request

from service.api.errors import ProblemError
from service.settings import Settings, get_settings
from service.store import ANONYMOUS, Principal, Store

__all__ = ["IdempotencyKeyDep", "PrincipalDep", "SettingsDep", "StoreDep", "idempotency_of"]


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


IdempotencyKeyDep = Annotated[
    str | None,
    Header(
        alias="Idempotency-Key",
        min_length=1,
        max_length=200,
        description="repeat a POST safely: the same key and body answer with what the first "
        "request created; the same key with another body is 409",
    ),
]


def idempotency_of(key: str | None, body: Any) -> tuple[str, str] | None:
    """(key, SHA-256 of the canonical JSON body) for the store, or None without a key."""
    if key is None:
        return None
    return key, hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
