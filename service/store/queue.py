"""The task queue in the database: claim, heartbeat, complete, fail, and lease recovery.

PostgreSQL claims with ``SELECT … FOR UPDATE SKIP LOCKED``, so any number of workers on any
number of machines take distinct tasks; SQLite serialises claims through its single writer
(``BEGIN IMMEDIATE``). A claimed task carries a lease that heartbeats renew; a task whose lease
ran out (its worker died) is claimed again and counts an attempt; past ``max_attempts`` it
fails, and its scenario with it. Every completion checks that the worker still holds the
lease, so a late zombie never overwrites the output of the worker that took over.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import timedelta

from sqlalchemy import func, or_, select, update
from sqlalchemy.orm import Session

from service.store.database import Database
from service.store.db import now_utc
from service.store.tables import EphemerisEntry, Scenario, Task

__all__ = [
    "Claim",
    "LeaseLost",
    "TaskQueue",
    "inflight_keys",
    "release_waiting_analyses",
    "replan_waiting",
]


class LeaseLost(Exception):
    """The task was cancelled, or re-claimed by another worker after the lease expired."""


@dataclass(frozen=True)
class Claim:
    task_id: int
    scenario_id: str
    kind: str
    satellites: list[int]
    attempt: int
    spec: dict


class TaskQueue:
    def __init__(self, db: Database, lease_s: float, max_attempts: int) -> None:
        self.db = db
        self.lease = timedelta(seconds=lease_s)
        self.max_attempts = max_attempts

    def claim(self, worker_id: str) -> Claim | None:
        """Take the oldest runnable task (queued, or running with an expired lease)."""
        while True:
            now = now_utc()
            with self.db.write() as s:
                query = (
                    select(Task)
                    .where(
                        or_(
                            Task.status == "queued",
                            (Task.status == "running") & (Task.lease_expires_at < now),
                        )
                    )
                    .order_by(Task.id)
                    .limit(1)
                )
                if self.db.is_postgres:
                    query = query.with_for_update(skip_locked=True)
                task = s.scalars(query).first()
                if task is None:
                    return None
                if task.attempts >= self.max_attempts:
                    self._fail(
                        s,
                        task,
                        f"gave up after {task.attempts} attempts "
                        "(worker lost or task timed out each time)",
                    )
                    continue
                task.status, task.worker_id = "running", worker_id
                task.attempts += 1
                task.lease_expires_at = now + self.lease
                task.started_at = task.started_at or now
                task.progress = 0.0
                scenario = s.get(Scenario, task.scenario_id)
                if scenario.status == "queued":
                    scenario.status, scenario.started_at = "running", now
                scenario.stage = "propagation" if task.kind == "propagate" else "analysis"
                return Claim(
                    task.id,
                    task.scenario_id,
                    task.kind,
                    list(task.satellites),
                    task.attempts,
                    scenario.spec,
                )

    def heartbeat(self, claim: Claim, worker_id: str, progress: float) -> None:
        """Renew the lease and record progress; raises :class:`LeaseLost` if no longer ours."""
        now = now_utc()
        with self.db.write() as s:
            task = self._owned(s, claim, worker_id)
            task.lease_expires_at = now + self.lease
            task.progress = progress
            self._update_scenario_progress(s, claim.scenario_id)

    def complete(self, s: Session, claim: Claim, worker_id: str) -> None:
        """Mark the task done inside the caller's transaction, which has already added its
        outputs; queue every analysis whose ephemerides are now all stored."""
        s.get(Scenario, claim.scenario_id, with_for_update=True)  # serialise per scenario
        task = self._owned(s, claim, worker_id)
        task.status, task.progress, task.finished_at = "done", 1.0, now_utc()
        task.lease_expires_at = None
        if claim.kind == "propagate":
            release_waiting_analyses(s)
            self._update_scenario_progress(s, claim.scenario_id)

    def fail(self, claim: Claim, worker_id: str, message: str, retry: bool) -> None:
        """Record an error: re-queue it while attempts remain and ``retry``, else fail it."""
        with self.db.write() as s:
            try:
                task = self._owned(s, claim, worker_id)
            except LeaseLost:
                return
            if retry and task.attempts < self.max_attempts:
                task.status, task.worker_id, task.lease_expires_at = "queued", None, None
                task.error = message
            else:
                self._fail(s, task, message)

    def release(self, claim: Claim, worker_id: str) -> None:
        """Give a task back untouched (graceful shutdown): it does not count as an attempt."""
        with self.db.write() as s:
            try:
                task = self._owned(s, claim, worker_id)
            except LeaseLost:
                return
            task.status, task.worker_id, task.lease_expires_at = "queued", None, None
            task.attempts = max(0, task.attempts - 1)

    def stats(self) -> tuple[int, dict[str, float]]:
        """Queued task count, and mean duration (s) of finished tasks by kind."""
        with self.db.read() as s:
            depth = int(
                s.scalar(select(func.count()).select_from(Task).where(Task.status == "queued")) or 0
            )
            rows = s.execute(
                select(Task.kind, Task.started_at, Task.finished_at).where(
                    Task.status == "done", Task.started_at.is_not(None)
                )
            ).all()
        durations: dict[str, list[float]] = {}
        for kind, started, finished in rows:
            durations.setdefault(kind, []).append((finished - started).total_seconds())
        return depth, {k: sum(v) / len(v) for k, v in durations.items()}

    def _owned(self, s: Session, claim: Claim, worker_id: str) -> Task:
        task = s.get(Task, claim.task_id, with_for_update=True)
        if (
            task is None
            or task.status != "running"
            or task.worker_id != worker_id
            or task.attempts != claim.attempt
        ):
            raise LeaseLost(f"task {claim.task_id} is no longer held by {worker_id}")
        return task

    def _fail(self, s: Session, task: Task, message: str) -> None:
        now = now_utc()
        task.status, task.error, task.finished_at = "failed", message, now
        task.lease_expires_at = None
        scenario = s.get(Scenario, task.scenario_id)
        if scenario is not None and scenario.status in ("queued", "running"):
            scenario.status, scenario.stage, scenario.finished_at = "failed", "failed", now
            scenario.error = f"{task.kind} task failed: {message}"
            s.execute(
                update(Task)
                .where(Task.scenario_id == task.scenario_id, Task.status.in_(("waiting", "queued")))
                .values(status="cancelled", finished_at=now)
            )
        replan_waiting(s)

    @staticmethod
    def _update_scenario_progress(s: Session, scenario_id: str) -> None:
        """Propagation counts for 90 % of the progress, the analysis for the last 10 %."""
        tasks = list(s.scalars(select(Task).where(Task.scenario_id == scenario_id)))
        prop = [t for t in tasks if t.kind == "propagate"]
        ana = [t for t in tasks if t.kind == "analyse"]
        p = (
            sum(1.0 if t.status == "done" else t.progress for t in prop) / len(prop)
            if prop
            else 1.0
        )
        a = ana[0].progress if ana and ana[0].status == "running" else 0.0
        scenario = s.get(Scenario, scenario_id)
        if scenario is not None and scenario.status == "running":
            scenario.progress = min(0.999, 0.9 * p + 0.1 * a)


def inflight_keys(s: Session) -> set[str]:
    """Ephemeris keys that queued or running propagation tasks are producing."""
    rows = s.execute(
        select(Task.satellites, Scenario.satellite_keys)
        .join(Scenario, Task.scenario_id == Scenario.id)
        .where(Task.kind == "propagate", Task.status.in_(("queued", "running")))
    )
    return {keys[i] for satellites, keys in rows for i in satellites}


def _waiting_analyses(s: Session) -> list[tuple[Task, list[str]]]:
    rows = s.execute(
        select(Task, Scenario.satellite_keys)
        .join(Scenario, Task.scenario_id == Scenario.id)
        .where(Task.kind == "analyse", Task.status == "waiting")
    )
    return [(task, keys) for task, keys in rows]


def _stored(s: Session, keys: list[str]) -> set[str]:
    return set(s.scalars(select(EphemerisEntry.key).where(EphemerisEntry.key.in_(set(keys)))))


def release_waiting_analyses(s: Session) -> None:
    """Queue each waiting analysis whose satellites' ephemerides are all stored (they may have
    been computed by another scenario's tasks: identical satellites are propagated once)."""
    s.flush()
    for task, keys in _waiting_analyses(s):
        if len(_stored(s, keys)) == len(set(keys)):
            task.status = "queued"


def replan_waiting(s: Session) -> None:
    """After a propagation task stopped without output (failed, cancelled), give each waiting
    analysis a task of its own for the ephemerides nobody is producing any more."""
    s.flush()
    producing = inflight_keys(s)
    now = now_utc()
    for task, keys in _waiting_analyses(s):
        stored = _stored(s, keys)
        orphaned = sorted({keys.index(k) for k in keys if k not in stored and k not in producing})
        if orphaned:
            s.add(
                Task(
                    scenario_id=task.scenario_id,
                    kind="propagate",
                    satellites=orphaned,
                    status="queued",
                    created_at=now,
                )
            )
            producing |= {keys[i] for i in orphaned}
