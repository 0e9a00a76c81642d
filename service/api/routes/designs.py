"""/v1/designs: search the smallest constellation that meets a coverage requirement."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response, status
from pydantic import BaseModel

from service.api.bodies import DesignBody, documents_body
from service.api.deps import IdempotencyKeyDep, PrincipalDep, SettingsDep, StoreDep, idempotency_of
from service.api.errors import ProblemError
from service.designs import DesignRequest, Requirement, chosen_k, design_bodies, meets
from service.status import LIVE, ScenarioStatus, SweepStatus
from service.store import Store
from service.sweeps import submit_points, sweep_table_and_base

router = APIRouter(prefix="/v1/designs", tags=["designs"])


class DesignRow(BaseModel):
    k: int
    scenario_id: str
    status: str
    meets: bool | None
    metrics: dict[str, float | int | None]


class DesignPublic(BaseModel):
    id: str
    status: str
    chosen_k: int | None
    requirement: dict[str, Any]
    rows: list[DesignRow]
    links: dict[str, str]


def _view(store: Store, design_id: str, owner: str | None) -> DesignPublic:
    table, base = sweep_table_and_base(store, design_id, owner)
    if "design" not in base:
        raise ProblemError(404, "Design not found", f"{design_id} is a sweep, not a design")
    req = Requirement.model_validate(base["design"]["requirement"])
    rows = [
        DesignRow(
            k=p.values["K"],
            scenario_id=p.scenario_id,
            status=p.status,
            meets=meets(p.metrics, req) if p.status == ScenarioStatus.SUCCEEDED else None,
            metrics=p.metrics,
        )
        for p in table.points
    ]
    chosen = chosen_k([(r.k, r.status, r.metrics) for r in rows], req)
    finished = not any(r.status in LIVE for r in rows)
    return DesignPublic(
        id=design_id,
        # decided: the candidates above the chosen K may have been cancelled, not failed
        status=SweepStatus.SUCCEEDED if chosen is not None and finished else table.status,
        chosen_k=chosen,
        requirement=req.model_dump(),
        rows=rows,
        links={
            "self": f"/v1/designs/{design_id}",
            "plot": f"/v1/sweeps/{design_id}/plot.png?metric=access_rate",
        },
    )


@router.post(
    "",
    status_code=status.HTTP_202_ACCEPTED,
    response_model=DesignPublic,
    responses={
        422: {"description": "bad requirement, planes or K range"},
        409: {"description": "Idempotency-Key reused with another body"},
        429: {"description": "the candidates would pass this key's limits (Retry-After)"},
    },
)
@documents_body(DesignRequest)
def post_design(
    body: DesignBody,
    store: StoreDep,
    settings: SettingsDep,
    principal: PrincipalDep,
    response: Response,
    idempotency_key: IdempotencyKeyDep = None,
) -> DesignPublic:
    """One scenario per candidate K (the study's layout over the given planes); poll
    ``GET /v1/designs/{id}`` for the table and ``chosen_k``. With an ``Idempotency-Key`` a
    repeated request answers with the design the first one made."""
    points = [({"K": k}, spec) for k, spec in design_bodies(body)]
    sweep = submit_points(
        store,
        settings,
        principal,
        name=body.name,
        base={"design": body.model_dump(mode="json")},
        parameters=[{"path": "K", "values": [p[0]["K"] for p in points]}],
        points=points,
        idempotency=idempotency_of(idempotency_key, body.model_dump(mode="json")),
    )
    response.headers["Location"] = f"/v1/designs/{sweep.id}"
    return _view(store, sweep.id, principal.owner_filter)


@router.get("/{design_id}", response_model=DesignPublic)
def get_design(design_id: str, store: StoreDep, principal: PrincipalDep) -> DesignPublic:
    """K → access rate, longest outage, mean efficiencies; the chosen (smallest) K."""
    return _view(store, design_id, principal.owner_filter)
