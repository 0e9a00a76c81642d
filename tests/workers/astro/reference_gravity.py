"""Slow, test-only gravity from the defining formulas (the reference twin of the kernel).

Spherical coordinates (r, φ latitude, λ longitude) in MOON_PA:

    U = GM/r Σₙ Σₘ (R/r)ⁿ P̄nm(sin φ) (C̄nm cos mλ + S̄nm sin mλ),

with fully normalised P̄nm by the standard forward column recursion, and
a = ∂U/∂r r̂ + (1/r) ∂U/∂φ φ̂ + 1/(r cos φ) ∂U/∂λ λ̂, where
dP̄nm/dφ = √((2−δm0)/2·(n+m+1)(n−m)) P̄n,m+1 − m tan φ P̄nm (Heiskanen & Moritz 1967, §1-14).
"""

from __future__ import annotations

import numpy as np


def legendre_normalised(n_max: int, sin_phi: float) -> np.ndarray:
    """P̄nm(sin φ), shape (n_max+3, n_max+3) (extra degree and order for the derivatives);
    sectorials by P̄mm = √((2m+1)/(2m))·cos φ·P̄m−1,m−1 (√3 for m = 1), then upward in n,
    all orders at once: P̄nm = a_nm sin φ P̄n−1,m − b_nm P̄n−2,m."""
    size = n_max + 3
    cos_phi = np.sqrt(max(0.0, 1.0 - sin_phi * sin_phi))
    p = np.zeros((size, size))
    p[0, 0] = 1.0
    for m in range(1, size):
        f = np.sqrt(3.0) if m == 1 else np.sqrt((2 * m + 1) / (2 * m))
        p[m, m] = f * cos_phi * p[m - 1, m - 1]
    m = np.arange(size, dtype=float)
    for n in range(1, size):
        below = m < n
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.sqrt((2 * n + 1) * (2 * n - 1) / ((n - m) * (n + m)))
            b = np.sqrt((2 * n + 1) * (n + m - 1) * (n - m - 1) / ((2 * n - 3) * (n + m) * (n - m)))
        a = np.where(below, a, 0.0)
        b = np.where(below & (n - m >= 2), b, 0.0)
        prev2 = p[n - 2] if n >= 2 else np.zeros(size)
        p[n] = np.where(below, a * sin_phi * p[n - 1] - b * prev2, p[n])
    return p


def potential(r_pa_km: np.ndarray, gm: float, ref_r: float, c: np.ndarray, s: np.ndarray) -> float:
    x, y, z = r_pa_km
    r = np.sqrt(x * x + y * y + z * z)
    lam = np.arctan2(y, x)
    n_max = c.shape[0] - 1
    p = legendre_normalised(n_max, z / r)
    n = np.arange(n_max + 1)[:, None]
    m = np.arange(n_max + 1)[None, :]
    terms = (
        (ref_r / r) ** n * p[: n_max + 1, : n_max + 1] * (c * np.cos(m * lam) + s * np.sin(m * lam))
    )
    return gm / r * float(np.sum(np.where(m <= n, terms, 0.0)))


def acceleration(
    r_pa_km: np.ndarray, gm: float, ref_r: float, c: np.ndarray, s: np.ndarray
) -> np.ndarray:
    x, y, z = r_pa_km
    r = np.sqrt(x * x + y * y + z * z)
    sphi, cphi = z / r, np.sqrt(x * x + y * y) / r
    lam = np.arctan2(y, x)
    n_max = c.shape[0] - 1
    p = legendre_normalised(n_max, sphi)
    n = np.arange(n_max + 1)[:, None].astype(float)
    m = np.arange(n_max + 1)[None, :].astype(float)
    tri = m <= n
    pn = p[: n_max + 1, : n_max + 1]
    pnext = p[: n_max + 1, 1 : n_max + 2]
    k = np.sqrt(np.where(m == 0, 0.5, 1.0) * (n + m + 1) * np.clip(n - m, 0, None))
    dp = k * pnext - m * (sphi / cphi) * pn
    cos_ml, sin_ml = np.cos(m * lam), np.sin(m * lam)
    q = (ref_r / r) ** n
    trig = c * cos_ml + s * sin_ml
    du_dr = -gm / r**2 * np.sum(np.where(tri, (n + 1) * q * pn * trig, 0.0))
    du_dphi = gm / r * np.sum(np.where(tri, q * dp * trig, 0.0))
    du_dlam = gm / r * np.sum(np.where(tri, q * pn * m * (-c * sin_ml + s * cos_ml), 0.0))
    r_hat = np.array([cphi * np.cos(lam), cphi * np.sin(lam), sphi])
    phi_hat = np.array([-sphi * np.cos(lam), -sphi * np.sin(lam), cphi])
    lam_hat = np.array([-np.sin(lam), np.cos(lam), 0.0])
    return du_dr * r_hat + du_dphi / r * phi_hat + du_dlam / (r * cphi) * lam_hat
