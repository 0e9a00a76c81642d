"""Solar radiation pressure, cannonball model, with conical shadow by the Moon and the Earth.

    a = ν·P☉·(1 au/|r − r☉|)²·Cr·(A/m)·(r − r☉)/|r − r☉|

(Montenbruck & Gill 2000, eq. 3.75), P☉ = 1360.8 W m⁻² / c = 4.539e-6 N m⁻² at 1 au, A in m²,
m in kg, so P☉·Cr·A/m is in m/s² and is divided by 1000 for km/s². ν is the product of the
sunlit fractions behind the Moon and behind the Earth (``shadow.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from workers.astro.constants import (
    AU_KM,
    R_EARTH_EQ_KM,
    R_MOON_MEAN_KM,
    R_SUN_KM,
    SOLAR_PRESSURE_1AU_N_M2,
)
from workers.astro.forces.shadow import sunlit_fraction_kernel

__all__ = ["acceleration_km_s2", "srp_kernel"]


@njit(cache=True, nogil=True)
def srp_kernel(
    r_km: np.ndarray,
    r_sun_km: np.ndarray,
    r_earth_km: np.ndarray,
    cr_area_over_mass_m2_kg: float,
    out: np.ndarray,
) -> None:
    """Add the SRP acceleration (km/s²) of one Moon-centred position to ``out`` (3,)."""
    origin = np.zeros(3)
    nu = sunlit_fraction_kernel(r_km, r_sun_km, origin, R_MOON_MEAN_KM, R_SUN_KM)
    if nu > 0.0:
        nu *= sunlit_fraction_kernel(r_km, r_sun_km, r_earth_km, R_EARTH_EQ_KM, R_SUN_KM)
    if nu == 0.0:
        return
    dx = r_km[0] - r_sun_km[0]
    dy = r_km[1] - r_sun_km[1]
    dz = r_km[2] - r_sun_km[2]
    d = np.sqrt(dx * dx + dy * dy + dz * dz)
    k = nu * SOLAR_PRESSURE_1AU_N_M2 * (AU_KM / d) ** 2 * cr_area_over_mass_m2_kg / 1000.0 / d
    out[0] += k * dx
    out[1] += k * dy
    out[2] += k * dz


def acceleration_km_s2(
    r_km: np.ndarray,
    r_sun_km: np.ndarray,
    r_earth_km: np.ndarray,
    cr: float,
    area_m2: float,
    mass_kg: float,
) -> np.ndarray:
    """SRP acceleration (km/s²) at (n, 3) Moon-centred positions (Sun, Earth: (3,) or (n, 3))."""
    r = np.atleast_2d(np.asarray(r_km, dtype=np.float64))
    sun = np.broadcast_to(np.asarray(r_sun_km, dtype=np.float64), r.shape)
    earth = np.broadcast_to(np.asarray(r_earth_km, dtype=np.float64), r.shape)
    out = np.zeros_like(r)
    for k in range(r.shape[0]):
        srp_kernel(
            r[k],
            np.ascontiguousarray(sun[k]),
            np.ascontiguousarray(earth[k]),
            cr * area_m2 / mass_kg,
            out[k],
        )
    return out
