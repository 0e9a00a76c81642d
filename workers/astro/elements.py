"""Classical orbital elements ⇄ Cartesian state, in whichever inertial frame they are given.

Angles are radians, lengths km, velocities km/s. Formulas: Vallado, *Fundamentals of
Astrodynamics and Applications*, 4th ed., algorithms 9 (RV2COE) and 10 (COE2RV); the
perifocal state r = p/(1 + e cos ν)·(cos ν, sin ν, 0), v = √(μ/p)·(−sin ν, e + cos ν, 0) is
turned to the frame by R3(−Ω)·R1(−i)·R3(−ω).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Elements", "cartesian_from_elements", "elements_from_cartesian", "kepler_propagate"]


@dataclass(frozen=True)
class Elements:
    """Osculating elements: a (km), e, i, Ω, ω, ν (rad)."""

    a_km: float
    e: float
    i_rad: float
    raan_rad: float
    argp_rad: float
    ta_rad: float


def _perifocal_to_frame(i: np.ndarray, raan: np.ndarray, argp: np.ndarray) -> np.ndarray:
    ci, si = np.cos(i), np.sin(i)
    co, so = np.cos(raan), np.sin(raan)
    cw, sw = np.cos(argp), np.sin(argp)
    return np.stack(
        [
            np.stack([co * cw - so * sw * ci, -co * sw - so * cw * ci, so * si], -1),
            np.stack([so * cw + co * sw * ci, -so * sw + co * cw * ci, -co * si], -1),
            np.stack([sw * si, cw * si, ci], -1),
        ],
        -2,
    )


def cartesian_from_elements(
    a_km: np.ndarray,
    e: np.ndarray,
    i_rad: np.ndarray,
    raan_rad: np.ndarray,
    argp_rad: np.ndarray,
    ta_rad: np.ndarray,
    gm_km3_s2: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Position (km) and velocity (km/s), shape (n, 3), of elliptic elements (e < 1)."""
    a, e, i, raan, argp, ta = (
        np.atleast_1d(np.asarray(x, dtype=np.float64))
        for x in (a_km, e, i_rad, raan_rad, argp_rad, ta_rad)
    )
    if np.any(e >= 1.0) or np.any(e < 0.0):
        raise ValueError("eccentricity must be within [0, 1)")
    p = a * (1.0 - e * e)
    r = p / (1.0 + e * np.cos(ta))
    zeros = np.zeros_like(r)
    r_pf = np.stack([r * np.cos(ta), r * np.sin(ta), zeros], -1)
    k = np.sqrt(gm_km3_s2 / p)
    v_pf = np.stack([-k * np.sin(ta), k * (e + np.cos(ta)), zeros], -1)
    rot = _perifocal_to_frame(i, raan, argp)
    return np.einsum("nij,nj->ni", rot, r_pf), np.einsum("nij,nj->ni", rot, v_pf)


def elements_from_cartesian(r_km: np.ndarray, v_km_s: np.ndarray, gm_km3_s2: float) -> Elements:
    """Osculating elements of one elliptic state (3,) and (3,); circular/equatorial cases use
    the argument of latitude / true longitude conventions (ω = 0 where undefined)."""
    r = np.asarray(r_km, dtype=np.float64)
    v = np.asarray(v_km_s, dtype=np.float64)
    h = np.cross(r, v)
    rn, vn, hn = np.linalg.norm(r), np.linalg.norm(v), np.linalg.norm(h)
    node = np.cross([0.0, 0.0, 1.0], h)
    nn = np.linalg.norm(node)
    e_vec = ((vn * vn - gm_km3_s2 / rn) * r - np.dot(r, v) * v) / gm_km3_s2
    e = float(np.linalg.norm(e_vec))
    energy = vn * vn / 2.0 - gm_km3_s2 / rn
    a = -gm_km3_s2 / (2.0 * energy)
    i = float(np.arccos(np.clip(h[2] / hn, -1.0, 1.0)))
    raan = float(np.arctan2(node[1], node[0]) % (2 * np.pi)) if nn > 1e-12 * hn else 0.0
    ref = node / nn if nn > 1e-12 * hn else np.array([1.0, 0.0, 0.0])
    q = np.cross(h / hn, ref)
    if e > 1e-11:
        argp = float(np.arctan2(np.dot(e_vec, q), np.dot(e_vec, ref)) % (2 * np.pi))
        p_hat = e_vec / e
    else:
        argp, p_hat = 0.0, ref
    q_hat = np.cross(h / hn, p_hat)
    ta = float(np.arctan2(np.dot(r, q_hat), np.dot(r, p_hat)) % (2 * np.pi))
    return Elements(float(a), e, i, raan, argp, ta)


def kepler_propagate(
    r_km: np.ndarray, v_km_s: np.ndarray, dt_s: np.ndarray, gm_km3_s2: float
) -> tuple[np.ndarray, np.ndarray]:
    """Two-body states after ``dt_s`` (n,) from one elliptic state: Kepler's equation
    M = E − e sin E solved by Newton iteration to 1e-15 rad."""
    el = elements_from_cartesian(r_km, v_km_s, gm_km3_s2)
    n = np.sqrt(gm_km3_s2 / el.a_km**3)
    e = el.e
    E0 = 2.0 * np.arctan2(
        np.sqrt(1 - e) * np.sin(el.ta_rad / 2), np.sqrt(1 + e) * np.cos(el.ta_rad / 2)
    )
    M = E0 - e * np.sin(E0) + n * np.asarray(dt_s, dtype=np.float64)
    E = M.copy()
    for _ in range(50):
        dE = (E - e * np.sin(E) - M) / (1.0 - e * np.cos(E))
        E -= dE
        if np.max(np.abs(dE)) < 1e-15:
            break
    ta = 2.0 * np.arctan2(np.sqrt(1 + e) * np.sin(E / 2), np.sqrt(1 - e) * np.cos(E / 2))
    ones = np.ones_like(ta)
    return cartesian_from_elements(
        el.a_km * ones,
        e * ones,
        el.i_rad * ones,
        el.raan_rad * ones,
        el.argp_rad * ones,
        ta,
        gm_km3_s2,
    )
