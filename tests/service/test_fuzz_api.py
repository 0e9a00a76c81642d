"""Schemathesis against ``openapi.yaml`` on a live server: every operation, bounded examples,
checks ``not_a_server_error`` and response schema conformance.

The server holds one succeeded scenario (made before it starts), and generated cases that
address a scenario are pointed at it, so the result routes are exercised beyond their 404s
(DELETE keeps its random ids, so the scenario survives the run)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import response_schema_conformance

from tests.service.processes import serving_a_succeeded_scenario

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES_PER_OPERATION = 40
# Every operation but the two that create many scenarios per request (a sweep's up to 200
# points, a design's up to 64 candidates: 40 examples of those take minutes); they have their
# own refusal and limit tests in test_sweeps.py and test_designs.py.
schema = schemathesis.openapi.from_path(ROOT / "openapi.yaml").exclude(
    method="POST", path_regex="^/v1/(sweeps|designs)$"
)


@pytest.fixture(scope="module")
def live(tmp_path_factory) -> Iterator[dict[str, str]]:
    with serving_a_succeeded_scenario(tmp_path_factory.mktemp("fuzz")) as (base, sid):
        yield {"base": base, "scenario_id": sid}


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
