"""Formation geometry: argument of latitude, mean rates, phase spread between neighbours,
and each satellite's departure from its slot.

The argument of latitude is u = atan2(r·(ĥ × n̂), r·n̂), with ĥ the orbit normal and n̂ the
ascending node (ẑ × ĥ, normalised) of the osculating orbit at each instant; its mean rate is
the slope of a least-squares line through the unwrapped u(t) (rad/s).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "argument_of_latitude_rad",
    "mean_rate_of_u_rad_s",
    "mean_rate_rad_s",
    "phase_deviation_deg",
    "slot_deviation_deg",
]


def argument_of_latitude_rad(r_km: np.ndarray, v_km_s: np.ndarray) -> np.ndarray:
    """u for (..., 3) positions and velocities in an inertial frame, in (−π, π] (a state
    without angular momentum is measured in the equator plane).

    With ĥ = h/|h|, h = r × v, and the node n̂ = ẑ × ĥ / |ẑ × ĥ| = (−ĥy, ĥx, 0)/√(ĥx² + ĥy²)
    (x̂ for an equatorial orbit): u = atan2(r·(ĥ × n̂), r·n̂), with r·(ĥ × n̂) = ĥ·(n̂ × r).
    Written out by components (no ``np.cross``: this runs on every sample of every
    satellite)."""
    rx, ry, rz = r_km[..., 0], r_km[..., 1], r_km[..., 2]
    vx, vy, vz = v_km_s[..., 0], v_km_s[..., 1], v_km_s[..., 2]
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    h = np.sqrt(hx * hx + hy * hy + hz * hz)
    still = h == 0
    h = np.where(still, 1.0, h)
    hx, hy, hz = (
        np.where(still, 0.0, hx / h),
        np.where(still, 0.0, hy / h),
        np.where(still, 1.0, hz / h),
    )
    nxy = np.sqrt(hx * hx + hy * hy)
    equatorial = nxy <= 1e-12
    nxy = np.where(equatorial, 1.0, nxy)
    nx, ny = np.where(equatorial, 1.0, -hy / nxy), np.where(equatorial, 0.0, hx / nxy)
    along = rx * nx + ry * ny
    across = hx * ny * rz - hy * nx * rz + hz * (nx * ry - ny * rx)
    return np.arctan2(across, along)


def mean_rate_rad_s(t_s: np.ndarray, r_km: np.ndarray, v_km_s: np.ndarray) -> np.ndarray:
    """Least-squares slope of the unwrapped u(t) for (K, N, 3) states: (K,) rad/s."""
    return mean_rate_of_u_rad_s(t_s, argument_of_latitude_rad(r_km, v_km_s))


def mean_rate_of_u_rad_s(t_s: np.ndarray, u_rad: np.ndarray) -> np.ndarray:
    """Least-squares slope of (K, N) arguments of latitude (wrapped) over ``t_s``: (K,) rad/s."""
    u = np.unwrap(u_rad, axis=-1)
    t = t_s - t_s.mean()
    return (u - u.mean(axis=-1, keepdims=True)) @ t / (t @ t)


def phase_deviation_deg(
    u_rad: np.ndarray, plane: np.ndarray, nominal_rad: np.ndarray
) -> tuple[np.ndarray, dict[int, float]]:
    """Largest deviation of neighbour spacing from the nominal spacing, per sample (max over
    planes) and per plane (max over time), degrees. ``u_rad`` is (K, N); ``nominal_rad`` the
    satellites' nominal phases (K,), e.g. their initial true anomalies plus ω."""
    per_sample = np.zeros(u_rad.shape[1])
    per_plane: dict[int, float] = {}
    for p in np.unique(plane):
        members = np.flatnonzero(plane == p)
        if members.size < 2:
            per_plane[int(p)] = 0.0
            continue
        order = members[np.argsort(np.mod(nominal_rad[members], 2 * np.pi))]
        nxt = np.roll(order, -1)
        nominal_gap = np.mod(nominal_rad[nxt] - nominal_rad[order], 2 * np.pi)
        gap = np.mod(u_rad[nxt] - u_rad[order], 2 * np.pi)
        deviation = np.abs((gap - nominal_gap[:, None] + np.pi) % (2 * np.pi) - np.pi)
        worst = np.degrees(deviation.max(axis=0))
        per_sample = np.maximum(per_sample, worst)
        per_plane[int(p)] = float(worst.max())
    return per_sample, per_plane


def slot_deviation_deg(u_rad: np.ndarray, plane: np.ndarray) -> tuple[np.ndarray, dict[int, float]]:
    """Largest departure of a satellite from its slot, per sample (max over satellites) and per
    plane (max over its satellites and time), degrees. A satellite's slot advances with the
    whole constellation: its departure is Δu_k(t) − mean_j Δu_j(t), Δu = u(t) − u(0) unwrapped,
    for (K, N) arguments of latitude ``u_rad``. Unlike the neighbour spacing this sees planes
    drifting against each other, which is what breaks a sparse layout's coverage."""
    advance = np.unwrap(u_rad, axis=-1)
    advance -= advance[:, :1]
    departure = np.degrees(np.abs(advance - advance.mean(axis=0)))
    per_plane = {int(p): float(departure[plane == p].max()) for p in np.unique(plane)}
    return departure.max(axis=0), per_plane
