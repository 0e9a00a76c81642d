"""Storage: tables, queries and queue operations. The one place that writes SQL."""

from __future__ import annotations

from service.settings import Settings
from service.store.database import Database
from service.store.errors import (
    EphemerisUnavailable,
    IdempotencyConflict,
    ResultsNotReady,
    ScenarioNotFound,
    StoreError,
)
from service.store.keys import ANONYMOUS, KeyStore, NewKey, Principal
from service.store.queue import Claim, LeaseLost, TaskQueue
from service.store.results import ResultStore, StoredEphemeris
from service.store.scenarios import NewScenario, ScenarioPage, ScenarioStore
from service.store.sweeps import SweepNotFound, SweepStore

__all__ = [
    "ANONYMOUS",
    "Claim",
    "Database",
    "EphemerisUnavailable",
    "IdempotencyConflict",
    "KeyStore",
    "LeaseLost",
    "NewKey",
    "NewScenario",
    "Principal",
    "ResultStore",
    "ResultsNotReady",
    "ScenarioNotFound",
    "ScenarioPage",
    "Store",
    "StoreError",
    "StoredEphemeris",
    "SweepNotFound",
]


class Store:
    """The storage facade the API and the workers share."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.db = Database(settings.database_url)
        self.scenarios = ScenarioStore(self.db)
        self.keys = KeyStore(self.db)
        self.sweeps = SweepStore(self.db)
        self.queue = TaskQueue(self.db, settings.worker_lease_s, settings.task_max_attempts)
        self.results = ResultStore(
            self.db, settings.series_chunk_samples, settings.ephemeris_cache_bytes
        )

    def close(self) -> None:
        self.db.dispose()
