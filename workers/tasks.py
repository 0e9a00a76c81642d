"""What a worker does with a claimed task: propagate a batch, or analyse a scenario.

Outputs are written in the same transaction that marks the task done (after the store has
checked that this worker still holds the lease), so a killed worker leaves nothing partial and
a re-claimed task starts clean.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np

from service.spec import ScenarioSpec
from service.store import Claim, Store, StoredEphemeris
from workers.astro.propagation import Ephemeris
from workers.pipeline import (
    analyse,
    ephemeris_from_rows,
    grid_of,
    propagate_batch,
    records_of,
)

__all__ = ["run_task"]

log = logging.getLogger("lunarbeam.worker")
Progress = Callable[[float], None]


def _propagate(
    store: Store, claim: Claim, worker_id: str, spec: ScenarioSpec, progress: Progress, threads: int
) -> None:
    keys = store.scenarios.get(claim.scenario_id).satellite_keys
    cached = store.results.cached_keys(keys[i] for i in claim.satellites)
    todo = [i for i in claim.satellites if keys[i] not in cached]
    entries: dict[str, StoredEphemeris] = {}
    if todo:
        eph = propagate_batch(spec, todo, threads=threads, progress=progress)
        for i, record in zip(todo, records_of(eph), strict=True):
            entries[keys[i]] = StoredEphemeris(record.states, record.impact_index, record.meta)
    with store.db.write() as s:
        store.results.put_ephemerides(s, entries)
        store.queue.complete(s, claim, worker_id)
    store.results.evict(store.scenarios.active_keys())
    log.info(
        "propagated",
        extra={
            "scenario_id": claim.scenario_id,
            "satellites": len(todo),
            "cached": len(claim.satellites) - len(todo),
        },
    )


_LAST_EPHEMERIS: dict[tuple[str, ...], Ephemeris] = {}


def _ephemeris_for(store: Store, keys: list[str], t_tdb_s: np.ndarray) -> Ephemeris:
    """The scenario's stored ephemerides as one array. The last set is kept in memory, since
    the points of a sweep (and reruns with another link) analyse the same satellites."""
    wanted = tuple(keys)
    if wanted in _LAST_EPHEMERIS:
        return _LAST_EPHEMERIS[wanted]
    stored = store.results.get_ephemerides(keys)
    missing = [k for k in keys if k not in stored]
    if missing:
        raise RuntimeError(f"{len(missing)} ephemerides missing from the cache (evicted?)")
    eph = ephemeris_from_rows(t_tdb_s, [stored[k] for k in keys])
    _LAST_EPHEMERIS.clear()
    _LAST_EPHEMERIS[wanted] = eph
    return eph


def _analyse(
    store: Store, claim: Claim, worker_id: str, spec: ScenarioSpec, progress: Progress
) -> None:
    keys = store.scenarios.get(claim.scenario_id).satellite_keys
    eph = _ephemeris_for(store, keys, grid_of(spec).t_tdb_s)
    progress(0.3)
    result = analyse(spec, eph)
    progress(0.8)
    with store.db.write() as s:
        store.queue.complete(s, claim, worker_id)
        store.results.put_results(
            s, claim.scenario_id, result.summary, result.series, result.windows
        )
    log.info("analysed", extra={"scenario_id": claim.scenario_id})


def run_task(store: Store, claim: Claim, worker_id: str, progress: Progress, threads: int) -> None:
    spec = ScenarioSpec.model_validate(claim.spec)
    if claim.kind == "propagate":
        _propagate(store, claim, worker_id, spec, progress, threads)
    elif claim.kind == "analyse":
        _analyse(store, claim, worker_id, spec, progress)
    else:
        raise ValueError(f"unknown task kind {claim.kind!r}")
