"""First-order station-keeping Δv: what it would cost to hold the formation over a window.

Phase: a satellite whose mean rate of argument of latitude differs by δů from its plane's
mean drifts |δů|·T; if that exceeds the tolerance X, the rate is corrected once with a
tangential two-burn change of a, δa = (2/3)(a/n)·δů, costing Δv = (n/2)|δa| = (a/3)|δů|.
Altitude: if the lowest altitude h_min falls under Y, raising the periapsis by Y − h_min
with a tangential burn at apoapsis costs Δv = (n/4)(Y − h_min) (Δr_p = 4Δv/n for a
near-circular orbit). Both are first-order in the eccentricity and in δa/a (Vallado,
*Fundamentals of Astrodynamics*, §6.3, tangential burns).
"""

from __future__ import annotations

import numpy as np

from workers.astro.constants import R_MOON_MEAN_KM

__all__ = ["delta_v_m_s"]


def delta_v_m_s(
    duration_s: float,
    rate_rad_s: np.ndarray,
    mean_radius_km: np.ndarray,
    min_radius_km: np.ndarray,
    plane: np.ndarray,
    gm_km3_s2: float,
    phase_tolerance_deg: float,
    min_altitude_km: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Δv (m/s) per satellite over a window of ``duration_s`` for the phase and for the
    altitude, from each satellite's mean rate of argument of latitude ``rate_rad_s`` (K,),
    mean and least radius over the window (K,) and ``plane`` (K,); the plane mean rate is
    over the satellites given."""
    phase = np.zeros(rate_rad_s.size)
    altitude = np.zeros(rate_rad_s.size)
    for k in range(rate_rad_s.size):
        d_rate = rate_rad_s[k] - rate_rad_s[plane == plane[k]].mean()
        a = float(mean_radius_km[k])
        n = np.sqrt(gm_km3_s2 / a**3)
        drift_deg = np.degrees(abs(d_rate) * duration_s)
        if drift_deg > phase_tolerance_deg:
            phase[k] = a / 3.0 * abs(d_rate)
        h_min = float(min_radius_km[k] - R_MOON_MEAN_KM)
        altitude[k] = n / 4.0 * max(0.0, min_altitude_km - h_min)
    return phase * 1000.0, altitude * 1000.0
