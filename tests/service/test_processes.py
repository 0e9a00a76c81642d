"""Real processes: a live server with its embedded worker over HTTP, two workers sharing one
scenario on PostgreSQL, and a worker killed with SIGKILL mid-task."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import httpx
import pytest
from sqlalchemy import select

from service.settings import Settings
from service.store import ResultsNotReady, Store
from service.store.tables import Task
from tests.service.conftest import small_scenario
from tests.service.processes import (
    free_port,
    lunarbeam_env,
    start,
    stop,
    wait_for,
    wait_until_serving,
)


def _cli_summary(body: dict, tmp_path) -> dict:
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps(body))
    out = subprocess.run(
        [sys.executable, "-m", "service.cli", "run", str(path), "--json"],
        capture_output=True,
        text=True,
        check=True,
        env=dict(os.environ),
    )
    return json.loads(out.stdout)


def _tasks(url: str, sid: str) -> list[Task]:
    store = Store(Settings(database_url=url))
    with store.db.read() as s:
        rows = list(s.scalars(select(Task).where(Task.scenario_id == sid)))
    store.close()
    return rows


def _status(url: str, sid: str) -> str:
    store = Store(Settings(database_url=url))
    try:
        return store.scenarios.get(sid).status
    finally:
        store.close()


def test_end_to_end_over_http_equals_lunarbeam_run(tmp_path):
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    env = lunarbeam_env(f"sqlite:///{tmp_path / 'e2e.db'}", LUNARBEAM_EMBEDDED_WORKERS="1")
    server = start(["serve", "--port", str(port)], env)
    try:
        wait_until_serving(base)
        body = small_scenario()
        r = httpx.post(f"{base}/v1/scenarios", json=body)
        assert r.status_code == 202
        url = f"{base}{r.headers['location']}"
        wait_for(
            lambda: httpx.get(url).json()["status"] in ("succeeded", "failed"),
            120,
            "the scenario to finish",
        )
        assert httpx.get(url).json()["status"] == "succeeded"
        served = httpx.get(f"{url}/summary").json()
    finally:
        stop(server)
    local = _cli_summary(body, tmp_path)
    assert served == local


def test_two_workers_share_one_scenario_on_postgresql(postgres_url, tmp_path):
    client_store = Store(Settings(database_url=postgres_url, batch_satellites=2))
    from service.submission import resolve_body, submit

    body = small_scenario(satellites=8, samples=2880)
    body["overrides"]["force_model"]["gravity"] = {"degree": 40, "order": 40}
    spec = resolve_body(body)
    sid = submit(client_store, client_store.settings, spec)[0].id
    env = lunarbeam_env(postgres_url, LUNARBEAM_WORKER_THREADS="1")
    import psycopg

    # Hold the ephemeris table: a worker that has claimed a batch then waits on its first read
    # there, so the second worker must claim another batch (SKIP LOCKED) — whatever their
    # start-up times. Released once both hold a task.
    blocker = psycopg.connect(postgres_url.replace("postgresql+psycopg://", "postgresql://"))
    blocker.execute("LOCK TABLE ephemerides IN ACCESS EXCLUSIVE MODE")
    workers = [start(["worker"], env), start(["worker"], env)]
    try:
        wait_for(
            lambda: (
                len({t.worker_id for t in _tasks(postgres_url, sid) if t.status == "running"}) == 2
            ),
            120,
            "both workers to claim",
        )
        blocker.rollback()
        wait_for(lambda: _status(postgres_url, sid) in ("succeeded", "failed"), 180, "finish")
    finally:
        blocker.close()
        for w in workers:
            stop(w)
    assert _status(postgres_url, sid) == "succeeded"
    tasks = _tasks(postgres_url, sid)
    assert len({t.worker_id for t in tasks}) == 2  # both workers took tasks
    assert all(t.status == "done" and t.attempts == 1 for t in tasks)  # none ran twice
    served, _ = client_store.results.summary(sid)
    client_store.close()
    assert served == _cli_summary(body, tmp_path)


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_worker_killed_mid_task_loses_nothing(backend, tmp_path, request):
    url = (
        f"sqlite:///{tmp_path / 'kill.db'}"
        if backend == "sqlite"
        else request.getfixturevalue("postgres_url")
    )
    from service.store.migrate import upgrade
    from service.submission import resolve_body, submit

    upgrade(url)
    store = Store(Settings(database_url=url, batch_satellites=4))
    body = small_scenario(satellites=4, samples=1440)
    body["overrides"]["force_model"]["gravity"] = {"degree": 40, "order": 40}
    sid = submit(store, store.settings, resolve_body(body))[0].id
    env = lunarbeam_env(url, LUNARBEAM_BATCH_SATELLITES="4")
    victim = start(["worker"], env)
    try:
        wait_for(
            lambda: any(t.status == "running" and t.kind == "propagate" for t in _tasks(url, sid)),
            60,
            "the worker to start propagating",
        )
        victim.send_signal(signal.SIGKILL)
        victim.wait()
        assert store.scenarios.get(sid).status == "running"
        with pytest.raises(ResultsNotReady):
            store.results.summary(sid)
        rescuer = start(["worker"], env)
        try:
            wait_for(lambda: _status(url, sid) in ("succeeded", "failed"), 180, "finish")
        finally:
            stop(rescuer)
    finally:
        stop(victim)
    assert _status(url, sid) == "succeeded"
    prop = [t for t in _tasks(url, sid) if t.kind == "propagate"]
    assert prop[0].attempts == 2
    served, _ = store.results.summary(sid)
    store.close()
    assert served == _cli_summary(body, tmp_path)


def test_sigterm_gives_the_running_task_back(tmp_path):
    from service.store.migrate import upgrade
    from service.submission import resolve_body, submit

    url = f"sqlite:///{tmp_path / 'term.db'}"
    upgrade(url)
    store = Store(Settings(database_url=url, batch_satellites=4))
    body = small_scenario(satellites=4, samples=2880)
    body["overrides"]["force_model"]["gravity"] = {"degree": 60, "order": 60}
    sid = submit(store, store.settings, resolve_body(body))[0].id
    worker = start(["worker"], lunarbeam_env(url, LUNARBEAM_BATCH_SATELLITES="4"))
    try:
        wait_for(lambda: any(t.status == "running" for t in _tasks(url, sid)), 60, "a claim")
        worker.send_signal(signal.SIGTERM)
        assert worker.wait(timeout=60) == 0
    finally:
        stop(worker)
    task = next(t for t in _tasks(url, sid) if t.kind == "propagate")
    assert task.status == "queued" and task.attempts == 0 and task.worker_id is None
    assert store.scenarios.get(sid).status == "running"
    store.close()


def test_worker_killed_during_the_result_write_leaves_nothing_partial(postgres_url, tmp_path):
    """The result transaction is caught mid-way: a lock held on ``results`` makes the worker's
    INSERT wait after its time-series chunks went in; SIGKILL then, and nothing is stored."""
    from service.store.migrate import upgrade
    from service.submission import resolve_body, submit

    upgrade(postgres_url)
    store = Store(Settings(database_url=postgres_url, batch_satellites=4))
    body = small_scenario(satellites=4, samples=600)
    sid = submit(store, store.settings, resolve_body(body))[0].id
    env = lunarbeam_env(postgres_url, LUNARBEAM_BATCH_SATELLITES="4")
    libpq = postgres_url.replace("postgresql+psycopg://", "postgresql://")
    import psycopg

    blocker = psycopg.connect(libpq)
    blocker.execute("LOCK TABLE results IN ACCESS EXCLUSIVE MODE")
    victim = start(["worker"], env)

    def insert_waiting() -> bool:
        with psycopg.connect(libpq, autocommit=True) as probe:
            return (
                probe.execute(
                    "SELECT count(*) FROM pg_stat_activity WHERE wait_event_type = 'Lock' "
                    "AND query ILIKE 'INSERT INTO results%'"
                ).fetchone()[0]
                > 0
            )

    try:
        wait_for(insert_waiting, 120, "the worker to block inside its result transaction")
        victim.send_signal(signal.SIGKILL)
        victim.wait()
    finally:
        stop(victim)
        blocker.rollback()
        blocker.close()
    with psycopg.connect(libpq, autocommit=True) as conn:
        chunks = conn.execute(
            "SELECT count(*) FROM series_chunks WHERE scenario_id = %s", (sid,)
        ).fetchone()[0]
        results = conn.execute(
            "SELECT count(*) FROM results WHERE scenario_id = %s", (sid,)
        ).fetchone()[0]
    assert chunks == 0 and results == 0
    assert store.scenarios.get(sid).status == "running"
    rescuer = start(["worker"], env)
    try:
        wait_for(lambda: _status(postgres_url, sid) in ("succeeded", "failed"), 120, "finish")
    finally:
        stop(rescuer)
    assert _status(postgres_url, sid) == "succeeded"
    served, _ = store.results.summary(sid)
    store.close()
    assert served == _cli_summary(body, tmp_path)


def test_stopping_serve_stops_its_embedded_workers(tmp_path):
    port = free_port()
    env = lunarbeam_env(f"sqlite:///{tmp_path / 'serve.db'}", LUNARBEAM_EMBEDDED_WORKERS="2")
    server = start(["serve", "--port", str(port)], env)
    try:
        wait_until_serving(f"http://127.0.0.1:{port}")
        children_file = Path(f"/proc/{server.pid}/task/{server.pid}/children")
        children = [int(p) for p in children_file.read_text().split()]
        assert len(children) == 2
        server.send_signal(signal.SIGTERM)
        assert server.wait(timeout=60) == 0
    finally:
        stop(server)

    def gone() -> bool:
        return not any(
            Path(f"/proc/{pid}/cmdline").exists()
            and "service.cli" in Path(f"/proc/{pid}/cmdline").read_text()
            for pid in children
        )

    wait_for(gone, 30, "the embedded workers to exit")
