"""Formation geometry: argument of latitude, mean rates, phase spread between neighbours,
and each satellite's departure from its slot.

The argument of latitude is u = atan2(r·(ĥ × n̂), r·n̂), with ĥ the orbit normal and n̂ the
ascending node (ẑ × ĥ, normalised) of the osculating orbit at each instant; its mean rate is
the slope of a least-squares line through the unwrapped u(t) (rad/s).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

__all__ = [
    "FormationPass",
    "argument_of_latitude_rad",
    "mean_rate_of_u_rad_s",
    "mean_rate_rad_s",
    "phase_deviation_deg",
    "slot_deviation_deg",
    "unwrapped_rad",
]


def argument_of_latitude_rad(r_km: np.ndarray, v_km_s: np.ndarray) -> np.ndarray:
    """u for (..., 3) positions and velocities in an inertial frame, in (−π, π] (a state
    without angular momentum is measured in the equator plane).

    With ĥ = h/|h|, h = r × v, and the node n̂ = ẑ × ĥ / |ẑ × ĥ| = (−ĥy, ĥx, 0)/√(ĥx² + ĥy²)
    (x̂ for an equatorial orbit): u = atan2(r·(ĥ × n̂), r·n̂), with r·(ĥ × n̂) = ĥ·(n̂ × r).
    Compiled, one state at a time (this runs on every sample of every satellite)."""
    r = np.ascontiguousarray(r_km, dtype=np.float64).reshape(-1, 3)
    v = np.ascontiguousarray(v_km_s, dtype=np.float64).reshape(-1, 3)
    out = np.empty(r.shape[0])
    _argument_of_latitude_kernel(r, v, out)
    return out.reshape(np.shape(r_km)[:-1])


@njit(cache=True, nogil=True)
def _argument_of_latitude_kernel(r: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    for k in range(r.shape[0]):
        rx, ry, rz = r[k, 0], r[k, 1], r[k, 2]
        vx, vy, vz = v[k, 0], v[k, 1], v[k, 2]
        hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
        h = np.sqrt(hx * hx + hy * hy + hz * hz)
        if h == 0.0:
            hx, hy, hz = 0.0, 0.0, 1.0
        else:
            hx, hy, hz = hx / h, hy / h, hz / h
        nxy = np.sqrt(hx * hx + hy * hy)
        if nxy <= 1e-12:
            nx, ny = 1.0, 0.0
        else:
            nx, ny = -hy / nxy, hx / nxy
        along = rx * nx + ry * ny
        across = hx * ny * rz - hy * nx * rz + hz * (nx * ry - ny * rx)
        out[k] = np.arctan2(across, along)


def unwrapped_rad(u_rad: np.ndarray) -> np.ndarray:
    """(K, N) angles made continuous along the last axis: ``np.unwrap`` (a step of π or more
    is taken as a wrap, corrected by the multiple of 2π that brings it into [−π, π)),
    compiled, with the same sums in the same order."""
    u = np.ascontiguousarray(u_rad, dtype=np.float64)
    out = np.empty_like(u)
    _unwrap_kernel(u.reshape(-1, u.shape[-1]), out.reshape(-1, u.shape[-1]))
    return out


@njit(cache=True, nogil=True)
def _unwrap_kernel(u: np.ndarray, out: np.ndarray) -> None:
    two_pi = 2.0 * np.pi
    for k in range(u.shape[0]):
        correction = 0.0
        out[k, 0] = u[k, 0]
        for n in range(1, u.shape[1]):
            d = u[k, n] - u[k, n - 1]
            if abs(d) >= np.pi:
                wrapped = np.mod(d + np.pi, two_pi) - np.pi
                if wrapped == -np.pi and d > 0:
                    wrapped = np.pi
                correction += wrapped - d
            out[k, n] = u[k, n] + correction


def mean_rate_rad_s(t_s: np.ndarray, r_km: np.ndarray, v_km_s: np.ndarray) -> np.ndarray:
    """Least-squares slope of the unwrapped u(t) for (K, N, 3) states: (K,) rad/s."""
    return mean_rate_of_u_rad_s(t_s, argument_of_latitude_rad(r_km, v_km_s))


def mean_rate_of_u_rad_s(t_s: np.ndarray, u_rad: np.ndarray) -> np.ndarray:
    """Least-squares slope of (K, N) arguments of latitude (wrapped) over ``t_s``: (K,) rad/s."""
    u = unwrapped_rad(u_rad)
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
    u = np.ascontiguousarray(u_rad, dtype=np.float64)
    for p in np.unique(plane):
        members = np.flatnonzero(plane == p)
        if members.size < 2:
            per_plane[int(p)] = 0.0
            continue
        order = members[np.argsort(np.mod(nominal_rad[members], 2 * np.pi))]
        nxt = np.roll(order, -1)
        nominal_gap = np.mod(nominal_rad[nxt] - nominal_rad[order], 2 * np.pi)
        worst = np.empty(u.shape[1])
        _spacing_deviation_kernel(u, order, nxt, nominal_gap, worst)
        worst = np.degrees(worst)
        per_sample = np.maximum(per_sample, worst)
        per_plane[int(p)] = float(worst.max())
    return per_sample, per_plane


@njit(cache=True, nogil=True)
def _spacing_deviation_kernel(
    u: np.ndarray, order: np.ndarray, nxt: np.ndarray, nominal_gap: np.ndarray, out: np.ndarray
) -> None:
    """out[n] = max over pairs i of |w(u[nxt[i], n] − u[order[i], n] − nominal_gap[i])| (rad),
    w(x) = x − 2π ⌊(x + π)/2π⌋ the wrap into [−π, π): the spacing of each satellite to the
    next in its plane against the nominal spacing."""
    two_pi = 2.0 * np.pi
    for n in range(u.shape[1]):
        worst = 0.0
        for i in range(order.size):
            x = u[nxt[i], n] - u[order[i], n] - nominal_gap[i]
            worst = max(worst, abs(x - two_pi * np.floor((x + np.pi) / two_pi)))
        out[n] = worst


def slot_deviation_deg(u_rad: np.ndarray, plane: np.ndarray) -> tuple[np.ndarray, dict[int, float]]:
    """Largest departure of a satellite from its slot, per sample (max over satellites) and per
    plane (max over its satellites and time), degrees. A satellite's slot advances with the
    whole constellation: its departure is Δu_k(t) − mean_j Δu_j(t), Δu = u(t) − u(0) unwrapped,
    for (K, N) arguments of latitude ``u_rad``. Unlike the neighbour spacing this sees planes
    drifting against each other, which is what breaks a sparse layout's coverage."""
    advance = unwrapped_rad(u_rad)
    advance -= advance[:, :1]
    return _slot_departure_deg(advance, plane)


