"""Drift-free deployment: initial semi-major axes tuned so that every satellite's mean rate of
argument of latitude equals the nominal orbit's.

Under a real lunar field the short-period terms differ with the starting position, so equal
osculating elements give unequal *mean* motions and the formation disperses. For each
satellite the osculating a is corrected by secant iterations on
f(a) = ů(a) − ů_nominal, started from the first-order step δa = −(2/3)(a/n)·f (from
n ∝ a^(−3/2)), where ů is fitted over a short propagation (``fit_s``, one day by default) with
the scenario's own force model. The nominal orbit is the first satellite's elements at ν = 0
(the constellation's reference), so the result does not depend on how satellites are
batched. Stops when |f| < ``tol_rad_s`` (1e-11 rad/s ≈ 0.001° over 27 days) or after
``max_iter``. With a point-mass Moon all rates agree already and nothing changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from workers.astro.elements import cartesian_from_elements
from workers.astro.forces.model import ForceModel
from workers.astro.frames import Frame, rotation_to_icrf
from workers.astro.propagation import IntegratorSettings, propagate
from workers.astro.time import SampleGrid
from workers.mission.constellation import ElementSet
from workers.mission.formation import mean_rate_rad_s

__all__ = ["MeanRateResult", "mean_rate_states"]


@dataclass(frozen=True)
class MeanRateResult:
    """Adjusted MOON_ICRF states (K, 6), a adjustments (m) and residual rate mismatch (rad/s)."""

    states: np.ndarray
    adjustment_m: np.ndarray
    rate_mismatch_rad_s: np.ndarray


def _states(
    els: ElementSet, a_km: np.ndarray, idx: np.ndarray, gm: float, t0_tdb_s: float
) -> np.ndarray:
    r, v = cartesian_from_elements(
        a_km, els.e[idx], els.i_rad[idx], els.raan_rad[idx], els.argp_rad[idx], els.ta_rad[idx], gm
    )
    rot = rotation_to_icrf(Frame(els.frame), t0_tdb_s)
    matrix = rot.matrix if rot.matrix.ndim == 2 else rot.matrix[0]
    return np.hstack([r @ matrix.T, v @ matrix.T])


def mean_rate_states(
    els: ElementSet,
    indices: list[int],
    grid: SampleGrid,
    model: ForceModel,
    gm_km3_s2: float,
    settings: IntegratorSettings,
    fit_s: float = 86400.0,
    tol_rad_s: float = 1e-11,
    max_iter: int = 8,
) -> MeanRateResult:
    """Tune the semi-major axes of satellites ``indices`` (0-based) of ``els``."""
    step = 60.0
    fit = SampleGrid(
        grid.start_utc, step, int(min(fit_s, max(grid.duration_s, 3 * 3600.0)) // step) + 1
    )
    t = fit.offsets_s
    t0 = grid.start_tdb_s

    def rates(a_km: np.ndarray, idx: np.ndarray) -> np.ndarray:
        eph = propagate(_states(els, a_km, idx, gm_km3_s2, t0), fit, model, settings=settings)
        return mean_rate_rad_s(t, eph.r_km, eph.v_km_s)

    nominal = ElementSet(
        els.frame,
        els.a_km[:1],
        els.e[:1],
        els.i_rad[:1],
        els.raan_rad[:1],
        els.argp_rad[:1],
        np.zeros(1),
        els.plane[:1],
    )
    target = rates_of(nominal, model, fit, gm_km3_s2, t0, settings)
    idx = np.asarray(indices)
    a0 = els.a_km[idx].copy()
    f0 = rates(a0, idx) - target
    n = np.sqrt(gm_km3_s2 / a0**3)
    a1 = np.where(np.abs(f0) < tol_rad_s, a0, a0 * (1.0 - (2.0 / 3.0) * f0 / n))
    f1 = np.where(np.abs(f0) < tol_rad_s, f0, np.nan)
    active = np.abs(f0) >= tol_rad_s
    if active.any():
        f1[active] = rates(a1[active], idx[active]) - target
    for _ in range(max_iter):
        active = np.abs(f1) >= tol_rad_s
        if not active.any():
            break
        denom = f1 - f0
        safe = active & (np.abs(denom) > 0)
        a2 = a1.copy()
        a2[safe] = a1[safe] - f1[safe] * (a1[safe] - a0[safe]) / denom[safe]
        a0, f0 = a1, f1.copy()
        a1 = a2
        f1 = f0.copy()
        f1[active] = rates(a1[active], idx[active]) - target
    return MeanRateResult(_states(els, a1, idx, gm_km3_s2, t0), (a1 - els.a_km[idx]) * 1000.0, f1)


def rates_of(
    els: ElementSet,
    model: ForceModel,
    fit: SampleGrid,
    gm: float,
    t0: float,
    settings: IntegratorSettings,
) -> np.ndarray:
    eph = propagate(
        _states(els, els.a_km, np.arange(els.count), gm, t0), fit, model, settings=settings
    )
    return mean_rate_rad_s(fit.offsets_s, eph.r_km, eph.v_km_s)
