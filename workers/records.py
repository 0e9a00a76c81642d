"""One satellite's propagated states as stored in the ephemeris cache, and back.

A batch's :class:`~workers.astro.propagation.Ephemeris` is split into one
:class:`SatelliteRecord` per satellite (the unit the cache keys and stores), and a scenario's
records are joined into one ephemeris for the analysis.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from workers.astro.propagation import Ephemeris

__all__ = ["TUNING_FIELDS", "SatelliteRecord", "ephemeris_from_rows", "records_of"]

# What a tuned deployment reports per satellite (``Ephemeris`` fields, record ``meta`` keys).
TUNING_FIELDS = ("adjustment_m", "rate_mismatch_rad_s", "mean_a_residual_m")


@dataclass(frozen=True)
class SatelliteRecord:
    """One satellite's states (N, 6) in km and km/s, first impacted sample (−1 if none), and
    what its deployment reported besides (``TUNING_FIELDS``)."""

    states: np.ndarray
    impact_index: int
    meta: dict[str, Any] | None = None


class _RecordLike(Protocol):
    states: np.ndarray
    impact_index: int
    meta: dict[str, Any] | None


def records_of(eph: Ephemeris) -> list[SatelliteRecord]:
    tuned = {f: getattr(eph, f) for f in TUNING_FIELDS if getattr(eph, f) is not None}
    return [
        SatelliteRecord(
            np.hstack([eph.r_km[j], eph.v_km_s[j]]),
            int(eph.impact_index[j]),
            {f: float(values[j]) for f, values in tuned.items()} or None,
        )
        for j in range(eph.r_km.shape[0])
    ]


def ephemeris_from_rows(t_tdb_s: np.ndarray, rows: Sequence[_RecordLike]) -> Ephemeris:
    """One Ephemeris from per-satellite records (anything with states, impact_index, meta);
    a tuning field is kept when every record has it."""
    states = np.stack([r.states for r in rows])
    metas = [r.meta or {} for r in rows]
    tuned = {
        f: np.array([m[f] for m in metas]) for f in TUNING_FIELDS if all(f in m for m in metas)
    }
    return Ephemeris(
        t_tdb_s,
        states[:, :, :3],
        states[:, :, 3:],
        np.array([r.impact_index for r in rows], dtype=np.int64),
        **tuned,
    )
