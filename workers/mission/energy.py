"""Rover energy (beyond the study): a battery charged by the beam and drained by a load.

The beam feeds the load first; a surplus charges the battery through the charge efficiency
η_c, a deficit is drawn from it. Per sample of length Δt (h):
E[n+1] = clip(E[n] + η_c·(P_H[n] − P_load)·Δt, 0, C) when P_H[n] > P_load, else
E[n+1] = clip(E[n] + (P_H[n] − P_load)·Δt, 0, C). E in Wh, powers in W; SOC = E/C.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["BatteryModel", "BatteryResult", "simulate"]


@dataclass(frozen=True)
class BatteryModel:
    load_w: float
    capacity_wh: float
    initial_soc: float = 1.0
    charge_efficiency: float = 0.95


@dataclass(frozen=True)
class BatteryResult:
    soc: np.ndarray
    min_soc: float
    minutes_at_empty: float


@njit(cache=True)
def _simulate(
    power_w: np.ndarray,
    load_w: float,
    capacity_wh: float,
    energy_wh: float,
    eta: float,
    dt_h: float,
) -> np.ndarray:
    out = np.empty(power_w.size)
    for n in range(power_w.size):
        out[n] = energy_wh / capacity_wh
        net = power_w[n] - load_w
        if net > 0.0:
            net *= eta
        energy_wh = min(max(energy_wh + net * dt_h, 0.0), capacity_wh)
    return out


def simulate(power_w: np.ndarray, model: BatteryModel, step_s: float) -> BatteryResult:
    """State of charge (0…1) at each sample (before that sample's power flows)."""
    soc = _simulate(
        np.ascontiguousarray(power_w, dtype=np.float64),
        model.load_w,
        model.capacity_wh,
        model.initial_soc * model.capacity_wh,
        model.charge_efficiency,
        step_s / 3600.0,
    )
    empty = soc <= 1e-12
    return BatteryResult(soc, float(soc.min()), float(np.count_nonzero(empty) * step_s / 60.0))
