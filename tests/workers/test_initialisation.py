"""Drift-free deployment (mean_rate): against the study's osculating deployment."""

from __future__ import annotations

from datetime import UTC, datetime

import numpy as np

from workers.astro.forces.model import ForceModel
from workers.astro.propagation import IntegratorSettings, propagate
from workers.astro.time import SampleGrid
from workers.initialisation import _states, mean_rate_states
from workers.mission.constellation import study_layout
from workers.mission.formation import argument_of_latitude_rad, phase_deviation_deg

GM = 4902.8001224453001
MM = 1e-3
ELS = study_layout(4, np.pi / 2, [0.0], "MOON_J2000_EQ", 1837.4, 0.0, np.pi / 2, 0.0)
GRID = SampleGrid(datetime(2025, 1, 1, tzinfo=UTC), 60.0, 3 * 1440 + 1)  # three days


def _max_deviation_deg(states: np.ndarray, model: ForceModel) -> float:
    eph = propagate(states, GRID, model)
    u = argument_of_latitude_rad(eph.r_km, eph.v_km_s)
    return float(phase_deviation_deg(u, ELS.plane, ELS.ta_rad + ELS.argp_rad)[0].max())


def test_mean_rate_cuts_phase_deviation_tenfold_over_three_days():
    model = ForceModel(degree=30, order=30)
    tuned = mean_rate_states(ELS, [0, 1, 2, 3], GRID, model, GM, IntegratorSettings())
    osculating = _states(ELS, ELS.a_km, np.arange(4), GM, GRID.start_tdb_s)
    before = _max_deviation_deg(osculating, model)
    after = _max_deviation_deg(tuned.states, model)
    assert before > 1.0  # degrees: the study's deployment disperses
    assert after * 10.0 <= before
    assert np.all(np.abs(tuned.rate_mismatch_rad_s) < 1e-11)


def test_two_body_needs_no_adjustment():
    model = ForceModel(degree=0, order=0, third_bodies=(), srp=False)
    tuned = mean_rate_states(ELS, [0, 1, 2, 3], GRID, model, GM, IntegratorSettings())
    assert np.all(np.abs(tuned.adjustment_m) <= 1.0 * MM)
