"""The summary metrics on cases computed by hand (docs/metrics.md)."""

from __future__ import annotations

import numpy as np
import pytest

from workers.mission.metrics import access_summary, longest_run, panel_summary

LINKED = np.array([True, True, False, False, False, True, False, True, True, True])


def test_access_of_a_hand_made_mask():
    # 6 of 10 samples linked at 60 s: 4 lost minutes, the longest gap 3 samples.
    assert access_summary(LINKED, 60.0) == {
        "accessible_samples": 6,
        "access_rate": 0.6,
        "los_loss_minutes": 4.0,
        "longest_outage_minutes": 3.0,
    }


def test_longest_run_at_the_edges_and_of_nothing():
    assert longest_run(np.array([True, True, False, True])) == 2
    assert longest_run(np.array([False, True, True, True])) == 3
    assert longest_run(np.zeros(5, dtype=bool)) == 0


def test_panel_metrics_average_over_every_sample():
    # P_H = 300 W on the 6 linked samples of 1000 W transmitted, 0 elsewhere, at 60 s:
    # mean 180 W, ζ̄ = 0.18, linked ζ 0.3 … 0.3 except one 0.1 sample, energy = ΣP·Δt.
    power = np.where(LINKED, 300.0, 0.0)
    power[0] = 100.0
    got = panel_summary(power, LINKED, 1000.0, 60.0)
    assert got["mean_harvested_power_w"] == pytest.approx((5 * 300.0 + 100.0) / 10)
    assert got["mean_efficiency"] == pytest.approx(0.16)
    assert got["min_efficiency_linked"] == pytest.approx(0.1)
    assert got["max_efficiency_linked"] == pytest.approx(0.3)
    assert got["energy_wh"] == pytest.approx(1600.0 * 60.0 / 3600.0)


def test_panel_metrics_when_never_linked_are_zero():
    got = panel_summary(np.zeros(4), np.zeros(4, dtype=bool), 1000.0, 60.0)
    assert got == {
        "mean_harvested_power_w": 0.0,
        "mean_efficiency": 0.0,
        "min_efficiency_linked": 0.0,
        "max_efficiency_linked": 0.0,
        "energy_wh": 0.0,
    }
