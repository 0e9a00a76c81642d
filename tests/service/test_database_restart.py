"""PostgreSQL stopped and restarted mid-run (pg_ctlcluster): the API answers 503 meanwhile and
recovers by itself; the workers reconnect and the scenario still succeeds with the result of
an uninterrupted run. Marked ``pg_restart``: it stops the shared server, so ``make test``
runs it on its own, after the rest of the suite."""

from __future__ import annotations

import shutil
import subprocess
import time

import pytest
from fastapi.testclient import TestClient

from service.api.main import create_app
from service.settings import Settings
from service.store import Store
from service.submission import resolve_body, submit
from tests.service.conftest import small_scenario
from tests.service.processes import lunarbeam_env, start, stop, wait_for
from tests.service.test_processes import _cli_summary, _status, _tasks

pytestmark = pytest.mark.pg_restart


def _cluster() -> tuple[str, str]:
    out = subprocess.run(
        ["pg_lsclusters", "--no-header"], capture_output=True, text=True, check=True
    ).stdout.split()
    return out[0], out[1]


def _pg(action: str) -> None:
    version, name = _cluster()
    subprocess.run(
        ["pg_ctlcluster", "--skip-systemctl-redirect", version, name, action],
        check=True,
        capture_output=True,
    )


@pytest.mark.skipif(shutil.which("pg_ctlcluster") is None, reason="needs Debian's pg_ctlcluster")
def test_scenario_survives_a_database_restart(postgres_url, tmp_path):
    store = Store(Settings(database_url=postgres_url, batch_satellites=2))
    body = small_scenario(satellites=4, samples=2880)
    body["overrides"]["force_model"]["gravity"] = {"degree": 40, "order": 40}
    sid = submit(store, store.settings, resolve_body(body))[0].id
    store.close()
    worker = start(["worker"], lunarbeam_env(postgres_url, LUNARBEAM_BATCH_SATELLITES="2"))
    app = create_app(Settings(database_url=postgres_url))
    try:
        with TestClient(app) as client:
            wait_for(
                lambda: any(t.status == "running" for t in _tasks(postgres_url, sid)),
                60,
                "the worker to start",
            )
            _pg("stop")
            try:
                time.sleep(2.0)
                down = client.get(f"/v1/scenarios/{sid}")
                assert down.status_code == 503
                assert down.headers["content-type"] == "application/problem+json"
                time.sleep(3.0)  # the worker's heartbeats and claims fail meanwhile
            finally:
                _pg("start")
            wait_for(
                lambda: client.get(f"/v1/scenarios/{sid}").status_code == 200,
                60,
                "the API to recover",
            )
            wait_for(
                lambda: _status(postgres_url, sid) in ("succeeded", "failed"),
                240,
                "the scenario to finish",
            )
            assert _status(postgres_url, sid) == "succeeded"
            served = client.get(f"/v1/scenarios/{sid}/summary").json()
    finally:
        stop(worker)
    assert served == _cli_summary(body, tmp_path)
