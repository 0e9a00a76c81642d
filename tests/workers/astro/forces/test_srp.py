import numpy as np
import pytest

from workers.astro.constants import AU_KM, R_MOON_MEAN_KM, SOLAR_PRESSURE_1AU_N_M2
from workers.astro.forces.shadow import sunlit_fraction
from workers.astro.forces.srp import acceleration_km_s2

SUN = np.array([AU_KM, 0.0, 0.0])
EARTH_FAR = np.array([0.0, 1e9, 0.0])


def test_sunlit_srp_against_cannonball_formula():
    r = np.array([[0.0, 1837.4, 0.0]])
    a = acceleration_km_s2(r, SUN, EARTH_FAR, 1.3, 2.0, 200.0)[0]
    expected = SOLAR_PRESSURE_1AU_N_M2 * 1.3 * 2.0 / 200.0 / 1000.0
    assert np.linalg.norm(a) == pytest.approx(expected, rel=1e-6)
    assert a[0] < 0  # pushed away from the Sun


def test_umbra_behind_the_moon_is_dark():
    assert acceleration_km_s2(np.array([[-1837.4, 0.0, 0.0]]), SUN, EARTH_FAR, 1.3, 2, 200)[
        0
    ] == pytest.approx([0, 0, 0])


def test_penumbra_is_partial_and_monotonic():
    # Just past the limb, moving out of the shadow cylinder: ν rises from 0 to 1.
    ys = np.linspace(R_MOON_MEAN_KM - 20, R_MOON_MEAN_KM + 20, 81)
    r = np.stack([np.full_like(ys, -1837.4), ys, np.zeros_like(ys)], 1)
    nu = sunlit_fraction(r, SUN, np.zeros(3), R_MOON_MEAN_KM, 695700.0)
    assert nu[0] == 0.0 and nu[-1] == 1.0
    assert np.all(np.diff(nu) >= -1e-12)
    assert np.any((nu > 0.01) & (nu < 0.99))
