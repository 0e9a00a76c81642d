"""Satellite selection: which visible satellite beams at each sample.

* ``min_range`` — the study's SSM (docs/physics.md §5): the visible satellite of shortest range;
* ``max_power`` — the visible satellite that delivers the most power to a chosen panel;
* hysteresis ``min_dwell_s`` — once linked, keep the current satellite until the link has
  lasted ``min_dwell_s`` (unless it is lost), then re-select; 0 reproduces the pure rule;
* satellites on their own power (``select_powered``) — only a satellite whose battery can
  carry the laser through the sample may beam (``workers.mission.satellite_power``); each
  battery is stepped as the selection goes, since who beams now decides who can beam later.

Selected satellites are numbered from 1; 0 means no satellite in view. Ties go to the lower
number (as ``argmax`` does).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from workers.mission.satellite_power import PowerBus

__all__ = ["count_handovers", "select", "select_powered"]

_UNLIMITED = np.array([0.0, np.inf, np.inf, -np.inf, 0.0, 0.0, 0.0])


@njit(cache=True)
def _select_kernel(
    score: np.ndarray,
    visible: np.ndarray,
    dwell_samples: float,
    lit: np.ndarray,
    bus: np.ndarray,
    energy: np.ndarray,
) -> np.ndarray:
    """The selection, and with a battery (``energy`` of shape (K, N); (0, 0) for none) each
    satellite's energy (Wh) at the end of each sample. ``bus`` is ``PowerBus.as_array``:
    P_array, E_max, E₀, floor, P_house, P_laser, Δt (h)."""
    k_count, n_count = score.shape
    powered = energy.shape[0] > 0
    array_w, capacity, e0, floor, house, laser, step_h = (
        bus[0], bus[1], bus[2], bus[3], bus[4], bus[5], bus[6]
    )  # fmt: skip
    stored = np.full(k_count, e0)
    out = np.zeros(n_count, dtype=np.int32)
    current = -1
    since = 0
    able = np.empty(k_count, dtype=np.bool_)
    for n in range(n_count):
        for k in range(k_count):
            able[k] = visible[k, n]
            if powered and able[k]:
                net = lit[k, n] * array_w - house - laser
                able[k] = stored[k] + net * step_h >= floor
        if current >= 0 and able[current] and (n - since) < dwell_samples:
            chosen = current
        else:
            chosen = -1
            best_score = -np.inf
            for k in range(k_count):
                if able[k] and score[k, n] > best_score:
                    chosen = k
                    best_score = score[k, n]
            if chosen != current:
                current = chosen
                since = n
        out[n] = chosen + 1
        if powered:
            for k in range(k_count):
                draw = house + (laser if k == chosen else 0.0)
                level = stored[k] + (lit[k, n] * array_w - draw) * step_h
                stored[k] = min(max(level, 0.0), capacity)
                energy[k, n] = stored[k]
    return out


def _checked(score: np.ndarray, visible: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if score.shape != visible.shape:
        raise ValueError("score and visible must have the same shape")
    return np.ascontiguousarray(score, dtype=np.float64), np.ascontiguousarray(visible)


def select(
    score: np.ndarray, visible: np.ndarray, step_s: float, min_dwell_s: float = 0.0
) -> np.ndarray:
    """Selected satellite (1-based, 0 = none) per sample from a (K, N) score (higher is better:
    −range for ``min_range``, power for ``max_power``) and visibility."""
    score, visible = _checked(score, visible)
    return _select_kernel(
        score, visible, float(min_dwell_s) / float(step_s), np.zeros((0, 0)), _UNLIMITED,
        np.zeros((0, 0)),
    )  # fmt: skip


def select_powered(
    score: np.ndarray,
    visible: np.ndarray,
    step_s: float,
    min_dwell_s: float,
    lit: np.ndarray,
    bus: PowerBus,
) -> tuple[np.ndarray, np.ndarray]:
    """As ``select``, among the satellites whose battery can carry the laser through the
    sample (sunlit fraction ``lit`` (K, N)); returns the selection and each satellite's state
    of charge (K, N, fraction 0…1) at the end of each sample."""
    score, visible = _checked(score, visible)
    energy = np.empty(score.shape)
    chosen = _select_kernel(
        score, visible, float(min_dwell_s) / float(step_s),
        np.ascontiguousarray(lit, dtype=np.float64), bus.as_array(step_s), energy,
    )  # fmt: skip
    return chosen, energy / bus.capacity_wh


def count_handovers(selected: np.ndarray) -> int:
    """Number of samples where the link passes directly from one satellite to another."""
    prev, cur = selected[:-1], selected[1:]
    return int(np.count_nonzero((prev > 0) & (cur > 0) & (prev != cur)))
