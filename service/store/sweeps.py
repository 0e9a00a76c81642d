"""Sweep records: a base scenario, its grid, and the scenario made for each point."""

from __future__ import annotations

import uuid

from sqlalchemy import select

from service.store.database import Database
from service.store.db import now_utc
from service.store.errors import StoreError
from service.store.tables import Scenario, Sweep

__all__ = ["SweepNotFound", "SweepStore"]


class SweepNotFound(StoreError):
    status = 404
    title = "Sweep not found"

    def __init__(self, sweep_id: str) -> None:
        super().__init__(f"no sweep with id {sweep_id}")


class SweepStore:
    def __init__(self, db: Database) -> None:
        self.db = db

    def create(
        self,
        *,
        name: str,
        base: dict,
        parameters: list[dict],
        points: list[dict],
        owner: str | None,
    ) -> Sweep:
        with self.db.write() as s:
            sweep = Sweep(
                id=str(uuid.uuid4()),
                owner=owner,
                name=name,
                base=base,
                parameters=parameters,
                points=points,
                created_at=now_utc(),
            )
            s.add(sweep)
            return sweep

    def get(self, sweep_id: str, owner: str | None = None) -> tuple[Sweep, dict[str, Scenario]]:
        """The sweep and its scenarios by id (another owner's sweep is not found)."""
        with self.db.read() as s:
            sweep = s.get(Sweep, sweep_id)
            if sweep is None or (owner is not None and sweep.owner != owner):
                raise SweepNotFound(sweep_id)
            ids = [p["scenario_id"] for p in sweep.points]
            scenarios = {
                sc.id: sc for sc in s.scalars(select(Scenario).where(Scenario.id.in_(ids)))
            }
            return sweep, scenarios
