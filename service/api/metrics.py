"""Prometheus metrics: requests, latency, queue depth, task durations."""

from __future__ import annotations

import time

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram
from starlette.middleware.base import BaseHTTPMiddleware
from starlette.requests import Request
from starlette.responses import Response

__all__ = ["Metrics"]


class Metrics:
    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        self.requests = Counter(
            "lunarbeam_http_requests_total",
            "HTTP requests",
            ["method", "route", "status"],
            registry=self.registry,
        )
        self.latency = Histogram(
            "lunarbeam_http_request_seconds",
            "HTTP request latency",
            ["method", "route"],
            registry=self.registry,
            buckets=(0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5),
        )
        self.queue_depth = Gauge(
            "lunarbeam_queue_depth", "tasks waiting to be claimed", registry=self.registry
        )
        self.task_seconds = Gauge(
            "lunarbeam_task_seconds_mean",
            "mean duration of finished tasks, by kind",
            ["kind"],
            registry=self.registry,
        )

    def middleware(self) -> type[BaseHTTPMiddleware]:
        metrics = self

        class _Middleware(BaseHTTPMiddleware):
            async def dispatch(self, request: Request, call_next) -> Response:
                started = time.perf_counter()
                response = await call_next(request)
                route = request.scope.get("route")
                path = getattr(route, "path", "unmatched")
                metrics.requests.labels(request.method, path, str(response.status_code)).inc()
                metrics.latency.labels(request.method, path).observe(time.perf_counter() - started)
                return response

        return _Middleware
