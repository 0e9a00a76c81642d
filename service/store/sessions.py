"""Browser sessions: a page signed in with an API key holds a random cookie; the database
keeps only its SHA-256, the key it stands for, its CSRF token and its expiry."""

from __future__ import annotations

import hashlib
import secrets
from datetime import timedelta

from sqlalchemy import delete

from service.store.database import Database
from service.store.engine import now_utc
from service.store.keys import Principal
from service.store.tables import ApiKey, UiSession

__all__ = ["SessionStore"]


def _digest(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


class SessionStore:
    def __init__(self, db: Database) -> None:
        self.db = db

    def create(self, key_id: str, ttl_s: float) -> tuple[str, str]:
        """A new session of key ``key_id`` for ``ttl_s``: (cookie token, CSRF token). Expired
        sessions are removed on the way."""
        token, csrf = secrets.token_urlsafe(32), secrets.token_urlsafe(32)
        now = now_utc()
        with self.db.write() as s:
            s.execute(delete(UiSession).where(UiSession.expires_at <= now))
            s.add(
                UiSession(
                    token_sha256=_digest(token),
                    key_id=key_id,
                    csrf_token=csrf,
                    created_at=now,
                    expires_at=now + timedelta(seconds=ttl_s),
                )
            )
        return token, csrf

    def principal(self, token: str) -> tuple[Principal, str] | None:
        """The principal and CSRF token of a live session whose key is not revoked."""
        with self.db.read() as s:
            row = s.get(UiSession, _digest(token))
            if row is None or row.expires_at <= now_utc():
                return None
            key = s.get(ApiKey, row.key_id)
            if key is None or key.revoked_at is not None:
                return None
            return Principal(key.id, key.admin), row.csrf_token

    def end(self, token: str) -> None:
        with self.db.write() as s:
            s.execute(delete(UiSession).where(UiSession.token_sha256 == _digest(token)))
