"""Service benchmark on loopback: time-series endpoint latency and status polling under load.

Starts ``lunarbeam serve`` (SQLite, one embedded worker) on a free port, runs a full-length
scenario (39,360 samples, 40 satellites; degree 8 gravity so that it is ready quickly: the
endpoints do not depend on the physics), then prints

* one day of the time series (1,440 samples, all fields) as JSON: p50/p99 over 200 requests;
* the whole series (39,360 samples, all fields) as JSON: median and max of 10 requests;
* 50 concurrent clients polling the scenario's status for 30 s, each every 0.5 s (a polling
  client's pace, started out of phase), then as fast as they can (the server's capacity):
  requests, errors, p50/p99. The clients share the machine's two cores with the server.

Every request goes to 127.0.0.1 and every loop is bounded in count and time.

    .venv/bin/python benchmarks/service.py [--poll-seconds 30] [--clients 50] [--interval 0.5]
"""

from __future__ import annotations

import argparse
import asyncio
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.processes import serving_the_full_window


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


async def _poll(
    url: str, clients: int, seconds: float, interval: float
) -> tuple[int, int, list[float]]:
    latencies: list[float] = []
    errors = 0
    deadline = time.monotonic() + seconds
    async with httpx.AsyncClient(timeout=10.0, limits=httpx.Limits(max_connections=clients)) as c:

        async def one(seed: int) -> None:
            nonlocal errors
            rng = random.Random(seed)
            if interval:  # clients start out of phase, as independent pollers do
                await asyncio.sleep(rng.uniform(0.0, interval))
            while time.monotonic() < deadline:
                t0 = time.perf_counter()
                try:
                    r = await c.get(url)
                    if r.status_code != 200:
                        errors += 1
                except httpx.HTTPError:
                    errors += 1
                latencies.append(time.perf_counter() - t0)
                if interval:
                    await asyncio.sleep(interval * rng.uniform(0.8, 1.2))

        await asyncio.gather(*(one(k) for k in range(clients)))
    return len(latencies), errors, latencies


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--poll-seconds", type=float, default=30.0)
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--interval", type=float, default=0.5, help="pause between polls, s")
    args = parser.parse_args()
    with (
        tempfile.TemporaryDirectory() as tmp,
        serving_the_full_window(Path(tmp)) as (base, sid),
    ):
        status_url = f"{base}/v1/scenarios/{sid}"
        with httpx.Client(base_url=base, timeout=30.0) as client:
            day = []
            for k in range(200):
                start_t = f"2025-01-{1 + k % 27:02d}T00:00:00Z"
                end_t = f"2025-01-{1 + k % 27:02d}T23:59:00Z"
                t0 = time.perf_counter()
                r = client.get(
                    f"/v1/scenarios/{sid}/timeseries", params={"start": start_t, "end": end_t}
                )
                day.append(time.perf_counter() - t0)
                assert len(r.json()["time"]) == 1440
            full = []
            for _ in range(10):
                t0 = time.perf_counter()
                r = client.get(f"/v1/scenarios/{sid}/timeseries")
                full.append(time.perf_counter() - t0)
                assert len(r.json()["time"]) == 39360
        print(
            f"timeseries, one day (1440 samples, all fields): p50 "
            f"{_percentile(day, 0.5) * 1000:.1f} ms, p99 {_percentile(day, 0.99) * 1000:.1f} ms"
        )
        print(
            f"timeseries, whole window (39360 samples, all fields): median "
            f"{statistics.median(full) * 1000:.0f} ms, max {max(full) * 1000:.0f} ms "
            f"({len(r.content) / 1e6:.1f} MB)"
        )
        for interval in (args.interval, 0.0):
            count, errors, lat = asyncio.run(
                _poll(status_url, args.clients, args.poll_seconds, interval)
            )
            how = f"each every {interval:g} s" if interval else "closed loop, no pause"
            print(
                f"status polling, {args.clients} clients ({how}) for "
                f"{args.poll_seconds:.0f} s: {count} requests "
                f"({count / args.poll_seconds:.0f}/s), {errors} errors, p50 "
                f"{_percentile(lat, 0.5) * 1000:.1f} ms, "
                f"p99 {_percentile(lat, 0.99) * 1000:.1f} ms"
            )


if __name__ == "__main__":
    main()
