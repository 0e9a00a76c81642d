"""The stored array codec: exact round trips, little-endian on disk, compression levels."""

from __future__ import annotations

import numpy as np
import pytest

from service.store import blobs


@pytest.mark.parametrize(
    "array",
    [
        np.linspace(-1.0, 1.0, 1001),
        np.arange(500, dtype=np.int32) % 7,
        np.array([np.pi, -0.0, 5e-324, 1.7976931348623157e308]),
        np.zeros(0),
    ],
    ids=["floats", "int32", "extremes", "empty"],
)
@pytest.mark.parametrize("level", [0, 1, 9])
def test_round_trip_is_bit_exact(array, level):
    data, dtype = blobs.encode(array, level)
    back = blobs.decode(data, dtype)
    assert back.dtype == array.dtype.newbyteorder("<")
    assert back.tobytes() == array.astype(back.dtype).tobytes()


def test_big_endian_input_is_stored_little_endian():
    big = np.arange(10, dtype=">f8") * 0.5
    data, dtype = blobs.encode(big)
    assert dtype == "<f8"
    assert np.array_equal(blobs.decode(data, dtype), big)


def test_shape_restores_a_state_table_and_level_one_shrinks_runs():
    states = np.arange(60.0).reshape(10, 6)
    data, dtype = blobs.encode(states, 0)
    assert np.array_equal(blobs.decode(data, dtype, (10, 6)), states)
    zeros = np.zeros(10_000)
    assert len(blobs.encode(zeros, 1)[0]) < zeros.nbytes / 100
    assert len(blobs.encode(zeros, 0)[0]) > zeros.nbytes
