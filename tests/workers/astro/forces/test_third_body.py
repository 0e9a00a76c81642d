import numpy as np

from workers.astro.constants import GM_EARTH_DE440_KM3_S2
from workers.astro.forces.third_body import acceleration_km_s2


def test_third_body_against_tidal_approximation():
    # For |r| ≪ |d|: a ≈ GM/d³ (3(d̂·r)d̂ − r) (Murray & Dermott §4.2), error O(|r|/|d|).
    d = np.array([384400.0, 0.0, 0.0])
    r = np.array([[1837.4, 0.0, 0.0], [0.0, 1837.4, 0.0]])
    got = acceleration_km_s2(r, d, GM_EARTH_DE440_KM3_S2)
    k = GM_EARTH_DE440_KM3_S2 / 384400.0**3
    expected = np.array([[2 * k * 1837.4, 0, 0], [0, -k * 1837.4, 0]])
    for g, e in zip(got, expected, strict=True):
        assert np.linalg.norm(g - e) < 2e-2 * np.linalg.norm(e)


def test_third_body_vanishes_at_the_origin():
    assert np.allclose(acceleration_km_s2(np.zeros((1, 3)), [1e5, 2e5, 3e5], 1e6), 0.0, atol=1e-20)
