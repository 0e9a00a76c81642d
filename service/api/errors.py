"""RFC 9457 problem+json for every error, with messages a person understands."""

from __future__ import annotations

import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError
from sqlalchemy.exc import OperationalError
from starlette.exceptions import HTTPException as StarletteHTTPException

from service.store import ResultsNotReady, StoreError

__all__ = ["ProblemError", "install_handlers", "problem", "validation_messages"]

log = logging.getLogger("lunarbeam.api")
PROBLEM = "application/problem+json"


class ProblemError(Exception):
    """Raise from a route to answer with a problem document."""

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


def problem(
    status: int,
    title: str,
    detail: str,
    instance: str | None = None,
    headers: dict[str, str] | None = None,
    **extra: Any,
) -> JSONResponse:
    body = {"type": "about:blank", "title": title, "status": status, "detail": detail}
    if instance:
        body["instance"] = instance
    body.update(extra)
    return JSONResponse(body, status_code=status, media_type=PROBLEM, headers=headers)


def _loc(loc: tuple | list) -> str:
    parts = [str(p) for p in loc if p not in ("body",)]
    out = ""
    for p in parts:
        out += f"[{p}]" if p.isdigit() else (f".{p}" if out else p)
    return out or "body"


EXCERPT_CHARS = 80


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


def validation_problem(messages: list[dict[str, str]], instance: str) -> JSONResponse:
    detail = "; ".join(f"{m['field']}: {m['message']}" for m in messages[:10])
    return problem(422, "Invalid request", detail, instance, errors=messages)


def install_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        errors = list(exc.errors())
        if any(e.get("type") == "json_invalid" for e in errors):
            return problem(
                400,
                "Malformed JSON",
                "the request body is not valid JSON: "
                + str(errors[0].get("ctx", {}).get("error", "")),
                request.url.path,
            )
        if request.method == "POST" and request.url.path == "/v1/scenarios":
            from service.submission import resolve_body  # the body's own, clearer messages

            try:
                resolve_body(exc.body)
            except ProblemError as problem_exc:
                return await _problem(request, problem_exc)
        return validation_problem(validation_messages(errors), request.url.path)

    @app.exception_handler(ValidationError)
    async def _pydantic(request: Request, exc: ValidationError) -> JSONResponse:
        return validation_problem(validation_messages(exc.errors()), request.url.path)

    @app.exception_handler(ProblemError)
    async def _problem(request: Request, exc: ProblemError) -> JSONResponse:
        return problem(
            exc.status, exc.title, exc.detail, request.url.path, headers=exc.headers, **exc.extra
        )

    @app.exception_handler(StoreError)
    async def _store(request: Request, exc: StoreError) -> JSONResponse:
        extra = {"scenario_status": exc.scenario_status} if isinstance(exc, ResultsNotReady) else {}
        return problem(exc.status, exc.title, str(exc), request.url.path, **extra)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        titles = {404: "Not found", 405: "Method not allowed", 413: "Request too large"}
        return problem(
            exc.status_code,
            titles.get(exc.status_code, "Error"),
            str(exc.detail),
            request.url.path,
            headers=getattr(exc, "headers", None),
        )

    @app.exception_handler(OperationalError)
    async def _db_down(request: Request, exc: OperationalError) -> JSONResponse:
        log.warning("database unavailable: %s", exc)
        return problem(
            503,
            "Database unavailable",
            "the database cannot be reached; retry shortly",
            request.url.path,
            headers={"Retry-After": "5"},
        )

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error on %s", request.url.path)
        return problem(
            500,
            "Internal server error",
            "an unexpected error occurred; it has been logged",
            request.url.path,
        )
