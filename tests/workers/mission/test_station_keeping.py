"""The first-order station-keeping Δv on cases computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from workers.astro.constants import R_MOON_MEAN_KM
from workers.mission.station_keeping import delta_v_m_s

GM = 4902.8001224453
A_KM = R_MOON_MEAN_KM + 100.0
DAY = 86400.0


def test_phase_drift_beyond_the_tolerance_costs_a_over_three_times_the_rate_error():
    # Two satellites of one plane differ by 2e-8 rad/s: each is 1e-8 rad/s from the plane
    # mean and drifts 1e-8 × 27 d = 0.0233 rad (1.3°) past a 0.01° tolerance: both correct.
    rates = np.array([1.0e-3 + 1e-8, 1.0e-3 - 1e-8])
    radius = np.full(2, A_KM)
    phase, altitude = delta_v_m_s(27 * DAY, rates, radius, radius, np.array([0, 0]), GM, 0.01, 50.0)
    assert phase == pytest.approx(np.full(2, A_KM / 3.0 * 1e-8 * 1000.0))
    assert np.all(altitude == 0.0)


def test_within_the_tolerance_or_alone_in_its_plane_nothing_is_needed():
    rates = np.array([1.0e-3 + 1e-8, 1.0e-3 - 1e-8, 2.0e-3])
    radius = np.full(3, A_KM)
    parts = delta_v_m_s(DAY, rates, radius, radius, np.array([0, 0, 1]), GM, 1.0, 50.0)
    assert np.all(np.array(parts) == 0.0)


def test_a_low_pass_costs_a_quarter_of_n_times_the_altitude_deficit():
    radius = np.array([[A_KM, R_MOON_MEAN_KM + 40.0, A_KM]])  # dips to 40 km, floor 50 km
    a = radius.mean(axis=1)
    low = radius.min(axis=1)
    phase, altitude = delta_v_m_s(DAY, np.array([1e-3]), a, low, np.array([0]), GM, 1.0, 50.0)
    a = a[0]
    assert altitude[0] == pytest.approx(np.sqrt(GM / a**3) / 4.0 * 10.0 * 1000.0)
    assert phase[0] == 0.0
