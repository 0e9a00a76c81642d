"""Exports benchmark: the study's ``paper-40-quad`` over the full window (39,360 samples,
40 satellites; gravity degree ``--degree``, 100 as the study by default: the exports' sizes
and times do not depend on it, so a lower degree measures them sooner) served by
``lunarbeam serve`` (SQLite, one embedded worker), then its SPK kernel, every satellite's
OEM, the CZML scene and the bundle fetched one after another: size and time of each, and
the API process's peak resident memory above its level before each request (sampled every
10 ms from /proc).

    .venv/bin/python benchmarks/exports.py [--samples N] [--degree D]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.processes import live_server


def _server_pid(port: int) -> int:
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                args = (entry / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if b"serve" in args and str(port).encode() in args:
                return int(entry.name)
    raise RuntimeError(f"no lunarbeam serve on port {port}")


def _rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def _timed_get(http: httpx.Client, url: str, pid: int) -> tuple[int, float, float]:
    """Bytes, seconds, and the peak RSS above the level before (MiB) of one GET."""
    before, peak, done = _rss_mib(pid), [0.0], threading.Event()

    def sample() -> None:
        while not done.is_set():
            peak[0] = max(peak[0], _rss_mib(pid))
            time.sleep(0.01)

    sampler = threading.Thread(target=sample)
    sampler.start()
    t0 = time.perf_counter()
    r = http.get(url)
    elapsed = time.perf_counter() - t0
    done.set()
    sampler.join()
    r.raise_for_status()
    return len(r.content), elapsed, max(0.0, peak[0] - before)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=39360)
    parser.add_argument("--degree", type=int, default=100)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        url = f"sqlite:///{Path(folder) / 'exports.db'}"
        with live_server(url, LUNARBEAM_EMBEDDED_WORKERS="1") as base:
            pid = _server_pid(int(base.rsplit(":", 1)[1]))
            with httpx.Client(base_url=base, timeout=1800) as http:
                gravity = {"degree": args.degree, "order": args.degree}
                body = {
                    "preset": "paper-40-quad",
                    "overrides": {"samples": args.samples, "force_model": {"gravity": gravity}},
                }
                sid = http.post("/v1/scenarios", json=body).json()["id"]
                t0 = time.perf_counter()
                while http.get(f"/v1/scenarios/{sid}").json()["status"] not in (
                    "succeeded",
                    "failed",
                ):
                    time.sleep(2)
                print(
                    f"paper-40-quad, {args.samples} samples: served in "
                    f"{time.perf_counter() - t0:.0f} s"
                )
                root = f"/v1/scenarios/{sid}"
                size, seconds, peak = _timed_get(http, f"{root}/ephemeris.bsp", pid)
                print(f"SPK kernel: {size / 1e6:.1f} MB in {seconds:.2f} s, peak +{peak:.0f} MiB")
                total, t_oem, peak = 0, 0.0, 0.0
                for n in range(1, 41):
                    size, seconds, p = _timed_get(
                        http, f"{root}/satellites/{n}/ephemeris?format=oem", pid
                    )
                    total, t_oem, peak = total + size, t_oem + seconds, max(peak, p)
                print(
                    f"OEM, 40 files: {total / 1e6:.1f} MB in {t_oem:.2f} s "
                    f"({total / 40e6:.2f} MB each), peak +{peak:.0f} MiB"
                )
                size, seconds, peak = _timed_get(http, f"{root}/scene.czml", pid)
                print(f"CZML scene: {size / 1e6:.1f} MB in {seconds:.2f} s, peak +{peak:.0f} MiB")
                size, seconds, peak = _timed_get(http, f"{root}/bundle.zip", pid)
                print(f"bundle.zip: {size / 1e6:.1f} MB in {seconds:.2f} s, peak +{peak:.0f} MiB")


if __name__ == "__main__":
    main()
