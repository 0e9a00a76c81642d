"""Several receivers through the whole analysis: a base at the pole and a rover on a traverse
each get their own summary, series, windows and schedule, never the same satellite at once;
one receiver in the list is the scenario of today; the optimal rule harvests at least what
greedy does in total, and the fair one serves its worst receiver at least as well."""

from __future__ import annotations

import numpy as np
import pytest

from service.submission import resolve_body
from workers.pipeline import run_scenario

BASE = {"name": "base", "lat_deg": -90.0, "lon_deg": 0.0}
ROVER = {
    "name": "rover",
    "elevation_mask_deg": 5.0,
    "panels": ["tracking"],
    "traverse": [
        {"time": "2025-01-01T00:00:00Z", "lat_deg": -89.0, "lon_deg": 30.0},
        {"time": "2025-01-01T06:00:00Z", "lat_deg": -87.0, "lon_deg": 60.0},
    ],
}


def _run(receivers: list[dict] | None, rule: str = "min_range"):
    overrides = {
        "samples": 360,
        "force_model": {"gravity": {"degree": 8, "order": 8}},
        "selection": {"rule": rule},
    }
    if receivers is not None:
        overrides["receivers"] = receivers
    return run_scenario(resolve_body({"preset": "paper-40-quad", "overrides": overrides}))[1]


@pytest.fixture(scope="module")
def runs():
    return {
        rule: _run([BASE, ROVER], rule)
        for rule in ("min_range", "max_total_power", "max_min_power")
    }


def test_each_receiver_has_its_results_and_no_satellite_beams_both(runs):
    result = runs["min_range"]
    summary = result.summary
    assert list(summary.receivers) == ["base", "rover"]
    assert summary.receivers["base"].access == summary.access  # the primary is the scenario's own
    assert list(summary.receivers["rover"].panels) == ["tracking"]
    base, rover = result.series["selected_satellite"], result.series["rover.selected_satellite"]
    both = (base > 0) & (rover > 0)
    assert both.any() and not np.any(base[both] == rover[both])
    assert summary.fleet.all_linked_rate == float(((base > 0) & (rover > 0)).mean())
    assert {w.get("receiver") for w in result.windows} == {None, "rover"}
    rover_plan = result.schedule["receivers"]["rover"]
    assert sum(i["samples"] for i in rover_plan["intervals"]) == int((rover > 0).sum())


def test_one_receiver_in_the_list_is_the_scenario_of_today():
    listed, alone = _run([BASE]), _run(None)
    assert listed.summary.access == alone.summary.access
    assert listed.summary.panels == alone.summary.panels
    np.testing.assert_array_equal(
        listed.series["selected_satellite"], alone.series["selected_satellite"]
    )


def test_the_rules_trade_total_power_against_fairness(runs):
    def total(result) -> float:
        return sum(
            r.panels["tracking"].mean_harvested_power_w for r in result.summary.receivers.values()
        )

    def worst(result) -> float:
        return min(
            r.panels["tracking"].mean_harvested_power_w for r in result.summary.receivers.values()
        )

    assert total(runs["max_total_power"]) >= total(runs["min_range"])
    assert worst(runs["max_min_power"]) >= worst(runs["min_range"]) - 1e-9
