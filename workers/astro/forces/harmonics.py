"""Lunar gravity: point mass plus fully normalised spherical harmonics, body-fixed (MOON_PA).

Cunningham's V/W recursion (Montenbruck & Gill, *Satellite Orbits*, 2000, §3.2.4–3.2.5,
eqs. 3.29–3.33), rewritten for fully normalised V̄nm = Nnm·Vnm with
Nnm = √((2 − δm0)(2n + 1)(n − m)!/(n + m)!), so that no factorial overflows up to degree 200:

    V̄00 = R/r,  V̄mm = fm (x̃ V̄m−1,m−1 − ỹ W̄m−1,m−1),  W̄mm = fm (x̃ W̄m−1,m−1 + ỹ V̄m−1,m−1),
    V̄nm = anm z̃ V̄n−1,m − bnm ρ² V̄n−2,m   (W̄ likewise),
    x̃ = xR/r², ỹ = yR/r², z̃ = zR/r², ρ = R/r, fm = √((2m+1)/(2m))·(√2 if m = 1),
    anm = √((2n+1)(2n−1)/((n−m)(n+m))), bnm = √((2n+1)(n+m−1)(n−m−1)/((2n−3)(n+m)(n−m))).

The acceleration (GM/R² times) sums, for n ≥ 2,
    ẍ = ½[−k¹nm (C̄ V̄n+1,m+1 + S̄ W̄n+1,m+1) + k²nm (C̄ V̄n+1,m−1 + S̄ W̄n+1,m−1)],
    ÿ = ½[−k¹nm (C̄ W̄n+1,m+1 − S̄ V̄n+1,m+1) − k²nm (C̄ W̄n+1,m−1 − S̄ V̄n+1,m−1)],
    z̈ = −k³nm (C̄ V̄n+1,m + S̄ W̄n+1,m),
(for m = 0: ẍ = −k¹n0 C̄ V̄n+1,1 and ÿ = −k¹n0 C̄ W̄n+1,1), where the k are the ratios of
normalisations times M&G's factorial factors (see ``_acceleration_factors``).
Validated against a direct Legendre sum and its numerical gradient in
``tests/workers/astro/forces/test_harmonics.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from workers.astro.gravity_field import GravityField

__all__ = ["HarmonicsModel", "acceleration_km_s2"]


@dataclass(frozen=True)
class HarmonicsModel:
    """Everything the kernel needs, computed once per field: coefficients and recursion factors."""

    gm_km3_s2: float
    ref_radius_km: float
    degree: int
    rec: np.ndarray  # (degree+2, degree+2, 2): a_nm, b_nm
    coef: np.ndarray  # (degree+1 [m], degree+1 [n], 6): the k-factors times C̄, S̄

    @classmethod
    def from_field(cls, field: GravityField) -> HarmonicsModel:
        n_max = field.max_degree
        return cls(
            field.gm_km3_s2,
            field.ref_radius_km,
            n_max,
            _recursion_factors(n_max + 1),
            _term_coefficients(_acceleration_factors(n_max), field.c_nm, field.s_nm),
        )


def _recursion_factors(n_max: int) -> np.ndarray:
    out = np.zeros((n_max + 1, n_max + 1, 2))
    for n in range(1, n_max + 1):
        for m in range(n):
            out[n, m, 0] = np.sqrt((2 * n + 1) * (2 * n - 1) / ((n - m) * (n + m)))
            if n - m >= 2:
                out[n, m, 1] = np.sqrt(
                    (2 * n + 1) * (n + m - 1) * (n - m - 1) / ((2 * n - 3) * (n + m) * (n - m))
                )
    return out


def _term_coefficients(acc: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Per (m, n): A = ½k¹C̄, B = ½k¹S̄, C = ½k²C̄, D = ½k²S̄, E = k³C̄, F = k³S̄ (for m = 0:
    A = k¹C̄, E = k³C̄, the rest 0), so each term costs four products per component:
    ẍ += −(A V̄⁺ + B W̄⁺) + (C V̄⁻ + D W̄⁻), ÿ += −(A W̄⁺ − B V̄⁺) − (C W̄⁻ − D V̄⁻),
    z̈ −= E V̄⁰ + F W̄⁰, with ⁺, ⁻, ⁰ the columns m + 1, m − 1, m of row n + 1."""
    k1, k2, k3 = acc[..., 0].T, acc[..., 1].T, acc[..., 2].T  # now indexed [m, n]
    ct, st = c.T, s.T
    half = np.where(np.arange(c.shape[0])[:, None] == 0, 1.0, 0.5)
    out = np.stack(
        [half * k1 * ct, half * k1 * st, 0.5 * k2 * ct, 0.5 * k2 * st, k3 * ct, k3 * st], axis=-1
    )
    out[0, :, 1:4] = 0.0
    out[0, :, 5] = 0.0
    return np.ascontiguousarray(out)


