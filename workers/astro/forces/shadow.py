"""Conical shadow: the fraction ν of the solar disc seen from the satellite (0 umbra, 1 sunlit).

Montenbruck & Gill 2000, §3.4.2, eqs. 3.85–3.87: with apparent radii a = asin(R_sun/|s|),
b = asin(R_body/|r_b|) and separation c between the Sun's and the body's centres (all seen from
the satellite), partial occultation (|a − b| < c < a + b) hides the lens-shaped area
A = a²·acos(x/a) + b²·acos((c − x)/b) − c·y, x = (c² + a² − b²)/(2c), y = √(a² − x²),
so ν = 1 − A/(πa²); c ≥ a + b gives ν = 1, c < b − a gives ν = 0 (total), c < a − b gives the
annular ν = 1 − b²/a².
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["sunlit_fraction", "sunlit_fraction_kernel"]


@njit(cache=True, nogil=True)
def sunlit_fraction_kernel(
    r_km: np.ndarray,
    r_sun_km: np.ndarray,
    r_body_km: np.ndarray,
    body_radius_km: float,
    sun_radius_km: float,
) -> float:
    """ν for one satellite at ``r_km``, Sun at ``r_sun_km``, occulting body at ``r_body_km``
    (all from the same origin, km)."""
    sx, sy, sz = r_sun_km[0] - r_km[0], r_sun_km[1] - r_km[1], r_sun_km[2] - r_km[2]
    bx, by, bz = r_body_km[0] - r_km[0], r_body_km[1] - r_km[1], r_body_km[2] - r_km[2]
    ds = np.sqrt(sx * sx + sy * sy + sz * sz)
    db = np.sqrt(bx * bx + by * by + bz * bz)
    if db <= body_radius_km:
        return 0.0
    a = np.arcsin(min(sun_radius_km / ds, 1.0))
    b = np.arcsin(min(body_radius_km / db, 1.0))
    cosc = (sx * bx + sy * by + sz * bz) / (ds * db)
    c = np.arccos(min(max(cosc, -1.0), 1.0))
    if c >= a + b:
        return 1.0
    if c <= b - a:
        return 0.0
    if c <= a - b:
        return 1.0 - (b * b) / (a * a)
    x = (c * c + a * a - b * b) / (2.0 * c)
    y = np.sqrt(max(a * a - x * x, 0.0))
    area = (
        a * a * np.arccos(min(max(x / a, -1.0), 1.0))
        + b * b * np.arccos(min(max((c - x) / b, -1.0), 1.0))
        - c * y
    )
    return 1.0 - area / (np.pi * a * a)


def sunlit_fraction(
    r_km: np.ndarray,
    r_sun_km: np.ndarray,
    r_body_km: np.ndarray,
    body_radius_km: float,
    sun_radius_km: float,
) -> np.ndarray:
    """ν for (n, 3) satellite positions, (n, 3) or (3,) Sun and body positions (km)."""
    r = np.atleast_2d(np.asarray(r_km, dtype=np.float64))
    sun = np.broadcast_to(np.asarray(r_sun_km, dtype=np.float64), r.shape)
    body = np.broadcast_to(np.asarray(r_body_km, dtype=np.float64), r.shape)
    return np.array(
        [
            sunlit_fraction_kernel(r[k], sun[k], body[k], body_radius_km, sun_radius_km)
            for k in range(r.shape[0])
        ]
    )
