"""Formation helpers against their numpy definitions."""

import numpy as np
import pytest

from workers.mission.formation import (
    FormationPass,
    argument_of_latitude_rad,
    mean_rate_of_u_rad_s,
    phase_deviation_deg,
    slot_deviation_deg,
    unwrapped_rad,
)


def test_unwrapped_equals_numpy_unwrap_bit_for_bit():
    rng = np.random.default_rng(3)
    steps = rng.normal(0.3, 1.6, (5, 20_000))  # many steps beyond π, both ways
    wrapped = np.mod(np.cumsum(steps, axis=1), 2 * np.pi) - np.pi
    assert np.array_equal(unwrapped_rad(wrapped), np.unwrap(wrapped, axis=-1))


def test_the_formation_pass_in_chunks_equals_the_whole_window_functions():
    # eight satellites in two planes, drifting at different rates with short-period wobble
    rng = np.random.default_rng(5)
    n, k = 5000, 8
    t = np.arange(n) * 60.0
    plane = np.repeat([0, 1], 4)
    nominal = np.tile(np.radians([0.0, 90.0, 180.0, 270.0]), 2)
    rate = 1e-3 * (1 + rng.normal(0, 1e-4, k))
    u = (
        nominal[:, None]
        + rate[:, None] * t
        + 1e-3 * np.sin(t / 700.0 + rng.uniform(0, 6, k)[:, None])
    )
    radius = 1837.4 + rng.normal(0, 1.0, (k, n))
    r = radius[:, :, None] * np.stack([np.cos(u), np.zeros_like(u), np.sin(u)], axis=-1)
    v = np.stack([-np.sin(u), np.zeros_like(u), np.cos(u)], axis=-1)  # polar, prograde
    seen = FormationPass(plane, nominal, t)
    for first in range(0, n, 777):
        seen.add(first, r[:, first : first + 777], v[:, first : first + 777])
    whole_u = argument_of_latitude_rad(r, v)
    deviation, by_plane = phase_deviation_deg(whole_u, plane, nominal)
    slot, slot_by_plane = slot_deviation_deg(whole_u, plane)
    np.testing.assert_allclose(seen.deviation_deg, deviation, atol=1e-9)
    np.testing.assert_allclose(seen.slot_deg, slot, atol=1e-9)
    assert seen.deviation_by_plane == pytest.approx(by_plane, abs=1e-9)
    assert seen.slot_by_plane == pytest.approx(slot_by_plane, abs=1e-9)
    np.testing.assert_allclose(seen.mean_rate_rad_s, mean_rate_of_u_rad_s(t, whole_u), rtol=1e-9)
    np.testing.assert_allclose(seen.mean_radius_km, radius.mean(axis=1), rtol=1e-12)
    np.testing.assert_allclose(seen.min_radius_km, radius.min(axis=1), rtol=1e-14)
