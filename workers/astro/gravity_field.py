"""Reading spherical-harmonic gravity fields (PDS3 SHADR ASCII, e.g. GRGM1200A).

Header record: reference radius (km), GM (km³/s²), σGM, degree, order, normalisation flag
(1 = fully normalised), reference longitude and latitude. Coefficient records:
``n, m, C̄nm, S̄nm, σC̄nm, σS̄nm``. GM and the reference radius are taken from the header,
never from the 1737.4 km mean radius.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

from workers.astro.data import data_file
from workers.astro.frames import Frame

__all__ = ["FIELDS", "GravityField", "load_field", "read_sha_field"]

FIELDS = {"GRGM1200A": "gggrx_1200a_sha.tab"}


@dataclass(frozen=True)
class GravityField:
    """Fully normalised coefficients C̄nm, S̄nm, arrays (degree+1, degree+1), in ``frame``."""

    name: str
    gm_km3_s2: float
    ref_radius_km: float
    c_nm: np.ndarray = field(repr=False)
    s_nm: np.ndarray = field(repr=False)
    max_degree: int
    normalized: bool = True
    frame: Frame = Frame.MOON_PA

    def truncated(self, degree: int, order: int | None = None) -> GravityField:
        """The field to ``degree`` and ``order`` (order ≤ degree); raises beyond the file."""
        order = degree if order is None else order
        if not 0 <= degree <= self.max_degree:
            raise ValueError(
                f"degree must be within [0, {self.max_degree}] for {self.name}, got {degree}"
            )
        if not 0 <= order <= degree:
            raise ValueError(f"order must be within [0, degree={degree}], got {order}")
        c = self.c_nm[: degree + 1, : degree + 1].copy()
        s = self.s_nm[: degree + 1, : degree + 1].copy()
        c[:, order + 1 :] = 0.0
        s[:, order + 1 :] = 0.0
        return GravityField(
            self.name, self.gm_km3_s2, self.ref_radius_km, c, s, degree, self.normalized, self.frame
        )


def read_sha_field(path: Path, name: str, max_degree: int) -> GravityField:
    """Read a SHADR file up to ``max_degree`` (only the needed records are parsed)."""
    with open(path, encoding="ascii") as handle:
        header = [x.strip() for x in handle.readline().split(",")]
        ref_radius_km, gm = float(header[0]), float(header[1])
        file_degree, normalized = int(header[3]), int(header[5]) == 1
        degree = min(max_degree, file_degree)
        rows = (degree + 1) * (degree + 2) // 2 - 1  # n = 1..degree, m = 0..n
        lines = [handle.readline() for _ in range(rows)]
    table = np.array([[float(v) for v in ln.split(",")[:4]] for ln in lines if ln.strip()])
    c = np.zeros((degree + 1, degree + 1))
    s = np.zeros((degree + 1, degree + 1))
    n, m = table[:, 0].astype(int), table[:, 1].astype(int)
    c[n, m], s[n, m] = table[:, 2], table[:, 3]
    c[0, 0] = 1.0
    return GravityField(name, gm, ref_radius_km, c, s, degree, normalized, Frame.MOON_PA)


@cache
def _cached_field(name: str, max_degree: int) -> GravityField:
    try:
        filename = FIELDS[name]
    except KeyError:
        raise ValueError(f"unknown gravity field {name!r}; known: {sorted(FIELDS)}") from None
    return read_sha_field(data_file(filename).path, name, max_degree)


MAX_SUPPORTED_DEGREE = 200


def load_field(name: str, degree: int, order: int | None = None) -> GravityField:
    """The named field truncated to ``degree``/``order`` (at most 200, the propagator's bound)."""
    if not 0 <= degree <= MAX_SUPPORTED_DEGREE:
        raise ValueError(f"degree must be within [0, {MAX_SUPPORTED_DEGREE}], got {degree}")
    return _cached_field(name, MAX_SUPPORTED_DEGREE).truncated(degree, order)
