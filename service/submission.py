"""Turning a POST body into a stored scenario: preset resolution, limits, cache keys."""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from service.api.errors import ProblemError, validation_messages
from service.api.schemas import PresetRequest
from service.presets import PRESETS
from service.settings import Settings
from service.spec import ScenarioSpec, merge_patch
from service.store import Store
from service.store.tables import Scenario
from workers.astro.data import data_manifest
from workers.satellites import SOFTWARE_VERSION, propagation_keys

__all__ = ["resolve_body", "submit"]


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


def submit(store: Store, settings: Settings, spec: ScenarioSpec) -> Scenario:
    check_limits(spec, settings)
    return store.scenarios.create(
        spec=spec.model_dump(mode="json", exclude_none=True),
        name=spec.name,
        satellite_keys=propagation_keys(spec),
        batch_size=settings.batch_satellites,
        software_version=SOFTWARE_VERSION,
        data_manifest=data_manifest(),
    )
