"""Several receivers: which satellite beams which receiver at each sample.

Each satellite beams at most one receiver and each receiver receives at most one beam. Per
sample, a receiver first keeps its satellite while the minimum dwell has not passed and it
still sees it (the hysteresis of ``workers.mission.selection``); the others are assigned among
the satellites left by the rule:

* ``min_range`` — greedy by range: the visible (receiver, satellite) pair of shortest range
  first, then the next shortest among the free ones, … (the study's rule, pair by pair);
* ``max_total_power`` — the assignment that maximises the sum of the receivers' harvested
  power (Hungarian method, ``scipy.optimize.linear_sum_assignment``);
* ``max_min_power`` — fairness: as many receivers linked as can be, then the largest power
  of the least-served of them, then the largest sum (the threshold t is the largest for which
  a matching of that size uses only pairs of power ≥ t).

Scores are (R, K, N): higher is better (−range for ``min_range``, power in W otherwise);
``visible`` likewise. The result is (R, N): satellite numbers from 1, 0 for none.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["RULES", "assign"]

RULES = ("min_range", "max_total_power", "max_min_power")


def _greedy(score: np.ndarray, ok: np.ndarray) -> list[tuple[int, int]]:
    rows, cols = np.nonzero(ok)
    order = np.argsort(-score[rows, cols], kind="stable")
    taken_r: set[int] = set()
    taken_k: set[int] = set()
    pairs = []
    for i in order:
        r, k = int(rows[i]), int(cols[i])
        if r not in taken_r and k not in taken_k:
            pairs.append((r, k))
            taken_r.add(r)
            taken_k.add(k)
    return pairs


def _matching(value: np.ndarray, ok: np.ndarray) -> list[tuple[int, int]]:
    """The assignment maximising the sum of ``value`` over allowed pairs, as many pairs as
    can be (an allowed pair is worth more than any sum of values without it)."""
    span = float(np.abs(value[ok]).sum()) + 1.0 if ok.any() else 1.0
    weight = np.where(ok, value + 2.0 * span, 0.0)
    rows, cols = linear_sum_assignment(weight, maximize=True)
    return [(int(r), int(k)) for r, k in zip(rows, cols, strict=True) if ok[r, k]]


def _fair(power: np.ndarray, ok: np.ndarray) -> list[tuple[int, int]]:
    size = len(_matching(np.zeros_like(power), ok))
    if size == 0:
        return []
    levels = np.unique(power[ok])
    lo, hi = 0, levels.size - 1  # the largest threshold keeping a matching of ``size``
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if len(_matching(np.zeros_like(power), ok & (power >= levels[mid]))) == size:
            lo = mid
        else:
            hi = mid - 1
    return _matching(power, ok & (power >= levels[lo]))


def assign(
    score: np.ndarray, visible: np.ndarray, rule: str, step_s: float, min_dwell_s: float = 0.0
) -> np.ndarray:
    """The satellite (1-based, 0 none) each of R receivers receives from at each of N samples,
    from (R, K, N) scores and visibility (module docstring)."""
    if rule not in RULES:
        raise ValueError(f"unknown assignment rule {rule!r}; known: {RULES}")
    n_r, _, n = score.shape
    dwell = min_dwell_s / step_s
    chosen = np.zeros((n_r, n), dtype=np.int32)
    current = np.full(n_r, -1)
    since = np.zeros(n_r, dtype=int)
    pick = {"min_range": _greedy, "max_total_power": _matching, "max_min_power": _fair}[rule]
    for j in range(n):
        ok = visible[:, :, j].copy()
        kept = [
            r for r in range(n_r) if current[r] >= 0 and ok[r, current[r]] and j - since[r] < dwell
        ]
        for r in kept:
            ok[r, :] = False
            ok[:, current[r]] = False
        pairs = pick(score[:, :, j], ok) if ok.any() else []
        new = {r: -1 for r in range(n_r) if r not in kept}
        new.update(dict(pairs))
        for r, k in new.items():
            if k != current[r]:
                current[r], since[r] = k, j
        for r in range(n_r):
            chosen[r, j] = current[r] + 1
    return chosen
