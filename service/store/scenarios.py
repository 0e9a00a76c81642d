"""Scenario records: create (with their tasks), read, list with cursors, cancel, delete."""

from __future__ import annotations

import base64
import uuid
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import delete, select, tuple_, update

from service.store.database import Database
from service.store.db import now_utc
from service.store.errors import ScenarioNotFound
from service.store.tables import EphemerisEntry, Scenario, Task

__all__ = ["ACTIVE", "ScenarioPage", "ScenarioStore"]

ACTIVE = ("queued", "running")


@dataclass(frozen=True)
class ScenarioPage:
    data: list[Scenario]
    next_cursor: str | None


def _encode_cursor(row: Scenario) -> str:
    text = f"{row.created_at.isoformat()}|{row.id}"
    return base64.urlsafe_b64encode(text.encode()).decode().rstrip("=")


def _decode_cursor(cursor: str) -> tuple[datetime, str]:
    try:
        text = base64.urlsafe_b64decode(cursor + "=" * (-len(cursor) % 4)).decode()
        stamp, scenario_id = text.split("|", 1)
        return datetime.fromisoformat(stamp), scenario_id
    except (ValueError, UnicodeDecodeError):
        raise ValueError("cursor is not one this service issued") from None


class ScenarioStore:
    def __init__(self, db: Database) -> None:
        self.db = db

    def create(
        self,
        *,
        spec: dict[str, Any],
        name: str,
        satellite_keys: list[str],
        batch_size: int,
        software_version: str,
        data_manifest: list[dict],
    ) -> Scenario:
        """Store a scenario and its tasks: one propagation task per batch of satellites whose
        ephemeris is not cached yet, then one analysis task (queued at once if none)."""
        now = now_utc()
        with self.db.write() as s:
            cached = set(
                s.scalars(
                    select(EphemerisEntry.key).where(EphemerisEntry.key.in_(set(satellite_keys)))
                )
            )
            for key in cached:
                s.execute(
                    update(EphemerisEntry).where(EphemerisEntry.key == key).values(last_used_at=now)
                )
            scenario = Scenario(
                id=str(uuid.uuid4()),
                name=name,
                status="queued",
                stage="queued",
                progress=0.0,
                spec=spec,
                satellite_keys=satellite_keys,
                software_version=software_version,
                data_manifest=data_manifest,
                created_at=now,
            )
            s.add(scenario)
            s.flush()
            missing, seen = [], set()
            for i, key in enumerate(satellite_keys):
                if key not in cached and key not in seen:
                    missing.append(i)
                    seen.add(key)
            for b in range(0, len(missing), batch_size):
                s.add(
                    Task(
                        scenario_id=scenario.id,
                        kind="propagate",
                        satellites=missing[b : b + batch_size],
                        status="queued",
                        created_at=now,
                    )
                )
            s.add(
                Task(
                    scenario_id=scenario.id,
                    kind="analyse",
                    satellites=list(range(len(satellite_keys))),
                    status="waiting" if missing else "queued",
                    created_at=now,
                )
            )
            return scenario

    def get(self, scenario_id: str) -> Scenario:
        with self.db.read() as s:
            scenario = s.get(Scenario, scenario_id)
            if scenario is None:
                raise ScenarioNotFound(scenario_id)
            return scenario

    def page(self, *, status: str | None, limit: int, cursor: str | None) -> ScenarioPage:
        """Newest first; ``next_cursor`` continues after the last row returned."""
        query = (
            select(Scenario)
            .order_by(Scenario.created_at.desc(), Scenario.id.desc())
            .limit(limit + 1)
        )
        if status is not None:
            query = query.where(Scenario.status == status)
        if cursor is not None:
            stamp, last_id = _decode_cursor(cursor)
            query = query.where(tuple_(Scenario.created_at, Scenario.id) < tuple_(stamp, last_id))
        with self.db.read() as s:
            rows = list(s.scalars(query))
        more = len(rows) > limit
        rows = rows[:limit]
        return ScenarioPage(rows, _encode_cursor(rows[-1]) if more and rows else None)

    def cancel_or_delete(self, scenario_id: str) -> str:
        """Cancel a queued or running scenario (returns "cancelled"); delete a finished one
        with all its results (returns "deleted")."""
        now = now_utc()
        with self.db.write() as s:
            scenario = s.get(Scenario, scenario_id, with_for_update=True)
            if scenario is None:
                raise ScenarioNotFound(scenario_id)
            if scenario.status in ACTIVE:
                scenario.status, scenario.stage, scenario.finished_at = (
                    "cancelled",
                    "cancelled",
                    now,
                )
                s.execute(
                    update(Task)
                    .where(
                        Task.scenario_id == scenario_id,
                        Task.status.in_(("waiting", "queued", "running")),
                    )
                    .values(status="cancelled", finished_at=now)
                )
                return "cancelled"
            s.execute(delete(Task).where(Task.scenario_id == scenario_id))
            s.delete(scenario)
            return "deleted"

    def active_keys(self) -> set[str]:
        """Ephemeris keys that queued or running scenarios still need."""
        with self.db.read() as s:
            rows = s.scalars(select(Scenario.satellite_keys).where(Scenario.status.in_(ACTIVE)))
            return {k for keys in rows for k in keys}