def _acceleration_factors(n_max: int) -> np.ndarray:
    out = np.zeros((n_max + 1, n_max + 1, 3))
    for n in range(n_max + 1):
        q = (2 * n + 1) / (2 * n + 3)
        for m in range(n + 1):
            half = 0.5 if m == 0 else 1.0
            out[n, m, 0] = np.sqrt(half * q * (n + m + 2) * (n + m + 1))
            if m >= 1:
                two = 2.0 if m == 1 else 1.0
                out[n, m, 1] = np.sqrt(two * q * (n - m + 2) * (n - m + 1))
            out[n, m, 2] = np.sqrt(q * (n + m + 1) * (n - m + 1))
    return out


@njit(cache=True, nogil=True, fastmath={"contract"})
def harmonics_kernel(
    r_pa_km: np.ndarray,
    gm: float,
    ref_r: float,
    degree: int,
    rec: np.ndarray,
    coef: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    out: np.ndarray,
) -> None:
    """Acceleration (km/s², MOON_PA) of one body-fixed position: point mass + n = 2..degree.

    ``v`` and ``w`` are scratch arrays of at least (degree+2, degree+2).
    """
    x, y, z = r_pa_km[0], r_pa_km[1], r_pa_km[2]
    r2 = x * x + y * y + z * z
    r1 = np.sqrt(r2)
    mu_r3 = gm / (r2 * r1)
    out[0] = -mu_r3 * x
    out[1] = -mu_r3 * y
    out[2] = -mu_r3 * z
    if degree < 2:
        return
    top = degree + 1
    f = ref_r / r2
    xt, yt, zt = x * f, y * f, z * f
    rho2 = ref_r * ref_r / r2
    v[0, 0] = ref_r / r1
    w[0, 0] = 0.0
    for m in range(top + 1):
        if m > 0:
            fm = np.sqrt((2.0 * m + 1.0) / (2.0 * m))
            if m == 1:
                fm *= np.sqrt(2.0)
            v[m, m] = fm * (xt * v[m - 1, m - 1] - yt * w[m - 1, m - 1])
            w[m, m] = fm * (xt * w[m - 1, m - 1] + yt * v[m - 1, m - 1])
        if m + 1 <= top:
            a = rec[m + 1, m, 0] * zt
            v[m + 1, m] = a * v[m, m]
            w[m + 1, m] = a * w[m, m]
        for n in range(m + 2, top + 1):
            a = rec[n, m, 0] * zt
            b = rec[n, m, 1] * rho2
            v[n, m] = a * v[n - 1, m] - b * v[n - 2, m]
            w[n, m] = a * w[n - 1, m] - b * w[n - 2, m]
    ax = 0.0
    ay = 0.0
    az = 0.0
    # Summed m-major (column by column), in the very order of harmonics_batch_kernel, so the two
    # kernels agree to the last bit and results do not depend on how satellites are batched.
    for n in range(2, degree + 1):
        t = coef[0, n]
        ax -= t[0] * v[n + 1, 1]
        ay -= t[0] * w[n + 1, 1]
        az -= t[4] * v[n + 1, 0]
    for m in range(1, degree + 1):
        for n in range(max(2, m), degree + 1):
            t = coef[m, n]
            vp, wp = v[n + 1, m + 1], w[n + 1, m + 1]
            vm, wm = v[n + 1, m - 1], w[n + 1, m - 1]
            ax += -(t[0] * vp + t[1] * wp) + (t[2] * vm + t[3] * wm)
            ay += -(t[0] * wp - t[1] * vp) - (t[2] * wm - t[3] * vm)
            az -= t[4] * v[n + 1, m] + t[5] * w[n + 1, m]
    g = gm / (ref_r * ref_r)
    out[0] += g * ax
    out[1] += g * ay
    out[2] += g * az


@njit(cache=True, nogil=True, fastmath={"contract"})
def _column(
    m: int,
    top: int,
    xt: np.ndarray,
    yt: np.ndarray,
    zt: np.ndarray,
    rho2: np.ndarray,
    rec: np.ndarray,
    v_prev: np.ndarray,
    w_prev: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
) -> None:
    """Column m of V̄, W̄ (rows n = m..top) for every satellite, from column m−1's diagonal."""
    ns = xt.shape[0]
    if m > 0:
        fm = np.sqrt((2.0 * m + 1.0) / (2.0 * m))
        if m == 1:
            fm *= np.sqrt(2.0)
        for s in range(ns):
            vd = v_prev[m - 1, s]
            wd = w_prev[m - 1, s]
            v[m, s] = fm * (xt[s] * vd - yt[s] * wd)
            w[m, s] = fm * (xt[s] * wd + yt[s] * vd)
    if m + 1 <= top:
        a = rec[m + 1, m, 0]
        for s in range(ns):
            v[m + 1, s] = a * zt[s] * v[m, s]
            w[m + 1, s] = a * zt[s] * w[m, s]
    for n in range(m + 2, top + 1):
        a = rec[n, m, 0]
        b = rec[n, m, 1]
        for s in range(ns):
            v[n, s] = a * zt[s] * v[n - 1, s] - b * rho2[s] * v[n - 2, s]
            w[n, s] = a * zt[s] * w[n - 1, s] - b * rho2[s] * w[n - 2, s]


