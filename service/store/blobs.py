"""Compact array storage: little-endian raw bytes in a zlib stream. Level 1 by default (fast;
integers and zero runs shrink); level 0 stores without compressing, for arrays of arbitrary
floats such as ephemerides, which shrink by 4 % at level 1 for 50 times the time."""

from __future__ import annotations

import zlib

import numpy as np

__all__ = ["decode", "encode"]


def encode(array: np.ndarray, level: int = 1) -> tuple[bytes, str]:
    a = np.ascontiguousarray(array)
    dtype = a.dtype.newbyteorder("<")
    return zlib.compress(a.astype(dtype, copy=False).tobytes(), level), dtype.str


def decode(data: bytes, dtype: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
    out = np.frombuffer(zlib.decompress(data), dtype=np.dtype(dtype))
    return out.reshape(shape) if shape is not None else out
