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
from collections.abc import Callable, Iterator
from dataclasses import dataclass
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


@dataclass(frozen=True)
class _Call:
    """One request of the API and how to read its answer (shared by both clients)."""

    method: str
    path: str
    decode: Callable[[httpx.Response], Any]
    params: dict[str, Any] | None = None
    body: Any = None
    headers: dict[str, str] | None = None


def _json(r: httpx.Response) -> Any:
    return r.json()


def _scenario(sid: str, tail: str = "") -> str:
    return f"/v1/scenarios/{sid}{tail}"


def _submit_call(
    spec: dict | None, preset: str | None, overrides: dict | None, idempotency_key: str | None
) -> _Call:
    return _Call(
        "POST",
        "/v1/scenarios",
        lambda r: r.json()["id"],
        body=_submission(spec, preset, overrides),
        headers={"Idempotency-Key": idempotency_key or uuid.uuid4().hex},
    )


def _status_call(sid: str) -> _Call:
    return _Call("GET", _scenario(sid), _json)


def _summary_call(sid: str) -> _Call:
    return _Call("GET", _scenario(sid, "/summary"), _json)


def _timeseries_call(
    sid: str, start: str | None, end: str | None, stride: int, fields: list[str] | None
) -> _Call:
    return _Call(
        "GET",
        _scenario(sid, "/timeseries"),
        lambda r: _series(r.json()),
        params=_query(start, end, stride, fields),
    )


def _access_call(sid: str) -> _Call:
    return _Call("GET", _scenario(sid, "/access"), _json)


def _ephemeris_call(sid: str, n: int) -> _Call:
    return _Call(
        "GET", _scenario(sid, f"/satellites/{n}/ephemeris"), lambda r: _ephemeris(r.json())
    )


def _oem_call(sid: str, n: int) -> _Call:
    return _Call(
        "GET",
        _scenario(sid, f"/satellites/{n}/ephemeris"),
        lambda r: r.text,
        params={"format": "oem"},
    )


def _delete_call(sid: str) -> _Call:
    return _Call("DELETE", _scenario(sid), lambda r: r.json()["outcome"])


class _Base:
    def __init__(self, retries: int, backoff_s: float) -> None:
        self.retries, self.backoff_s = retries, backoff_s

    @staticmethod
    def _headers(api_key: str | None) -> dict[str, str]:
        return {"Authorization": f"Bearer {api_key}"} if api_key else {}


class Client(_Base):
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
        super().__init__(retries, backoff_s)
        self._http = httpx.Client(
            base_url=base_url,
            headers=self._headers(api_key),
            timeout=timeout_s,
            transport=transport,
        )

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._http.close()

    def _run(self, call: _Call) -> Any:
        attempt = 0
        while True:
            try:
                return call.decode(
                    _check(
                        self._http.request(
                            call.method,
                            call.path,
                            params=call.params,
                            json=call.body,
                            headers=call.headers,
                        )
                    )
                )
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
        return self._run(_submit_call(spec, preset, overrides, idempotency_key))

    def status(self, scenario_id: str) -> dict[str, Any]:
        return self._run(_status_call(scenario_id))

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
        return self._run(_summary_call(scenario_id))

    def timeseries(
        self,
        scenario_id: str,
        *,
        start: str | None = None,
        end: str | None = None,
        stride: int = 1,
        fields: list[str] | None = None,
    ) -> dict[str, np.ndarray]:
        """Columns as numpy arrays, ``time`` as datetime64[ms] (UTC)."""
        return self._run(_timeseries_call(scenario_id, start, end, stride, fields))

    def access(self, scenario_id: str) -> list[dict[str, Any]]:
        return self._run(_access_call(scenario_id))

    def ephemeris(self, scenario_id: str, satellite: int) -> dict[str, Any]:
        return self._run(_ephemeris_call(scenario_id, satellite))

    def oem(self, scenario_id: str, satellite: int) -> str:
        return self._run(_oem_call(scenario_id, satellite))

    def delete(self, scenario_id: str) -> str:
        return self._run(_delete_call(scenario_id))

    def scenarios(self, status: str | None = None) -> Iterator[dict[str, Any]]:
        """Every scenario, newest first, following the cursors."""
        params: dict[str, Any] = {"limit": 200, **({"status": status} if status else {})}
        while True:
            page = self._run(_Call("GET", "/v1/scenarios", _json, params=dict(params)))
            yield from page["data"]
            if not page["next_cursor"]:
                return
            params["cursor"] = page["next_cursor"]


class AsyncClient(_Base):
    """Asynchronous twin of :class:`Client`: the same requests (``_Call``), awaited."""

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
        super().__init__(retries, backoff_s)
        self._http = httpx.AsyncClient(
            base_url=base_url,
            headers=self._headers(api_key),
            timeout=timeout_s,
            transport=transport,
        )

    async def __aenter__(self) -> AsyncClient:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self._http.aclose()

    async def _run(self, call: _Call) -> Any:
        attempt = 0
        while True:
            try:
                return call.decode(
                    _check(
                        await self._http.request(
                            call.method,
                            call.path,
                            params=call.params,
                            json=call.body,
                            headers=call.headers,
                        )
                    )
                )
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
        return await self._run(_submit_call(spec, preset, overrides, idempotency_key))

    async def status(self, scenario_id: str) -> dict[str, Any]:
        return await self._run(_status_call(scenario_id))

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
        return await self._run(_summary_call(scenario_id))

    async def timeseries(
        self,
        scenario_id: str,
        *,
        start: str | None = None,
        end: str | None = None,
        stride: int = 1,
        fields: list[str] | None = None,
    ) -> dict[str, np.ndarray]:
        return await self._run(_timeseries_call(scenario_id, start, end, stride, fields))

    async def access(self, scenario_id: str) -> list[dict[str, Any]]:
        return await self._run(_access_call(scenario_id))

    async def ephemeris(self, scenario_id: str, satellite: int) -> dict[str, Any]:
        return await self._run(_ephemeris_call(scenario_id, satellite))

    async def oem(self, scenario_id: str, satellite: int) -> str:
        return await self._run(_oem_call(scenario_id, satellite))

    async def delete(self, scenario_id: str) -> str:
        return await self._run(_delete_call(scenario_id))