@njit(cache=True, nogil=True, fastmath={"contract"})
def harmonics_batch_kernel(
    r_pa_km: np.ndarray,
    gm: float,
    ref_r: float,
    degree: int,
    rec: np.ndarray,
    coef: np.ndarray,
    out: np.ndarray,
) -> None:
    """:func:`harmonics_kernel` for (n, 3) positions at once, satellites innermost (SIMD).

    Works column by column (fixed m), keeping only columns m − 1, m and m + 1 of V̄ and W̄.
    """
    ns = r_pa_km.shape[0]
    top = degree + 1
    xt = np.empty(ns)
    yt = np.empty(ns)
    zt = np.empty(ns)
    rho2 = np.empty(ns)
    for s in range(ns):
        x, y, z = r_pa_km[s, 0], r_pa_km[s, 1], r_pa_km[s, 2]
        r2 = x * x + y * y + z * z
        r1 = np.sqrt(r2)
        mu_r3 = gm / (r2 * r1)
        out[s, 0] = -mu_r3 * x
        out[s, 1] = -mu_r3 * y
        out[s, 2] = -mu_r3 * z
        f = ref_r / r2
        xt[s], yt[s], zt[s] = x * f, y * f, z * f
        rho2[s] = ref_r * ref_r / r2
    if degree < 2:
        return
    cols_v = np.empty((3, top + 1, ns))  # every entry read is written first
    cols_w = np.empty((3, top + 1, ns))
    for s in range(ns):
        r2 = r_pa_km[s, 0] ** 2 + r_pa_km[s, 1] ** 2 + r_pa_km[s, 2] ** 2
        cols_v[1, 0, s] = ref_r / np.sqrt(r2)
        cols_w[1, 0, s] = 0.0
    _column(0, top, xt, yt, zt, rho2, rec, cols_v[0], cols_w[0], cols_v[1], cols_w[1])
    _column(1, top, xt, yt, zt, rho2, rec, cols_v[1], cols_w[1], cols_v[2], cols_w[2])
    ax = np.zeros(ns)
    ay = np.zeros(ns)
    az = np.zeros(ns)
    lo, mid, hi = 0, 1, 2  # slots of columns m − 1, m, m + 1
    for m in range(degree + 1):
        vm, wm = cols_v[lo], cols_w[lo]
        v0, w0 = cols_v[mid], cols_w[mid]
        vp, wp = cols_v[hi], cols_w[hi]
        if m == 0:
            for n in range(2, degree + 1):
                t0, t4 = coef[0, n, 0], coef[0, n, 4]
                for s in range(ns):
                    ax[s] -= t0 * vp[n + 1, s]
                    ay[s] -= t0 * wp[n + 1, s]
                    az[s] -= t4 * v0[n + 1, s]
        else:
            for n in range(max(2, m), degree + 1):
                t0, t1, t2 = coef[m, n, 0], coef[m, n, 1], coef[m, n, 2]
                t3, t4, t5 = coef[m, n, 3], coef[m, n, 4], coef[m, n, 5]
                for s in range(ns):
                    a_p, b_p = vp[n + 1, s], wp[n + 1, s]
                    a_m, b_m = vm[n + 1, s], wm[n + 1, s]
                    ax[s] += -(t0 * a_p + t1 * b_p) + (t2 * a_m + t3 * b_m)
                    ay[s] += -(t0 * b_p - t1 * a_p) - (t2 * b_m - t3 * a_m)
                    az[s] -= t4 * v0[n + 1, s] + t5 * w0[n + 1, s]
        if m + 2 <= top:
            lo, mid, hi = mid, hi, lo
            _column(
                m + 2, top, xt, yt, zt, rho2, rec, cols_v[mid], cols_w[mid], cols_v[hi], cols_w[hi]
            )
    g = gm / (ref_r * ref_r)
    for s in range(ns):
        out[s, 0] += g * ax[s]
        out[s, 1] += g * ay[s]
        out[s, 2] += g * az[s]


def acceleration_km_s2(model: HarmonicsModel, r_pa_km: np.ndarray) -> np.ndarray:
    """Gravity acceleration (km/s², MOON_PA) at (n, 3) body-fixed positions (km)."""
    r = np.ascontiguousarray(np.atleast_2d(r_pa_km), dtype=np.float64)
    if not np.all(np.isfinite(r)):
        raise ValueError("positions must be finite")
    size = model.degree + 3
    v, w = np.zeros((size, size)), np.zeros((size, size))
    out = np.empty_like(r)
    for k in range(r.shape[0]):
        harmonics_kernel(
            r[k],
            model.gm_km3_s2,
            model.ref_radius_km,
            model.degree,
            model.rec,
            model.coef,
            v,
            w,
            out[k],
        )
    return out
