"""The Swagger UI page renders with no internet: headless Chromium loads /docs from a live
server (assets served locally), the operations list appears, and a screenshot is kept in
``artifacts/docs.png``."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from tests.service.processes import free_port, lunarbeam_env, start, stop, wait_until_serving

ROOT = Path(__file__).resolve().parents[2]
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
def live_docs(tmp_path_factory):
    port = free_port()
    db = tmp_path_factory.mktemp("docs") / "docs.db"
    server = start(
        ["serve", "--port", str(port)],
        lunarbeam_env(f"sqlite:///{db}", LUNARBEAM_EMBEDDED_WORKERS="0"),
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_until_serving(base)
        yield base
    finally:
        stop(server)


def _chromium(*args: str, profile: Path) -> str:
    assert CHROMIUM, "Debian's chromium is required (make test installs it)"
    out = subprocess.run(
        [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return out.stdout


def test_docs_page_lists_operations_in_headless_chromium(live_docs, tmp_path):
    dom = _chromium("--dump-dom", f"{live_docs}/docs", profile=tmp_path / "p1")
    assert "swagger-ui" in dom
    assert "opblock-summary-path" in dom  # the operations list rendered from /openapi.json
    assert "/v1/scenarios/{scenario_id}/timeseries" in dom
    assert "cdn." not in dom  # every asset from this server
    artifacts = ROOT / "artifacts"
    artifacts.mkdir(exist_ok=True)
    shot = artifacts / "docs.png"
    _chromium(
        f"--screenshot={shot}",
        "--window-size=1280,1600",
        f"{live_docs}/docs",
        profile=tmp_path / "p2",
    )
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert shot.stat().st_size > 20_000
