"""Python client for the LunarBeam API (httpx), synchronous and asynchronous.

    from service.client import Client
    with Client("http://127.0.0.1:8000") as lb:
        sid = lb.submit(preset="paper-40-quad", overrides={"samples": 1440})
        lb.wait(sid)                       # progress bar on stderr
        summary = lb.summary(sid)
        series = lb.timeseries(sid, fields=["range_km", "tracking_efficiency"])
        series["time"]                     # numpy datetime64[ms]; the fields are numpy arrays

Requests that fail with a 5xx answer or a connection error are retried with exponential
backoff (``retries`` times); ``submit`` sends an ``Idempotency-Key`` so that retrying it never
makes two scenarios. Errors the server reports become :class:`LunarBeamError` subclasses
carrying the problem+json document.
"""

from __future__ import annotations

import asyncio
import sys
import time
import uuid
from collections.abc import Iterator
from typing import Any

import httpx
import numpy as np

__all__ = [
    "AsyncClient",
    "Client",
    "Conflict",
    "Invalid",
    "LunarBeamError",
    "NotFound",
    "RateLimited",
    "ScenarioFailed",
    "Unauthorized",
]

FINAL = ("succeeded", "failed", "cancelled")


class LunarBeamError(Exception):
    """An error answer of the server; ``problem`` is its problem+json document."""

    def __init__(self, status: int, problem: dict[str, Any]) -> None:
        self.status = status
        self.problem = problem
        self.title = problem.get("title", "Error")
        self.detail = problem.get("detail", "")
        super().__init__(f"{status} {self.title}: {self.detail}")


class Unauthorized(LunarBeamError):
    pass


class NotFound(LunarBeamError):
    pass


class Conflict(LunarBeamError):
    pass


class Invalid(LunarBeamError):
    pass


class RateLimited(LunarBeamError):
    @property
    def retry_after_s(self) -> float:
        return float(self.problem.get("retry_after_s", 1.0))


class ServerError(LunarBeamError):
    pass


class ScenarioFailed(Exception):
    """``wait`` ended on a failed or cancelled scenario."""

    def __init__(self, status: dict[str, Any]) -> None:
        self.status = status
        super().__init__(f"scenario {status['id']} {status['status']}: {status.get('error')}")


_BY_STATUS = {401: Unauthorized, 404: NotFound, 409: Conflict, 422: Invalid, 429: RateLimited}


def _check(response: httpx.Response) -> httpx.Response:
    if response.status_code < 400:
        return response
    try:
        problem = response.json()
    except ValueError:
        problem = {"title": response.reason_phrase, "detail": response.text[:500]}
    if response.status_code == 429:
        problem.setdefault("retry_after_s", float(response.headers.get("retry-after", 1)))
    cls = (
        ServerError
        if response.status_code >= 500
        else _BY_STATUS.get(response.status_code, LunarBeamError)
    )
    raise cls(response.status_code, problem)


def _retryable(exc: Exception) -> bool:
    return isinstance(exc, httpx.TransportError | ServerError)


def _submission(spec: dict | None, preset: str | None, overrides: dict | None) -> dict:
    if (spec is None) == (preset is None):
        raise ValueError("give exactly one of spec or preset")
    return spec if spec is not None else {"preset": preset, "overrides": overrides or {}}


def _series(body: dict[str, list]) -> dict[str, np.ndarray]:
    """Columnar JSON → numpy arrays (time as datetime64[ms] UTC)."""
    out = {"time": np.array([t.rstrip("Z") for t in body.pop("time")], dtype="datetime64[ms]")}
    out.update({k: np.asarray(v) for k, v in body.items()})
    return out


def _ephemeris(body: dict) -> dict[str, Any]:
    return {
        **body,
        "time": np.array(body["time"], dtype="datetime64[us]"),
        "r_km": np.asarray(body["r_km"]),
        "v_km_s": np.asarray(body["v_km_s"]),
    }


def _query(
    start: str | None, end: str | None, stride: int, fields: list[str] | None
) -> dict[str, Any]:
    params: dict[str, Any] = {"stride": stride}
    if start:
        params["start"] = start
    if end:
        params["end"] = end
    if fields:
        params["fields"] = ",".join(fields)
    return params


