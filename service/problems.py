"""Errors a person can act on, independent of HTTP framing (RFC 9457 fields).

Application modules (submission, sweeps, designs) raise :class:`ProblemError`; the API's
handlers (``service/api/errors.py``) turn it into an ``application/problem+json`` reply and
the CLI prints its detail. Nothing here imports the web framework.
"""

from __future__ import annotations

from typing import Any, NoReturn

__all__ = ["EXCERPT_CHARS", "ProblemError", "raise_invalid", "validation_messages"]

EXCERPT_CHARS = 80


class ProblemError(Exception):
    """A refused request: HTTP ``status``, a short ``title``, a ``detail`` naming the cause,
    optional response ``headers`` (``Retry-After``) and extra members (``errors``)."""

    def __init__(
        self,
        status: int,
        title: str,
        detail: str,
        headers: dict[str, str] | None = None,
        **extra: Any,
    ) -> None:
        super().__init__(detail)
        self.status, self.title, self.detail, self.extra = status, title, detail, extra
        self.headers = headers


def _loc(loc: tuple | list) -> str:
    parts = [str(p) for p in loc if p not in ("body",)]
    out = ""
    for p in parts:
        out += f"[{p}]" if p.isdigit() else (f".{p}" if out else p)
    return out or "body"


def _excerpt(value: Any) -> str:
    """The refused input as a short repr: an error never echoes more than ``EXCERPT_CHARS``."""
    text = repr(value)
    return text if len(text) <= EXCERPT_CHARS else f"{text[:EXCERPT_CHARS]}… ({len(text)} chars)"


def validation_messages(errors: list[dict], prefix: str = "") -> list[dict[str, str]]:
    """One ``{"field", "message"}`` per pydantic error, e.g.
    ``satellites.elements[0].i_deg: Input should be less than or equal to 180, got 200``."""
    out = []
    for err in errors:
        loc = [p for p in err.get("loc", ()) if not (isinstance(p, str) and "[" in p)]
        field = _loc(loc)
        if prefix:
            field = f"{prefix}.{field}" if field != "body" else prefix
        message = err.get("msg", "invalid").removeprefix("Value error, ")
        if (
            "input" in err
            and err.get("type") not in ("missing", "extra_forbidden")
            and not isinstance(err["input"], dict | list)
        ):
            message += f", got {_excerpt(err['input'])}"
        out.append({"field": field, "message": message})
    return out


def raise_invalid(messages: list[dict[str, str]], title: str = "Invalid request") -> NoReturn:
    """422 with the first ten messages joined in ``detail`` and all of them in ``errors``."""
    detail = "; ".join(f"{m['field']}: {m['message']}" for m in messages[:10])
    raise ProblemError(422, title, detail, errors=messages)
