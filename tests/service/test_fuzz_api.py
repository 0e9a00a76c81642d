"""Schemathesis against ``openapi.yaml`` on a live server: every operation, bounded examples,
checks ``not_a_server_error`` and response schema conformance.

The server holds one succeeded scenario (made before it starts), and generated cases that
address a scenario are pointed at it, so the result routes are exercised beyond their 404s
(DELETE keeps its random ids, so the scenario survives the run)."""

from __future__ import annotations

from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import response_schema_conformance

from service.settings import Settings
from service.store import Store
from service.store.migrate import upgrade
from service.submission import resolve_body, submit
from tests.service.conftest import small_scenario
from tests.service.processes import free_port, lunarbeam_env, start, stop, wait_until_serving
from tests.service.test_worker_queue import _drain

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES_PER_OPERATION = 40
schema = schemathesis.openapi.from_path(ROOT / "openapi.yaml")


@pytest.fixture(scope="module")
def live(tmp_path_factory) -> dict[str, str]:
    url = f"sqlite:///{tmp_path_factory.mktemp('fuzz') / 'fuzz.db'}"
    upgrade(url)
    settings_ = Settings(database_url=url, batch_satellites=4, worker_poll_s=0.05)
    store = Store(settings_)
    seeded, _ = submit(store, settings_, resolve_body(small_scenario()))
    store.close()
    _drain(settings_)
    port = free_port()
    server = start(
        ["serve", "--port", str(port)], lunarbeam_env(url, LUNARBEAM_EMBEDDED_WORKERS="0")
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_until_serving(base)
        yield {"base": base, "scenario_id": seeded.id}
    finally:
        stop(server)


@schema.parametrize()
@settings(
    max_examples=EXAMPLES_PER_OPERATION, deadline=None, suppress_health_check=list(HealthCheck)
)
def test_api_never_errors_and_matches_its_schema(case, live):
    if "scenario_id" in (case.path_parameters or {}) and case.method != "DELETE":
        case.path_parameters["scenario_id"] = live["scenario_id"]
    case.call_and_validate(
        base_url=live["base"], timeout=30, checks=[not_a_server_error, response_schema_conformance]
    )