def _slot_departure_deg(
    advance_rad: np.ndarray, plane: np.ndarray
) -> tuple[np.ndarray, dict[int, float]]:
    """:func:`slot_deviation_deg` of the advances Δu (K, N), rad."""
    departure = np.degrees(np.abs(advance_rad - advance_rad.mean(axis=0)))
    per_plane = {int(p): float(departure[plane == p].max()) for p in np.unique(plane)}
    return departure.max(axis=0), per_plane


def _merge_max(into: dict[int, float], new: dict[int, float]) -> None:
    for key, value in new.items():
        into[key] = max(into.get(key, value), value)


@dataclass
class FormationPass:
    """The formation metrics of a window taken chunk by chunk in time order (:meth:`add`), so
    that the working set is (K, chunk) whatever the window's length: per sample the worst
    neighbour-spacing deviation and slot departure (deg, as :func:`phase_deviation_deg` and
    :func:`slot_deviation_deg`), their maxima per plane, and per satellite the mean rate of
    u (rad/s: the least-squares slope Σ (t − t̄) u / Σ (t − t̄)², t̄ over the whole window, so
    the sums add across chunks), the mean and least radius (km).

    ``plane`` and ``nominal_rad`` are those of the K satellites passed to :meth:`add`;
    ``t_s`` the window's sample times."""

    plane: np.ndarray
    nominal_rad: np.ndarray
    t_s: np.ndarray
    deviation_deg: np.ndarray = field(init=False)
    slot_deg: np.ndarray = field(init=False)
    deviation_by_plane: dict[int, float] = field(init=False, default_factory=dict)
    slot_by_plane: dict[int, float] = field(init=False, default_factory=dict)
    _tu: np.ndarray = field(init=False)
    _radius_sum: np.ndarray = field(init=False)
    min_radius_km: np.ndarray = field(init=False)
    _start: np.ndarray = field(init=False)
    _last: tuple[np.ndarray, np.ndarray] | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        k, n = self.plane.size, self.t_s.size
        self.deviation_deg, self.slot_deg = np.zeros(n), np.zeros(n)
        self._tu, self._radius_sum = np.zeros(k), np.zeros(k)
        self.min_radius_km = np.full(k, np.inf)
        self._centred = self.t_s - self.t_s.mean()

    def add(self, first: int, r_km: np.ndarray, v_km_s: np.ndarray) -> None:
        """The states (K, C, 3) of samples ``first`` … ``first`` + C − 1, the chunk after
        the last one added."""
        u = argument_of_latitude_rad(r_km, v_km_s)
        if self._last is None:  # Δu continuous across chunks, as one unwrap of the window
            advance = unwrapped_rad(u)
            self._start = advance[:, :1].copy()
        else:
            wrapped, unwrapped = self._last
            advance = unwrapped_rad(np.hstack([wrapped, u]))[:, 1:] - wrapped + unwrapped
        self._last = (u[:, -1:], advance[:, -1:])
        stop = first + u.shape[1]
        self._tu += advance @ self._centred[first:stop]
        radius = np.sqrt(np.einsum("knj,knj->kn", r_km, r_km))
        self._radius_sum += radius.sum(axis=1)
        self.min_radius_km = np.minimum(self.min_radius_km, radius.min(axis=1))
        if self.plane.size < 2:
            return
        deviation, by_plane = phase_deviation_deg(u, self.plane, self.nominal_rad)
        slot, slot_by_plane = _slot_departure_deg(advance - self._start, self.plane)
        self.deviation_deg[first:stop], self.slot_deg[first:stop] = deviation, slot
        _merge_max(self.deviation_by_plane, by_plane)
        _merge_max(self.slot_by_plane, slot_by_plane)

    @property
    def mean_rate_rad_s(self) -> np.ndarray:
        return self._tu / (self._centred @ self._centred)

    @property
    def mean_radius_km(self) -> np.ndarray:
        return self._radius_sum / self.t_s.size
