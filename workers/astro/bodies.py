"""Moon-centred positions of the Earth and the Sun (ICRF axes) from JPL DE440: the bodies'
ephemeris (a satellite's states are a ``propagation.Ephemeris``; stored ones, the cache).

Direct reads use ``jplephem`` on ``de440s.bsp``:

* Moon→Earth = (EMB→Earth) − (EMB→Moon);
* Moon→Sun   = (SSB→Sun) − (SSB→EMB) − (EMB→Moon).

Inside the integrator the vectors come from a table sampled every ``step_s`` (default 1 h)
and a cubic Hermite interpolant through positions and velocities. Its error is bounded by
h⁴/384·max|r⁗|; for the Moon→Earth vector (|r⁗| ≈ 384 400 km·(2.66e-6 s⁻¹)⁴ ≈ 2e-17 km/s⁴)
that is ≈ 1e-5 km at h = 3600 s, i.e. a relative third-body error near 1e-11
(``tests/workers/astro/test_bodies.py`` measures it against the direct read).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from jplephem.spk import SPK
from numba import njit

from workers.astro.constants import DAY_S, J2000_JD
from workers.astro.data import data_file

__all__ = ["EphemerisTable", "build_table", "moon_to_earth_km", "moon_to_sun_km"]


@cache
def _kernel() -> SPK:
    return SPK.open(str(data_file("de440s.bsp").path))


def _segment(center: int, target: int, t_tdb_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    jd = J2000_JD + np.asarray(t_tdb_s, dtype=np.float64) / DAY_S
    whole = np.floor(jd)
    r_km, v_km_day = _kernel()[center, target].compute_and_differentiate(whole, jd - whole)
    return np.asarray(r_km).T, np.asarray(v_km_day).T / DAY_S


def moon_to_earth_km(t_tdb_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Moon→Earth position (km) and velocity (km/s), ICRF axes, shape (n, 3) each."""
    r_e, v_e = _segment(3, 399, t_tdb_s)
    r_m, v_m = _segment(3, 301, t_tdb_s)
    return r_e - r_m, v_e - v_m


def moon_to_sun_km(t_tdb_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Moon→Sun position (km) and velocity (km/s), ICRF axes, shape (n, 3) each."""
    r_s, v_s = _segment(0, 10, t_tdb_s)
    r_b, v_b = _segment(0, 3, t_tdb_s)
    r_m, v_m = _segment(3, 301, t_tdb_s)
    return r_s - r_b - r_m, v_s - v_b - v_m


@dataclass(frozen=True)
class EphemerisTable:
    """Tabulated body vectors for the integrator: knots ``t0_tdb_s + k·step_s``.

    ``earth`` and ``sun`` hold (n, 6) rows of Moon-centred position (km) and velocity (km/s),
    ICRF axes; ``pa_angles`` holds (n, 6) rows of the DE440 lunar Euler angles (φ, θ, ψ) in rad
    and their rates in rad/s (see ``workers.astro.frames``).
    """

    t0_tdb_s: float
    step_s: float
    earth: np.ndarray
    sun: np.ndarray
    pa_angles: np.ndarray

    def covers(self, t_first_tdb_s: float, t_last_tdb_s: float) -> bool:
        t_end = self.t0_tdb_s + (self.earth.shape[0] - 1) * self.step_s
        return self.t0_tdb_s <= t_first_tdb_s and t_last_tdb_s <= t_end


def build_table(
    t_first_tdb_s: float, t_last_tdb_s: float, step_s: float = 3600.0
) -> EphemerisTable:
    """Tabulate Earth, Sun and lunar orientation over [t_first, t_last] with a one-knot margin."""
    from workers.astro.frames import pa_euler_angles  # frames imports this module's kernel

    t0 = t_first_tdb_s - step_s
    count = int(np.ceil((t_last_tdb_s + step_s - t0) / step_s)) + 2
    knots = t0 + step_s * np.arange(count)
    earth = np.hstack(moon_to_earth_km(knots))
    sun = np.hstack(moon_to_sun_km(knots))
    angles, rates = pa_euler_angles(knots)
    return EphemerisTable(t0, step_s, earth, sun, np.hstack([angles, rates]))


@njit(cache=True, nogil=True)
def hermite_eval(t0: float, step: float, table: np.ndarray, t: float, out: np.ndarray) -> None:
    """Cubic Hermite interpolation of a (n, 6) position/rate table at ``t`` into ``out[0:3]``.

    p(s) = h00·p_k + h10·Δ·ṗ_k + h01·p_k+1 + h11·Δ·ṗ_k+1, s = (t − t_k)/Δ,
    h00 = 2s³ − 3s² + 1, h10 = s³ − 2s² + s, h01 = −2s³ + 3s², h11 = s³ − s².
    """
    x = (t - t0) / step
    k = int(np.floor(x))
    k = min(max(k, 0), table.shape[0] - 2)
    s = x - k
    s2 = s * s
    s3 = s2 * s
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = (s3 - 2.0 * s2 + s) * step
    h01 = -2.0 * s3 + 3.0 * s2
    h11 = (s3 - s2) * step
    for i in range(3):
        out[i] = (
            h00 * table[k, i]
            + h10 * table[k, 3 + i]
            + h01 * table[k + 1, i]
            + h11 * table[k + 1, 3 + i]
        )
