import numpy as np

from workers.astro.constants import AU_KM
from workers.astro.forces.albedo import acceleration_km_s2

OFF_BY_DEFAULT_BOUND_KM_S2 = 1e-9


def test_albedo_below_default_off_threshold_at_100_km():
    # Subsolar point at 100 km altitude is the largest case (phase angle 0).
    a = acceleration_km_s2(np.array([[1837.4, 0.0, 0.0]]), np.array([AU_KM, 0, 0]), 1.3, 2.0, 200.0)
    assert 1e-12 < np.linalg.norm(a) < OFF_BY_DEFAULT_BOUND_KM_S2
    assert a[0, 0] > 0  # pushed away from the Moon


def test_albedo_vanishes_over_the_night_side():
    a = acceleration_km_s2(
        np.array([[-1837.4, 0.0, 0.0]]), np.array([AU_KM, 0, 0]), 1.3, 2.0, 200.0
    )
    assert np.linalg.norm(a) < 1e-20
