"""Pages as a person sees them, in headless Chromium against a live server (no internet):
the Swagger UI lists the operations from local assets, and the results page shows a
scenario's summary table and plots. Screenshots are kept in ``artifacts/``."""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.service.processes import serving_a_succeeded_scenario

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "artifacts"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--virtual-time-budget=15000",
]


@pytest.fixture(scope="module")
def live(tmp_path_factory) -> Iterator[dict[str, str]]:
    with serving_a_succeeded_scenario(tmp_path_factory.mktemp("pages")) as (base, sid):
        yield {"base": base, "id": sid}


def _chromium(*args: str, profile: Path) -> str:
    assert CHROMIUM, "Debian's chromium is required (make test installs it)"
    out = subprocess.run(
        [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return out.stdout


def _screenshot(url: str, name: str, profile: Path) -> Path:
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / name
    _chromium(f"--screenshot={shot}", "--window-size=1280,1600", url, profile=profile)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 20_000
    return shot


def test_docs_page_lists_operations_in_headless_chromium(live, tmp_path):
    dom = _chromium("--dump-dom", f"{live['base']}/docs", profile=tmp_path / "p1")
    assert "swagger-ui" in dom
    assert "opblock-summary-path" in dom  # the operations list rendered from /openapi.json
    assert "/v1/scenarios/{scenario_id}/timeseries" in dom
    assert "cdn." not in dom  # every asset from this server
    _screenshot(f"{live['base']}/docs", "docs.png", tmp_path / "p2")


def test_results_page_shows_the_summary_table_and_plots(live, tmp_path):
    page = f"{live['base']}/ui/scenarios/{live['id']}"
    dom = _chromium("--dump-dom", page, profile=tmp_path / "p1")
    assert '<table id="summary">' in dom and "mean power (W)" in dom
    assert "tracking" in dom and "fixed" in dom
    assert f"/v1/scenarios/{live['id']}/plots/power.png" in dom
    assert "format=oem" in dom and "format=csv" in dom
    index = _chromium("--dump-dom", f"{live['base']}/", profile=tmp_path / "p2")
    assert f"/ui/scenarios/{live['id']}" in index and "succeeded" in index
    _screenshot(page, "results.png", tmp_path / "p3")
