"""Callback URLs of submissions: the allow-list check, and the public view of a notice's
delivery (``service.webhooks`` sends them)."""

from __future__ import annotations

from datetime import datetime
from typing import Literal
from urllib.parse import urlsplit

from pydantic import BaseModel, Field

from service.problems import raise_invalid
from service.settings import Settings
from service.store.tables import WebhookDelivery

__all__ = ["AttemptPublic", "CallbackPublic", "callback_of", "check_callback"]


def check_callback(url: str | None, settings: Settings) -> None:
    """A callback URL must be http(s), carry no credentials, and name a host on the server's
    allow-list (``webhook_allowed_hosts``; empty = webhooks off), so that a shared server
    cannot be made to POST to addresses of its own network; 422 otherwise."""
    if url is None:
        return

    def refuse(message: str) -> None:
        raise_invalid([{"field": "callback_url", "message": message}], "Invalid callback URL")

    if not settings.webhook_hosts:
        refuse("webhooks are off on this server (its webhook_allowed_hosts is empty)")
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        refuse(f"{url[:200]!r} is not an http:// or https:// URL with a host")
    if parts.username is not None or parts.password is not None:
        refuse("a callback URL may not carry credentials")
    try:
        parts.port  # noqa: B018 -- raises on a port that is not a number in 0…65535
    except ValueError:
        refuse(f"{url[:200]!r} has an invalid port")
    if parts.hostname.lower() not in settings.webhook_hosts:
        refuse(
            f"host {parts.hostname!r} is not on this server's allow-list "
            f"({', '.join(sorted(settings.webhook_hosts))})"
        )


class AttemptPublic(BaseModel):
    at: datetime
    status_code: int | None = Field(description="the receiver's HTTP status, null if none")
    error: str | None = None


class CallbackPublic(BaseModel):
    """The completion notice to ``url``: ``waiting`` (not final yet), ``pending`` (being sent
    or retried), ``delivered`` (a 2xx answer) or ``failed`` (every attempt refused), with each
    attempt so far."""

    url: str
    state: Literal["waiting", "pending", "delivered", "failed"]
    webhook_id: str | None = Field(description="the notice's webhook-id header")
    attempts: list[AttemptPublic]


def callback_of(url: str | None, delivery: WebhookDelivery | None) -> CallbackPublic | None:
    """The webhook's state: ``waiting`` until the subject is final, then its delivery's."""
    if url is None:
        return None
    if delivery is None:
        return CallbackPublic(url=url, state="waiting", webhook_id=None, attempts=[])
    return CallbackPublic(
        url=delivery.url,
        state=delivery.state,  # type: ignore[arg-type]
        webhook_id=delivery.id,
        attempts=[AttemptPublic.model_validate(a) for a in delivery.log],
    )
