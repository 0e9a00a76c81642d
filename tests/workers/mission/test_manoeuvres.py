"""Station keeping flown, on cases with a hand-checkable answer (two-body motion)."""

from __future__ import annotations

import numpy as np
import pytest

from workers.astro.constants import R_MOON_MEAN_KM
from workers.astro.elements import cartesian_from_elements, elements_from_cartesian
from workers.astro.forces.model import ForceModel
from workers.astro.gravity_field import load_field
from workers.astro.propagation import propagate
from workers.astro.time import SampleGrid, parse_utc
from workers.mission.manoeuvres import ALTITUDE, PHASE, RETURN_DAYS, StationKeeper

GM = load_field("GRGM1200A", 0).gm_km3_s2
EPOCH = parse_utc("2025-01-01T00:00:00Z")
TWO_BODY = ForceModel(degree=0, order=0, third_bodies=(), srp=False)
A_KM = R_MOON_MEAN_KM + 100.0
PERIOD_S = 2 * np.pi * np.sqrt(A_KM**3 / GM)


def _states(elements: list[tuple[float, float, float]]) -> np.ndarray:
    """(a km, e, argument of latitude deg) → polar states at the epoch."""
    return np.array(
        [
            np.hstack(cartesian_from_elements(a, e, np.pi / 2, 0.0, 0.0, np.radians(u), GM))
            for a, e, u in elements
        ]
    ).reshape(len(elements), 6)


def _keeper(plane, samples, tolerance_deg=1.0, min_altitude_km=30.0, margin_km=10.0):
    return StationKeeper(
        np.array(plane), 60.0, samples, PERIOD_S, GM, tolerance_deg, min_altitude_km, margin_km
    )


def test_a_two_body_formation_flies_no_manoeuvre():
    grid = SampleGrid(EPOCH, 60.0, 20 * 1440)
    states = _states([(A_KM, 0.0, u) for u in (0.0, 90.0, 180.0, 270.0)])
    flown = propagate(states, grid, TWO_BODY, controller=_keeper([0, 0, 1, 1], grid.samples))
    plain = propagate(states, grid, TWO_BODY)
    assert flown.burns == ()
    np.testing.assert_array_equal(flown.r_km, plain.r_km)


def test_a_rate_bias_is_corrected_once_at_its_first_order_cost():
    # Two satellites of one plane 50 m apart in a: each is ±δn/2 from the plane mean,
    # δn = (3/2)(n/a)·0.05 km, and leaves ±1.5° after ≈ 17 days (the trend is judged on
    # 14 days). The first-order model nulls each one's rate, (a/3)·δn/2 per satellite, and
    # adds the rate that takes it back to its slot in 30 days.
    days, tolerance = 60, 1.5
    grid = SampleGrid(EPOCH, 60.0, days * 1440 + 1)
    states = _states([(A_KM + 0.025, 0.0, 0.0), (A_KM - 0.025, 0.0, 180.0)])
    keeper = _keeper([0, 0], grid.samples, tolerance_deg=tolerance)
    eph = propagate(states, grid, TWO_BODY, controller=keeper)
    n = np.sqrt(GM / A_KM**3)
    bias = 1.5 * n / A_KM * 0.05
    assert [b.reason for b in eph.burns] == [PHASE] * 4  # one pair each
    for k in (0, 1):
        pair = [b for b in eph.burns if b.satellite == k]
        dv = sum(np.linalg.norm(b.dv_km_s) for b in pair)
        crossed_s = pair[0].sample * 60.0
        back = bias / 2 * crossed_s / (RETURN_DAYS * 86400.0)  # φ then, over 30 days
        assert dv == pytest.approx(A_KM / 3.0 * (bias / 2 + back), rel=0.05)
        assert np.degrees(bias / 2 * crossed_s) == pytest.approx(tolerance, abs=0.05)
        assert pair[1].sample - pair[0].sample == round(PERIOD_S / 2 / 60.0)
        # the lower (faster) satellite climbs to slow down: prograde; the higher descends
        along = np.array(pair[0].dv_km_s) @ eph.v_km_s[k, pair[0].sample]
        assert (along > 0) == (k == 1)
    # afterwards each drifts back through its slot at the return rate ±ů, a apart by
    # (2/3)(a/n)·2ů instead of the 50 m of the bias
    a_end = [elements_from_cartesian(eph.r_km[k, -1], eph.v_km_s[k, -1], GM).a_km for k in (0, 1)]
    back = np.radians(tolerance) / (RETURN_DAYS * 86400.0)
    assert a_end[1] - a_end[0] == pytest.approx(2.0 / 3.0 * A_KM / n * 2 * back, rel=0.1)
    u = np.unwrap(np.arctan2(eph.r_km[:, :, 2], eph.r_km[:, :, 0]), axis=1)
    phi = np.degrees((u[0] - u[0, 0]) - (u[1] - u[1, 0])) / 2
    assert np.abs(phi).max() < tolerance + 0.1


