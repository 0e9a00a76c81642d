"""Plots: valid PNG/SVG of the expected size, different when the data differ, refusals."""

from __future__ import annotations

import struct

from tests.service.conftest import small_scenario
from tests.service.running import run_until_idle


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_every_plot_is_a_valid_png_and_svg_of_1200_by_600(client, settings):
    body = small_scenario()
    body["overrides"]["battery"] = {"load_w": 150.0, "capacity_wh": 200.0, "initial_soc": 0.5}
    sid = client.post("/v1/scenarios", json=body).json()["id"]
    run_until_idle(settings)
    for name in ("power", "visibility", "access", "soc"):
        png = client.get(f"/v1/scenarios/{sid}/plots/{name}.png")
        assert png.status_code == 200 and png.headers["content-type"] == "image/png", name
        assert _png_size(png.content) == (1200, 600)
        svg = client.get(f"/v1/scenarios/{sid}/plots/{name}.svg")
        assert svg.headers["content-type"] == "image/svg+xml"
        assert b"<svg" in svg.content and b'width="864pt"' in svg.content  # 12 in at 72 pt/in


def test_plots_change_with_the_window_and_refuse_what_does_not_exist(client, settings):
    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    run_until_idle(settings)
    url = f"/v1/scenarios/{sid}/plots/power.svg"
    first = client.get(url, params={"end": "2025-01-01T00:59:00Z"}).content
    second = client.get(url, params={"start": "2025-01-01T01:00:00Z"}).content
    assert first != second
    assert client.get(f"/v1/scenarios/{sid}/plots/soc.png").status_code == 404  # no battery
    assert client.get(f"/v1/scenarios/{sid}/plots/heatmap.png").status_code == 404
    assert client.get(f"/v1/scenarios/{sid}/plots/power.gif").status_code == 404
