"""Compact array storage: little-endian raw bytes, zlib level 1 (fast; floats barely shrink,
integers and zero runs do)."""

from __future__ import annotations

import zlib

import numpy as np

__all__ = ["decode", "encode"]


def encode(array: np.ndarray) -> tuple[bytes, str]:
    a = np.ascontiguousarray(array)
    dtype = a.dtype.newbyteorder("<")
    return zlib.compress(a.astype(dtype, copy=False).tobytes(), 1), dtype.str


def decode(data: bytes, dtype: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
    out = np.frombuffer(zlib.decompress(data), dtype=np.dtype(dtype))
    return out.reshape(shape) if shape is not None else out
