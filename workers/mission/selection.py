"""Satellite selection: which visible satellite beams at each sample.

* ``min_range`` — the study's SSM (docs/physics.md §5): the visible satellite of shortest range;
* ``max_power`` — the visible satellite that delivers the most power to a chosen panel;
* hysteresis ``min_dwell_s`` — once linked, keep the current satellite until the link has
  lasted ``min_dwell_s`` (unless it is lost), then re-select; 0 reproduces the pure rule.

Selected satellites are numbered from 1; 0 means no satellite in view. Ties go to the lower
number (as ``argmax`` does).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["count_handovers", "select"]


@njit(cache=True)
def _select_kernel(score: np.ndarray, visible: np.ndarray, dwell_samples: float) -> np.ndarray:
    k_count, n_count = score.shape
    out = np.zeros(n_count, dtype=np.int32)
    current = -1
    since = 0
    for n in range(n_count):
        if current >= 0 and visible[current, n] and (n - since) < dwell_samples:
            out[n] = current + 1
            continue
        best = -1
        best_score = -np.inf
        for k in range(k_count):
            if visible[k, n] and score[k, n] > best_score:
                best = k
                best_score = score[k, n]
        if best != current:
            current = best
            since = n
        out[n] = current + 1
    return out


def select(
    score: np.ndarray, visible: np.ndarray, step_s: float, min_dwell_s: float = 0.0
) -> np.ndarray:
    """Selected satellite (1-based, 0 = none) per sample from a (K, N) score (higher is better:
    −range for ``min_range``, power for ``max_power``) and visibility."""
    if score.shape != visible.shape:
        raise ValueError("score and visible must have the same shape")
    return _select_kernel(
        np.ascontiguousarray(score, dtype=np.float64),
        np.ascontiguousarray(visible),
        float(min_dwell_s) / float(step_s),
    )


def count_handovers(selected: np.ndarray) -> int:
    """Number of samples where the link passes directly from one satellite to another."""
    prev, cur = selected[:-1], selected[1:]
    return int(np.count_nonzero((prev > 0) & (cur > 0) & (prev != cur)))