class _Waiter:
    """The polling logic both clients share: show progress, stop on a final status."""

    def __init__(self, progress: bool, timeout_s: float | None) -> None:
        self.progress = progress
        self.deadline = None if timeout_s is None else time.monotonic() + timeout_s

    def finished(self, status: dict[str, Any]) -> bool:
        """True once succeeded; raises ScenarioFailed or TimeoutError; False to poll again."""
        if self.progress:
            done = int(status["progress"] * 25)
            sys.stderr.write(
                f"\r{status['id'][:8]} {status['stage']:<12} "
                f"[{'#' * done:<25}] {status['progress'] * 100:5.1f}%"
            )
            sys.stderr.flush()
        final = status["status"] in FINAL
        timed_out = self.deadline is not None and time.monotonic() > self.deadline
        if self.progress and (final or timed_out):
            sys.stderr.write("\n")
        if final and status["status"] != "succeeded":
            raise ScenarioFailed(status)
        if not final and timed_out:
            raise TimeoutError(f"scenario {status['id']} still {status['status']}")
        return final


def _retry_delay(exc: Exception, attempt: int, retries: int, backoff_s: float) -> float:
    """Seconds to wait before retrying after ``exc``; re-raises it when it is final."""
    if not _retryable(exc) or attempt == retries:
        raise exc
    return backoff_s * 2**attempt


class Client:
    """Synchronous client. ``api_key`` is sent as ``Authorization: Bearer``."""

    def __init__(
        self,
        base_url: str,
        api_key: str | None = None,
        *,
        timeout_s: float = 60.0,
        retries: int = 4,
        backoff_s: float = 0.5,
        transport: httpx.BaseTransport | None = None,
    ) -> None:
        headers = {"Authorization": f"Bearer {api_key}"} if api_key else {}
        self._http = httpx.Client(
            base_url=base_url, headers=headers, timeout=timeout_s, transport=transport
        )
        self.retries, self.backoff_s = retries, backoff_s

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._http.close()

    def _request(self, method: str, path: str, **kwargs: Any) -> httpx.Response:
        attempt = 0
        while True:
            try:
                return _check(self._http.request(method, path, **kwargs))
            except (httpx.HTTPError, LunarBeamError) as exc:  # the final ones are re-raised
                time.sleep(_retry_delay(exc, attempt, self.retries, self.backoff_s))
                attempt += 1

    def submit(
        self,
        spec: dict | None = None,
        *,
        preset: str | None = None,
        overrides: dict | None = None,
        idempotency_key: str | None = None,
    ) -> str:
        """Submit a full spec or a preset with overrides; returns the scenario id."""
        headers = {"Idempotency-Key": idempotency_key or uuid.uuid4().hex}
        body = _submission(spec, preset, overrides)
        return self._request("POST", "/v1/scenarios", json=body, headers=headers).json()["id"]

    def status(self, scenario_id: str) -> dict[str, Any]:
        return self._request("GET", f"/v1/scenarios/{scenario_id}").json()

    def wait(
        self,
        scenario_id: str,
        *,
        poll_s: float = 1.0,
        timeout_s: float | None = None,
        progress: bool = True,
    ) -> dict[str, Any]:
        """Poll until the scenario is final; raises :class:`ScenarioFailed` unless it succeeded."""
        waiter = _Waiter(progress, timeout_s)
        while not waiter.finished(status := self.status(scenario_id)):
            time.sleep(poll_s)
        return status

    def summary(self, scenario_id: str) -> dict[str, Any]:
        return self._request("GET", f"/v1/scenarios/{scenario_id}/summary").json()

    def timeseries(
        self,
        scenario_id: str,
        *,
        start: str | None = None,
        end: str | None = None,
        stride: int = 1,
        fields: list[str] | None = None,
    ) -> dict[str, np.ndarray]:
        r = self._request(
            "GET",
            f"/v1/scenarios/{scenario_id}/timeseries",
            params=_query(start, end, stride, fields),
        )
        return _series(r.json())

    def access(self, scenario_id: str) -> list[dict[str, Any]]:
        return self._request("GET", f"/v1/scenarios/{scenario_id}/access").json()

    def ephemeris(self, scenario_id: str, satellite: int) -> dict[str, Any]:
        path = f"/v1/scenarios/{scenario_id}/satellites/{satellite}/ephemeris"
        return _ephemeris(self._request("GET", path).json())

    def oem(self, scenario_id: str, satellite: int) -> str:
        path = f"/v1/scenarios/{scenario_id}/satellites/{satellite}/ephemeris"
        return self._request("GET", path, params={"format": "oem"}).text

    def scenarios(self, status: str | None = None) -> Iterator[dict[str, Any]]:
        """Every scenario, newest first, following the cursors."""
        params: dict[str, Any] = {"limit": 200, **({"status": status} if status else {})}
        while True:
            page = self._request("GET", "/v1/scenarios", params=params).json()
            yield from page["data"]
            if not page["next_cursor"]:
                return
            params["cursor"] = page["next_cursor"]

    def delete(self, scenario_id: str) -> str:
        return self._request("DELETE", f"/v1/scenarios/{scenario_id}").json()["outcome"]


