"""Where a bundle's pieces come from: the store (the API) or an in-process run (the CLI)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from service.exports.bundle import ScenarioOutputs
from service.store import EphemerisUnavailable, Store
from service.store.tables import Scenario
from service.time_grid import tdb_offsets

if TYPE_CHECKING:
    from service.spec import ScenarioSpec
    from workers.astro.propagation import Ephemeris
    from workers.pipeline import AnalysisResult

__all__ = ["run_outputs", "stored_outputs"]


def stored_outputs(
    store: Store, scenario: Scenario, render_scene: Callable[..., str]
) -> ScenarioOutputs:
    """A succeeded stored scenario; series and ephemerides are read when a file needs them."""
    spec, sid = scenario.spec, scenario.id
    summary, fields = store.results.summary(sid)
    t_tdb = tdb_offsets(spec["epoch"], spec["step_s"], spec["samples"])
    keys = scenario.satellite_keys

    def read_states(n: int) -> tuple[np.ndarray, np.ndarray]:
        stored = store.results.get_ephemerides([keys[n - 1]]).get(keys[n - 1])
        if stored is None:
            raise EphemerisUnavailable(f"the ephemeris of satellite {n} was evicted from the cache")
        end = stored.impact_index if stored.impact_index >= 0 else t_tdb.size
        return t_tdb[:end], stored.states[:end]

    return ScenarioOutputs(
        label=sid,
        spec=spec,
        summary=summary,
        fields=fields,
        windows=store.results.windows(sid),
        schedule=store.results.schedule(sid),
        satellites=len(keys),
        read_series=lambda first, stop: store.results.series(sid, None, first, stop, 1),
        read_states=read_states,
        render_scene=render_scene,
        software_version=scenario.software_version,
        data_manifest=scenario.data_manifest,
    )


def run_outputs(spec: ScenarioSpec, eph: Ephemeris, result: AnalysisResult) -> ScenarioOutputs:
    """An in-process run (``lunarbeam run --out``): everything is already in memory."""
    from service.exports.czml import scene
    from workers.astro.data import data_manifest
    from workers.satellites import SOFTWARE_VERSION

    def read_states(n: int) -> tuple[np.ndarray, np.ndarray]:
        k = n - 1
        end = int(eph.impact_index[k]) if eph.impact_index[k] >= 0 else eph.t_tdb_s.size
        return eph.t_tdb_s[:end], np.hstack([eph.r_km[k, :end], eph.v_km_s[k, :end]])

    return ScenarioOutputs(
        label=spec.name,
        spec=spec.model_dump(mode="json", exclude_none=True),
        summary=result.summary,
        fields=list(result.series),
        windows=result.windows,
        schedule=result.schedule,
        satellites=eph.r_km.shape[0],
        read_series=lambda first, stop: {k: v[first:stop] for k, v in result.series.items()},
        read_states=read_states,
        render_scene=scene,
        software_version=SOFTWARE_VERSION,
        data_manifest=data_manifest(),
    )
