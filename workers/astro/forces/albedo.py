"""Lunar albedo and thermal-infrared pressure: a Lambert-sphere model, radial.

Documented simple model. Each surface element reflects a fraction α (Bond albedo, 0.12) of the
sunlight it receives and, in instantaneous radiative equilibrium, re-emits the absorbed
(1 − α) as Lambertian thermal infrared; the night side is taken as cold. Reflection and
re-emission then have the same angular law, so together the Moon is a Lambert sphere of total
albedo 1 seen at phase angle β (Sun–Moon–satellite). Its far-field flux at distance r is

    F = (2/3)·S·(R/r)²·[sin β + (π − β) cos β]/π,     S = 1360.8 W m⁻²·(1 au/d☉)²,

directed away from the Moon's centre, so a = F/c·Cr·(A/m) (m/s², /1000 for km/s²).
At 100 km altitude with the default spacecraft (Cr 1.3, 2 m², 200 kg) |a| ≤ 3.5e-11 km/s²,
below the 1e-9 km/s² threshold under which the term is off by default
(``tests/workers/astro/forces/test_albedo.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from workers.astro.constants import AU_KM, R_MOON_MEAN_KM, SOLAR_PRESSURE_1AU_N_M2

__all__ = ["acceleration_km_s2", "albedo_kernel"]


@njit(cache=True, nogil=True)
def albedo_kernel(
    r_km: np.ndarray, r_sun_km: np.ndarray, cr_area_over_mass_m2_kg: float, out: np.ndarray
) -> None:
    """Add the albedo + IR acceleration (km/s²) of one Moon-centred position to ``out``."""
    r = np.sqrt(r_km[0] ** 2 + r_km[1] ** 2 + r_km[2] ** 2)
    d_sun = np.sqrt(r_sun_km[0] ** 2 + r_sun_km[1] ** 2 + r_sun_km[2] ** 2)
    cosb = (r_km[0] * r_sun_km[0] + r_km[1] * r_sun_km[1] + r_km[2] * r_sun_km[2]) / (r * d_sun)
    beta = np.arccos(min(max(cosb, -1.0), 1.0))
    phase = (np.sin(beta) + (np.pi - beta) * np.cos(beta)) / np.pi
    pressure = SOLAR_PRESSURE_1AU_N_M2 * (AU_KM / d_sun) ** 2 * (2.0 / 3.0) * phase
    k = pressure * (R_MOON_MEAN_KM / r) ** 2 * cr_area_over_mass_m2_kg / 1000.0 / r
    out[0] += k * r_km[0]
    out[1] += k * r_km[1]
    out[2] += k * r_km[2]


def acceleration_km_s2(
    r_km: np.ndarray, r_sun_km: np.ndarray, cr: float, area_m2: float, mass_kg: float
) -> np.ndarray:
    """Albedo + IR acceleration (km/s²) at (n, 3) Moon-centred positions."""
    r = np.atleast_2d(np.asarray(r_km, dtype=np.float64))
    sun = np.broadcast_to(np.asarray(r_sun_km, dtype=np.float64), r.shape)
    out = np.zeros_like(r)
    for k in range(r.shape[0]):
        albedo_kernel(r[k], np.ascontiguousarray(sun[k]), cr * area_m2 / mass_kg, out[k])
    return out
