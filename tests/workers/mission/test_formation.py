"""Formation helpers against their numpy definitions."""

import numpy as np

from workers.mission.formation import unwrapped_rad


def test_unwrapped_equals_numpy_unwrap_bit_for_bit():
    rng = np.random.default_rng(3)
    steps = rng.normal(0.3, 1.6, (5, 20_000))  # many steps beyond π, both ways
    wrapped = np.mod(np.cumsum(steps, axis=1), 2 * np.pi) - np.pi
    assert np.array_equal(unwrapped_rad(wrapped), np.unwrap(wrapped, axis=-1))
