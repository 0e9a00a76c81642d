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
    without angular momentum is measured in the equator plane)."""
    h = np.cross(r_km, v_km_s)
    h_norm = np.linalg.norm(h, axis=-1, keepdims=True)
    h_hat = np.where(h_norm > 0, h / np.where(h_norm > 0, h_norm, 1.0), [0.0, 0.0, 1.0])
    node = np.cross(np.broadcast_to([0.0, 0.0, 1.0], h.shape), h_hat)
    norm = np.linalg.norm(node, axis=-1, keepdims=True)
    node = np.where(norm > 1e-12, node / np.where(norm > 0, norm, 1.0), [1.0, 0.0, 0.0])
    q = np.cross(h_hat, node)
    return np.arctan2(np.sum(r_km * q, axis=-1), np.sum(r_km * node, axis=-1))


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
