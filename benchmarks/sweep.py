"""Sweep benchmark: a 20-point link-only sweep on ``paper-40-quad`` once its propagation is
done (target < 10 s), against a live ``lunarbeam serve`` (SQLite, two embedded workers of one
thread, propagation tasks of 20 satellites).

First the preset itself runs (full propagation, about a minute); then a sweep of transmit
power × telescope aperture (5 × 4 points) is posted and timed until its table is complete.
Every scenario of the sweep reuses the cached ephemerides: only analyses run.

    .venv/bin/python benchmarks/sweep.py
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.processes import live_server, wait_for


def main() -> None:
    with (
        tempfile.TemporaryDirectory() as tmp,
        live_server(
            f"sqlite:///{tmp}/sweep.db",
            LUNARBEAM_EMBEDDED_WORKERS="2",
            LUNARBEAM_WORKER_THREADS="1",
            LUNARBEAM_BATCH_SATELLITES="20",  # one task of 20 per worker (the tests' 2 is tiny)
        ) as base,
    ):
        with httpx.Client(base_url=base, timeout=60.0) as client:
            t0 = time.perf_counter()
            sid = client.post("/v1/scenarios", json={"preset": "paper-40-quad"}).json()["id"]
            wait_for(
                lambda: client.get(f"/v1/scenarios/{sid}").json()["status"] == "succeeded",
                900,
                "the first propagation",
            )
            print(f"paper-40-quad propagated and analysed: {time.perf_counter() - t0:.1f} s")
            grid = {
                "link.transmit_power_w": [250.0, 500.0, 1000.0, 2000.0, 4000.0],
                "link.tx_aperture_m": [0.15, 0.2, 0.3, 0.5],
            }
            t0 = time.perf_counter()
            sweep = client.post(
                "/v1/sweeps", json={"base": {"preset": "paper-40-quad"}, "grid": grid}
            ).json()["id"]
            wait_for(
                lambda: client.get(f"/v1/sweeps/{sweep}").json()["status"] == "succeeded",
                600,
                "the sweep",
            )
            wall = time.perf_counter() - t0
            table = client.get(f"/v1/sweeps/{sweep}").json()
        print(
            f"20-point link-only sweep after the propagation: {wall:.1f} s "
            f"({len(table['points'])} points, all {table['status']})"
        )


if __name__ == "__main__":
    main()
