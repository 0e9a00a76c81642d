"""Results-page benchmark: time to the first chart and to a zoom for the full 39,360-sample
window, measured in headless Chromium, and the bytes the page transfers.

Starts ``lunarbeam serve`` (SQLite, one embedded worker), runs the full-window
``paper-40-quad`` at degree 8 (the page does not depend on the physics), then opens its page
``--repeat`` times in a fresh browser context (cold cache) and prints, best and median:

* first chart: from the page's script start to the first chart drawn with data (the script
  fetches the series envelope and the timeline in parallel); the navigation-to-ready time too;
* zoom: a drag over the first chart, from the gesture to every chart redrawn with the finer
  envelope of the new range (one request; includes the 60 ms the page waits for a gesture to
  settle);
* bytes: the sum of the response bodies (and of what went over the wire: no compression).

    .venv/bin/python benchmarks/page.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.processes import serving_the_full_window


def _one(browser, url: str) -> dict[str, float]:
    context = browser.new_context(viewport={"width": 1280, "height": 1000})
    page = context.new_page()
    sizes: list[int] = []
    page.on("response", lambda r: sizes.append(len(r.body())) if r.ok else None)
    page.goto(url)
    page.wait_for_selector("#scenario[data-ready=true]", timeout=60_000)
    timings = page.evaluate("window.lunarbeam.timings")
    over = page.locator(".u-over").first.bounding_box()
    page.mouse.move(over["x"] + over["width"] * 0.40, over["y"] + 20)
    page.mouse.down()
    page.mouse.move(over["x"] + over["width"] * 0.45, over["y"] + 20, steps=4)
    page.mouse.up()
    deadline = time.monotonic() + 30
    while page.evaluate("window.lunarbeam.timings.zoomMs") is None:
        assert time.monotonic() < deadline, "the zoom never finished"
        time.sleep(0.02)
    zoom = page.evaluate("window.lunarbeam.timings")
    context.close()
    return {
        "first_chart_ms": timings["firstChartMs"],
        "ready_ms": timings["sinceNavigationMs"],
        "zoom_ms": zoom["zoomMs"],
        "bucket": zoom["zoomBucketSamples"],
        "bytes": sum(sizes),
        "requests": len(sizes),
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    with (
        tempfile.TemporaryDirectory() as tmp,
        serving_the_full_window(Path(tmp)) as (base, sid),
        sync_playwright() as p,
    ):
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        runs = [_one(browser, f"{base}/ui/scenarios/{sid}") for _ in range(args.repeat)]
        browser.close()

    def figure(key: str) -> str:
        values = [r[key] for r in runs]
        return f"best {min(values):.0f} ms, median {statistics.median(values):.0f} ms"

    print(f"results page, 40 satellites x 39360 samples ({args.repeat} cold loads):")
    print(f"  first chart after the script starts: {figure('first_chart_ms')}")
    print(f"  navigation to every chart and the timeline drawn: {figure('ready_ms')}")
    print(f"  zoom (drag, then the refined range drawn): {figure('zoom_ms')}; "
          f"{runs[0]['bucket']} sample(s) per bucket after it")  # fmt: skip
    print(f"  transferred: {runs[0]['bytes'] / 1e3:.0f} kB in {runs[0]['requests']} responses")


if __name__ == "__main__":
    main()
