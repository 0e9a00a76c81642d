"""Turning a POST body into a stored scenario: preset resolution, limits, cache keys."""

from __future__ import annotations

import logging
import math
from typing import Any

from pydantic import ValidationError

from service.api.errors import ProblemError, validation_messages
from service.api.schemas import PresetRequest
from service.presets import PRESETS
from service.settings import Settings
from service.spec import ScenarioSpec, merge_patch
from service.store import ANONYMOUS, NewScenario, Principal, Store
from service.store.db import now_utc
from service.store.tables import Scenario
from workers.astro.data import data_manifest
from workers.satellites import SOFTWARE_VERSION, propagation_keys

__all__ = ["resolve_body", "submit"]

log = logging.getLogger("lunarbeam.api")


def resolve_body(body: Any) -> ScenarioSpec:
    """A full spec, or ``{"preset", "overrides"}`` merged into the preset (RFC 7396)."""
    if not isinstance(body, dict):
        raise ProblemError(
            422,
            "Invalid request",
            "the body must be a JSON object: a scenario "
            'spec or {"preset": NAME, "overrides": {...}}',
        )
    if "preset" in body:
        try:
            request = PresetRequest.model_validate(body)
        except ValidationError as exc:
            _raise_invalid(validation_messages(exc.errors()))
        if request.preset not in PRESETS:
            raise ProblemError(
                422,
                "Unknown preset",
                f"preset: unknown preset {request.preset!r}; known: {', '.join(PRESETS)}",
            )
        body = merge_patch(PRESETS[request.preset], request.overrides)
    try:
        return ScenarioSpec.model_validate(body)
    except ValidationError as exc:
        _raise_invalid(validation_messages(exc.errors()))


def _raise_invalid(messages: list[dict[str, str]]) -> None:
    detail = "; ".join(f"{m['field']}: {m['message']}" for m in messages[:10])
    raise ProblemError(422, "Invalid scenario", detail, errors=messages)


def check_limits(spec: ScenarioSpec, settings: Settings) -> None:
    work = spec.satellite_count * int(spec.samples)
    if work > settings.max_satellite_samples:
        raise ProblemError(
            422,
            "Scenario too large",
            f"satellites × samples = {spec.satellite_count} × {spec.samples} = "
            f"{work} exceeds this server's limit of "
            f"{settings.max_satellite_samples}",
        )
    degree = spec.force_model.gravity.degree
    if degree > settings.max_gravity_degree:
        raise ProblemError(
            422,
            "Scenario too large",
            f"force_model.gravity.degree {degree} "
            f"exceeds this server's limit of {settings.max_gravity_degree}",
        )


def check_rate(store: Store, settings: Settings, principal: Principal) -> None:
    """Per-key limits: active scenarios and submissions per minute (429 with Retry-After)."""
    if principal.key_id is None:
        return
    active, recent, oldest = store.scenarios.usage(principal.key_id, 60.0)
    if active >= settings.max_active_scenarios_per_key:
        raise ProblemError(
            429,
            "Too many active scenarios",
            f"this key has {active} queued or running scenarios, the limit is "
            f"{settings.max_active_scenarios_per_key}; wait for one to finish",
            headers={"Retry-After": "30"},
        )
    if recent >= settings.submissions_per_minute:
        wait = 60.0 - (now_utc() - oldest).total_seconds() if oldest else 60.0
        raise ProblemError(
            429,
            "Too many submissions",
            f"this key submitted {recent} scenarios in the last minute, the "
            f"limit is {settings.submissions_per_minute}",
            headers={"Retry-After": str(max(1, math.ceil(wait)))},
        )


def new_scenario(spec: ScenarioSpec) -> NewScenario:
    """The stored form of a validated spec: the resolved JSON and the satellites' cache keys."""
    return NewScenario(
        spec=spec.model_dump(mode="json", exclude_none=True),
        name=spec.name,
        satellite_keys=propagation_keys(spec),
        software_version=SOFTWARE_VERSION,
        data_manifest=data_manifest(),
    )


def submit(
    store: Store,
    settings: Settings,
    spec: ScenarioSpec,
    principal: Principal = ANONYMOUS,
    idempotency: tuple[str, str] | None = None,
) -> tuple[Scenario, bool]:
    """Store the scenario (or find the one this Idempotency-Key made); (scenario, created)."""
    check_limits(spec, settings)
    if idempotency is not None:
        existing = store.scenarios.find_idempotent(principal.key_id, *idempotency)
        if existing is not None:
            return existing, False
    check_rate(store, settings, principal)
    scenario, created = store.scenarios.create(
        new_scenario(spec), owner=principal.key_id, idempotency=idempotency
    )
    if created:
        log.info(
            "scenario submitted",
            extra={
                "scenario_id": scenario.id,
                "scenario_name": spec.name,
                "owner": principal.key_id,
                "satellites": spec.satellite_count,
            },
        )
    return scenario, created