def test_a_low_periapsis_is_raised_to_the_margin_keeping_a():
    # e = 0.04: periapsis 1763.9 km, 26.5 km altitude, under Y = 30 km. One pair lifts it to
    # Y + H = 40 km and lowers the apoapsis as much: Δv ≈ (n/4)·13.5 km each (first order).
    grid = SampleGrid(EPOCH, 60.0, 2 * 1440 + 1)
    states = _states([(A_KM, 0.04, 0.0)])
    eph = propagate(states, grid, TWO_BODY, controller=_keeper([0], grid.samples))
    n = np.sqrt(GM / A_KM**3)
    assert [b.reason for b in eph.burns] == [ALTITUDE, ALTITUDE]
    first, second = eph.burns
    periapsis_alt = A_KM * 0.96 - R_MOON_MEAN_KM
    expected = n / 4.0 * (40.0 - periapsis_alt)
    for burn in eph.burns:
        assert np.linalg.norm(burn.dv_km_s) == pytest.approx(expected, rel=0.05)
    assert np.array(first.dv_km_s) @ eph.v_km_s[0, first.sample] > 0  # prograde at apoapsis
    assert np.array(second.dv_km_s) @ eph.v_km_s[0, second.sample] < 0
    after = elements_from_cartesian(eph.r_km[0, -1], eph.v_km_s[0, -1], GM)
    assert after.a_km == pytest.approx(A_KM, abs=0.1)
    assert after.a_km * (1 - after.e) - R_MOON_MEAN_KM == pytest.approx(40.0, abs=0.5)
    assert np.linalg.norm(eph.r_km[0, second.sample :], axis=1).min() > R_MOON_MEAN_KM + 39.0


def test_planes_drifting_apart_are_held_only_against_the_constellation():
    # two planes of two, 0.5 km apart in a: each plane's satellites keep their spacing, the
    # planes drift ±δn/2 against the constellation's mean
    grid = SampleGrid(EPOCH, 60.0, 20 * 1440 + 1)
    states = _states([(A_KM + 0.25, 0.0, 0.0), (A_KM + 0.25, 0.0, 180.0)])
    lower = _states([(A_KM - 0.25, 0.0, 90.0), (A_KM - 0.25, 0.0, 270.0)])
    lower[:, :3] = lower[:, [1, 0, 2]]  # the second plane: the orbit turned 90° about z
    lower[:, 3:] = lower[:, [4, 3, 5]]
    both = np.vstack([states, lower])
    by_plane = propagate(both, grid, TWO_BODY, controller=_keeper([0, 0, 1, 1], grid.samples))
    assert by_plane.burns == ()
    held = propagate(both, grid, TWO_BODY, controller=_keeper([0, 0, 0, 0], grid.samples))
    assert {b.satellite for b in held.burns} == {0, 1, 2, 3}
    assert {b.reason for b in held.burns} == {PHASE}
