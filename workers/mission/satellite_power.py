"""Satellites that run their lasers on their own power: sunlight on the arrays, and the
battery that carries them through the Moon's and the Earth's shadows.

The sunlit fraction ν of each satellite is the conical-shadow model of the force model
(``workers.astro.forces.shadow``), Moon and Earth both occulting: ν = ν_Moon · ν_Earth. Per
sample of Δt hours the battery's energy E (Wh) goes

    E ← clip(E + (ν·P_array − P_house − b·P_laser)·Δt, 0, E_max),

b = 1 while the satellite beams. A satellite may beam during a sample only if its battery
stays at or above the floor through it, E + (ν·P_array − P_house − P_laser)·Δt ≥ f·E_max;
the selection (``workers.mission.selection.select_powered``) picks among those only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from workers.astro.bodies import moon_to_earth_km, moon_to_sun_km
from workers.astro.constants import R_EARTH_EQ_KM, R_MOON_MEAN_KM, R_SUN_KM
from workers.astro.forces.shadow import sunlit_fraction_kernel

__all__ = ["PowerBus", "sunlit"]


@dataclass(frozen=True)
class PowerBus:
    """One satellite's power: array output in full sunlight (W), battery capacity (Wh), its
    state of charge at the first sample and its floor for beaming (fractions), the
    housekeeping load (W) and the laser's electrical draw while it beams (W)."""

    array_w: float
    capacity_wh: float
    initial_soc: float
    min_soc: float
    housekeeping_w: float
    laser_w: float

    def as_array(self, step_s: float) -> np.ndarray:
        """What the selection kernel takes: P_array, E_max, E₀, floor (Wh), P_house, P_laser,
        Δt (h)."""
        cap = self.capacity_wh
        return np.array(
            [self.array_w, cap, self.initial_soc * cap, self.min_soc * cap, self.housekeeping_w,
             self.laser_w, step_s / 3600.0]
        )  # fmt: skip


def sunlit(r_km: np.ndarray, t_tdb_s: np.ndarray) -> np.ndarray:
    """ν (K, N) of (K, N, 3) MOON_ICRF positions at the N sample times (TDB s)."""
    sun, _ = moon_to_sun_km(t_tdb_s)
    earth, _ = moon_to_earth_km(t_tdb_s)
    out = np.empty(r_km.shape[:2])
    _sunlit_kernel(np.ascontiguousarray(r_km, dtype=np.float64), sun, earth, out)
    return out


@njit(cache=True, nogil=True)
def _sunlit_kernel(r: np.ndarray, sun: np.ndarray, earth: np.ndarray, out: np.ndarray) -> None:
    origin = np.zeros(3)
    for k in range(r.shape[0]):
        for n in range(r.shape[1]):
            nu = sunlit_fraction_kernel(r[k, n], sun[n], origin, R_MOON_MEAN_KM, R_SUN_KM)
            if nu > 0.0:
                nu *= sunlit_fraction_kernel(r[k, n], sun[n], earth[n], R_EARTH_EQ_KM, R_SUN_KM)
            out[k, n] = nu