class AsyncClient:
    """Asynchronous twin of :class:`Client` (same methods, awaitable)."""

    def __init__(
        self,
        base_url: str,
        api_key: str | None = None,
        *,
        timeout_s: float = 60.0,
        retries: int = 4,
        backoff_s: float = 0.5,
        transport: httpx.AsyncBaseTransport | None = None,
    ) -> None:
        headers = {"Authorization": f"Bearer {api_key}"} if api_key else {}
        self._http = httpx.AsyncClient(
            base_url=base_url, headers=headers, timeout=timeout_s, transport=transport
        )
        self.retries, self.backoff_s = retries, backoff_s

    async def __aenter__(self) -> AsyncClient:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        await self._http.aclose()

    async def _request(self, method: str, path: str, **kwargs: Any) -> httpx.Response:
        attempt = 0
        while True:
            try:
                return _check(await self._http.request(method, path, **kwargs))
            except (httpx.HTTPError, LunarBeamError) as exc:  # the final ones are re-raised
                await asyncio.sleep(_retry_delay(exc, attempt, self.retries, self.backoff_s))
                attempt += 1

    async def submit(
        self,
        spec: dict | None = None,
        *,
        preset: str | None = None,
        overrides: dict | None = None,
        idempotency_key: str | None = None,
    ) -> str:
        headers = {"Idempotency-Key": idempotency_key or uuid.uuid4().hex}
        r = await self._request(
            "POST", "/v1/scenarios", json=_submission(spec, preset, overrides), headers=headers
        )
        return r.json()["id"]

    async def status(self, scenario_id: str) -> dict[str, Any]:
        return (await self._request("GET", f"/v1/scenarios/{scenario_id}")).json()

    async def wait(
        self,
        scenario_id: str,
        *,
        poll_s: float = 1.0,
        timeout_s: float | None = None,
        progress: bool = False,
    ) -> dict[str, Any]:
        waiter = _Waiter(progress, timeout_s)
        while not waiter.finished(status := await self.status(scenario_id)):
            await asyncio.sleep(poll_s)
        return status

    async def summary(self, scenario_id: str) -> dict[str, Any]:
        return (await self._request("GET", f"/v1/scenarios/{scenario_id}/summary")).json()

    async def timeseries(
        self,
        scenario_id: str,
        *,
        start: str | None = None,
        end: str | None = None,
        stride: int = 1,
        fields: list[str] | None = None,
    ) -> dict[str, np.ndarray]:
        r = await self._request(
            "GET",
            f"/v1/scenarios/{scenario_id}/timeseries",
            params=_query(start, end, stride, fields),
        )
        return _series(r.json())

    async def access(self, scenario_id: str) -> list[dict[str, Any]]:
        return (await self._request("GET", f"/v1/scenarios/{scenario_id}/access")).json()

    async def ephemeris(self, scenario_id: str, satellite: int) -> dict[str, Any]:
        path = f"/v1/scenarios/{scenario_id}/satellites/{satellite}/ephemeris"
        return _ephemeris((await self._request("GET", path)).json())

    async def oem(self, scenario_id: str, satellite: int) -> str:
        path = f"/v1/scenarios/{scenario_id}/satellites/{satellite}/ephemeris"
        return (await self._request("GET", path, params={"format": "oem"})).text

    async def delete(self, scenario_id: str) -> str:
        return (await self._request("DELETE", f"/v1/scenarios/{scenario_id}")).json()["outcome"]
