"""Cold start: the first scenario after a fresh install, against the same scenario warm.

Each mode starts from an empty kernel cache (a new ``LUNARBEAM_NUMBA_CACHE_BASE``) and a new
SQLite database, starts ``lunarbeam serve`` (embedded cluster, default settings) and waits
until it serves, then times a one-day ``paper-40-quad`` (1,441 samples, degree 100) from POST
to succeeded (cold), then a second one with the epoch an hour later (propagated again, kernels
loaded: warm), and prints both and their ratio (target ≤ 3).

* ``install`` — as ``make run`` on a fresh machine: ``lunarbeam compile`` first (timed: the
  install step), then the server;
* ``background`` — no install step: the workers compile when the server starts
  (``/readyz`` says ``kernels: compiling`` meanwhile);
* a second ``lunarbeam compile`` process on the compiled folder: how long loading takes.

    .venv/bin/python benchmarks/cold_start.py [--modes install background]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.processes import free_port, lunarbeam_env, start, stop, wait_until_serving

DAY = {"preset": "paper-40-quad", "overrides": {"samples": 1441, "name": "one day"}}
LATER = {
    "preset": "paper-40-quad",
    "overrides": {**DAY["overrides"], "epoch": "2025-01-01T01:00:00Z"},
}


def served_s(base: str, body: dict, timeout: float = 900.0) -> float:
    t0 = time.perf_counter()
    sid = httpx.post(f"{base}/v1/scenarios", json=body).json()["id"]
    deadline = time.monotonic() + timeout
    while (status := httpx.get(f"{base}/v1/scenarios/{sid}").json()["status"]) in (
        "queued",
        "running",
    ):
        if time.monotonic() > deadline:
            raise TimeoutError(f"scenario {sid} still {status} after {timeout} s")
        time.sleep(0.2)
    assert status == "succeeded", status
    return time.perf_counter() - t0


def compile_s(env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "service.cli", "compile"], env=env, check=True, capture_output=True
    )
    return time.perf_counter() - t0


def run(mode: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = lunarbeam_env(
            f"sqlite:///{tmp}/cold.db",
            LUNARBEAM_NUMBA_CACHE_BASE=f"{tmp}/numba",
            LUNARBEAM_BATCH_SATELLITES="40",
        )
        if mode == "install":
            print(f"install: lunarbeam compile {compile_s(env):.1f} s")
        port = free_port()
        server = start(["serve", "--port", str(port)], env)
        base = f"http://127.0.0.1:{port}"
        try:
            t0 = time.perf_counter()
            wait_until_serving(base, timeout=120.0)
            ready = httpx.get(f"{base}/readyz").json()
            print(f"{mode}: serving after {time.perf_counter() - t0:.1f} s, /readyz {ready}")
            cold = served_s(base, DAY)
            warm = served_s(base, LATER)
            print(
                f"{mode}: one-day paper-40-quad cold {cold:.1f} s, warm {warm:.1f} s, "
                f"ratio {cold / warm:.2f} (target ≤ 3)"
            )
        finally:
            stop(server)
        if mode == "install":
            print(f"a second process on the compiled folder: {compile_s(env):.1f} s")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--modes", nargs="+", default=["install", "background"])
    for mode in parser.parse_args().modes:
        run(mode)


if __name__ == "__main__":
    main()
