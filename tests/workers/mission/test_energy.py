"""The rover battery on cases computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from workers.mission.energy import BatteryModel, simulate


def test_discharge_to_empty_then_charge_through_the_efficiency():
    # C = 100 Wh, load 60 W, 1-h samples. No beam for two hours: 100 → 40 → 0 (clipped);
    # then 160 W for two hours: surplus 100 W × 0.9 = 90 Wh per hour: 0 → 90 → 100 (full).
    model = BatteryModel(load_w=60.0, capacity_wh=100.0, initial_soc=1.0, charge_efficiency=0.9)
    power = np.array([0.0, 0.0, 160.0, 160.0, 0.0])
    got = simulate(power, model, 3600.0)
    # SOC at each sample is before that sample's power flows.
    assert got.soc == pytest.approx([1.0, 0.4, 0.0, 0.9, 1.0])
    assert got.min_soc == 0.0
    assert got.minutes_at_empty == 60.0


def test_a_beam_that_covers_the_load_exactly_holds_the_charge():
    model = BatteryModel(load_w=50.0, capacity_wh=200.0, initial_soc=0.5)
    got = simulate(np.full(10, 50.0), model, 60.0)
    assert np.all(got.soc == 0.5) and got.minutes_at_empty == 0.0


def test_a_deficit_draws_without_the_charge_efficiency():
    # 30 W short for 90 min from 100 Wh: 100 − 30·1.5 = 55 Wh; η applies only to charging.
    model = BatteryModel(load_w=80.0, capacity_wh=100.0, charge_efficiency=0.5)
    got = simulate(np.full(91, 50.0), model, 60.0)
    assert got.soc[-1] == pytest.approx(0.55)
