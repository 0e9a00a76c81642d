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

__all__ = ["SatelliteRecord", "ephemeris_from_rows", "records_of"]


@dataclass(frozen=True)
class SatelliteRecord:
    """One satellite's states (N, 6) in km and km/s, first impacted sample (−1 if none), and
    what its propagation reported besides (``adjustment_m``, ``rate_mismatch_rad_s``)."""

    states: np.ndarray
    impact_index: int
    meta: dict[str, Any] | None = None


class _RecordLike(Protocol):
    states: np.ndarray
    impact_index: int
    meta: dict[str, Any] | None


def records_of(eph: Ephemeris) -> list[SatelliteRecord]:
    out = []
    for j in range(eph.r_km.shape[0]):
        meta = None
        if eph.adjustment_m is not None and eph.rate_mismatch_rad_s is not None:
            meta = {
                "adjustment_m": float(eph.adjustment_m[j]),
                "rate_mismatch_rad_s": float(eph.rate_mismatch_rad_s[j]),
            }
        out.append(
            SatelliteRecord(np.hstack([eph.r_km[j], eph.v_km_s[j]]), int(eph.impact_index[j]), meta)
        )
    return out


def ephemeris_from_rows(t_tdb_s: np.ndarray, rows: Sequence[_RecordLike]) -> Ephemeris:
    """One Ephemeris from per-satellite records (anything with states, impact_index, meta)."""
    states = np.stack([r.states for r in rows])
    metas = [r.meta for r in rows]
    tuned = [m for m in metas if m is not None]
    complete = len(tuned) == len(metas)
    return Ephemeris(
        t_tdb_s,
        states[:, :, :3],
        states[:, :, 3:],
        np.array([r.impact_index for r in rows], dtype=np.int64),
        adjustment_m=np.array([m["adjustment_m"] for m in tuned]) if complete else None,
        rate_mismatch_rad_s=(
            np.array([m["rate_mismatch_rad_s"] for m in tuned]) if complete else None
        ),
    )
