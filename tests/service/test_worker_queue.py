"""The queue and workers on both databases: completion, equality with the in-process run,
results endpoints, lease expiry and re-claim, cancellation, the propagation cache."""

from __future__ import annotations

import csv
import io
from datetime import timedelta

import numpy as np
import pytest
from sqlalchemy import select, update

from service.store import LeaseLost
from service.store.db import now_utc
from service.store.tables import EphemerisEntry, Task
from service.submission import resolve_body
from tests.service.conftest import small_scenario
from workers.pipeline import run_scenario
from workers.worker import Worker

M_KM = 1e-3


def _drain(settings, limit: int = 50) -> int:
    """Run a worker in this process until the queue is empty."""
    worker = Worker(settings)
    done = 0
    while done < limit:
        claim = worker.store.queue.claim(worker.worker_id)
        if claim is None:
            break
        worker._execute(claim)
        done += 1
    worker.store.close()
    return done


def _tasks(store, sid):
    with store.db.read() as s:
        return list(s.scalars(select(Task).where(Task.scenario_id == sid).order_by(Task.id)))


def test_worker_runs_scenario_and_summary_equals_in_process_run(client, settings, store):
    body = small_scenario()
    sid = client.post("/v1/scenarios", json=body).json()["id"]
    assert _drain(settings) == 3  # two propagation batches of 2 satellites, one analysis
    status = client.get(f"/v1/scenarios/{sid}").json()
    assert status["status"] == "succeeded" and status["progress"] == 1.0
    summary = client.get(f"/v1/scenarios/{sid}/summary").json()
    _, local = run_scenario(resolve_body(body))
    assert summary["access"] == local.summary["access"]
    for panel, values in local.summary["panels"].items():
        for key, value in values.items():
            assert summary["panels"][panel][key] == pytest.approx(value, rel=1e-12)
    assert all(t.attempts == 1 and t.status == "done" for t in _tasks(store, sid))


def test_timeseries_window_stride_fields_and_csv(client, settings):
    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    _drain(settings)
    full = client.get(f"/v1/scenarios/{sid}/timeseries").json()
    assert len(full["time"]) == 120 and full["time"][0] == "2025-01-01T00:00:00.000Z"
    assert set(full) >= {
        "selected_satellite",
        "range_km",
        "incidence_deg",
        "visible_count",
        "tracking_harvested_power_w",
        "fixed_efficiency",
    }
    part = client.get(
        f"/v1/scenarios/{sid}/timeseries",
        params={
            "start": "2025-01-01T00:10:00Z",
            "end": "2025-01-01T00:30:00Z",
            "stride": 5,
            "fields": "range_km,tracking_efficiency",
        },
    ).json()
    assert part["time"] == full["time"][10:31:5]
    assert part["range_km"] == full["range_km"][10:31:5]
    assert set(part) == {"time", "range_km", "tracking_efficiency"}
    text = client.get(
        f"/v1/scenarios/{sid}/timeseries",
        params={"fields": "range_km"},
        headers={"accept": "text/csv"},
    ).text
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == ["time", "range_km"] and len(rows) == 121
    assert float(rows[5][1]) == pytest.approx(full["range_km"][4], rel=1e-15)
    bad = client.get(f"/v1/scenarios/{sid}/timeseries", params={"fields": "nope"})
    assert bad.status_code == 422
    empty = client.get(f"/v1/scenarios/{sid}/timeseries", params={"start": "2030-01-01T00:00:00Z"})
    assert empty.status_code == 422


def test_access_windows_and_ephemeris_json_and_oem(client, settings, tmp_path):
    from oem import OrbitEphemerisMessage

    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    _drain(settings)
    windows = client.get(f"/v1/scenarios/{sid}/access").json()
    assert windows and all(w["duration_s"] > 0 for w in windows)
    assert {w["satellite"] for w in windows} <= {1, 2, 3, 4}
    eph = client.get(f"/v1/scenarios/{sid}/satellites/2/ephemeris").json()
    assert eph["frame"] == "MOON_ICRF" and len(eph["r_km"]) == 120
    assert np.linalg.norm(eph["r_km"][0]) == pytest.approx(1837.4, abs=1e-6)
    text = client.get(f"/v1/scenarios/{sid}/satellites/2/ephemeris", params={"format": "oem"}).text
    path = tmp_path / "sat2.oem"
    path.write_text(text)
    parsed = OrbitEphemerisMessage.open(path)
    states = list(parsed.states)
    assert len(states) == 120
    assert np.allclose(states[7].position, eph["r_km"][7], atol=1e-6 * M_KM)
    assert np.allclose(states[7].velocity, eph["v_km_s"][7], atol=1e-9)
    assert client.get(f"/v1/scenarios/{sid}/satellites/9/ephemeris").status_code == 404


def test_expired_lease_is_reclaimed_and_late_completion_is_refused(client, settings, store):
    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    first = store.queue.claim("worker-a")
    assert first is not None and first.attempt == 1
    with store.db.write() as s:  # worker-a "dies": its lease runs out
        s.execute(
            update(Task)
            .where(Task.id == first.task_id)
            .values(lease_expires_at=now_utc() - timedelta(seconds=1))
        )
    again = store.queue.claim("worker-b")
    assert again.task_id == first.task_id and again.attempt == 2
    with pytest.raises(LeaseLost), store.db.write() as s:
        store.queue.complete(s, first, "worker-a")
    with pytest.raises(LeaseLost):
        store.queue.heartbeat(first, "worker-a", 0.5)
    store.queue.release(again, "worker-b")
    _drain(settings)
    assert client.get(f"/v1/scenarios/{sid}").json()["status"] == "succeeded"


def test_task_fails_after_max_attempts(client, settings, store):
    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    for _ in range(settings.task_max_attempts):
        claim = store.queue.claim("dying-worker")
        with store.db.write() as s:
            s.execute(
                update(Task)
                .where(Task.id == claim.task_id)
                .values(lease_expires_at=now_utc() - timedelta(seconds=1))
            )
    store.queue.claim("last-worker")
    status = client.get(f"/v1/scenarios/{sid}").json()
    assert status["status"] == "failed" and "gave up after 3 attempts" in status["error"]


def test_cancel_running_scenario_stops_its_tasks(client, settings, store):
    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    claim = store.queue.claim("worker-a")
    assert client.delete(f"/v1/scenarios/{sid}").json()["outcome"] == "cancelled"
    with pytest.raises(LeaseLost):
        store.queue.heartbeat(claim, "worker-a", 0.1)
    assert _drain(settings) == 0
    assert {t.status for t in _tasks(store, sid)} == {"cancelled"}


def test_second_scenario_reuses_cached_ephemerides(client, settings, store):
    body = small_scenario()
    first = client.post("/v1/scenarios", json=body).json()["id"]
    _drain(settings)
    body["overrides"]["link"] = {"transmit_power_w": 2000.0}  # a link-only change
    second = client.post("/v1/scenarios", json=body).json()["id"]
    assert [t.kind for t in _tasks(store, second)] == ["analyse"]
    assert _drain(settings) == 1
    a = client.get(f"/v1/scenarios/{first}/summary").json()["panels"]["tracking"]
    b = client.get(f"/v1/scenarios/{second}/summary").json()["panels"]["tracking"]
    assert b["mean_harvested_power_w"] == pytest.approx(2 * a["mean_harvested_power_w"], rel=1e-12)
    with store.db.read() as s:
        assert len(list(s.scalars(select(EphemerisEntry.key)))) == 4


def test_task_past_its_timeout_fails_the_scenario(client, settings):
    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    _drain(settings.model_copy(update={"task_timeout_s": 1e-6}))
    status = client.get(f"/v1/scenarios/{sid}").json()
    assert status["status"] == "failed" and "timed out" in status["error"]


def test_api_answers_503_while_the_database_is_unreachable(tmp_path):
    from fastapi.testclient import TestClient

    from service.api.main import create_app
    from service.settings import Settings

    # A PostgreSQL URL on a port where nothing listens: every query fails to connect.
    app = create_app(Settings(database_url="postgresql://postgres@127.0.0.1:1/none"))
    with TestClient(app) as c:
        for path in ("/v1/scenarios", "/readyz", "/v1/scenarios/x"):
            r = c.get(path)
            assert r.status_code == 503, path
            assert r.headers["content-type"] == "application/problem+json"
            assert r.headers["retry-after"] == "5"
        assert c.get("/healthz").status_code == 200


def test_failure_while_writing_results_leaves_nothing_partial(client, settings, store):
    from service.store.tables import Result, Scenario, SeriesChunk

    sid = client.post("/v1/scenarios", json=small_scenario()).json()["id"]
    worker = Worker(settings)
    original = worker.store.results.put_results

    def crash_after_writing(*args, **kwargs):
        original(*args, **kwargs)  # every chunk and the result are added to the transaction…
        raise RuntimeError("worker died mid-write")  # …which then never commits

    worker.store.results.put_results = crash_after_writing
    while (claim := worker.store.queue.claim(worker.worker_id)) is not None:
        worker._execute(claim)
        if claim.kind == "analyse":
            break
    worker.store.close()
    with store.db.read() as s:
        assert s.scalar(select(Scenario.status).where(Scenario.id == sid)) == "running"
        assert (
            list(s.scalars(select(SeriesChunk.chunk).where(SeriesChunk.scenario_id == sid))) == []
        )
        assert s.get(Result, sid) is None
    assert client.get(f"/v1/scenarios/{sid}/summary").status_code == 409
    _drain(settings)  # the analysis was re-queued (attempt 2) and now completes
    assert client.get(f"/v1/scenarios/{sid}/summary").status_code == 200


def test_identical_satellites_of_concurrent_scenarios_are_propagated_once(client, settings, store):
    body = small_scenario()
    ids = []
    for power in (500.0, 1000.0, 2000.0):  # a link-only change: same ephemerides
        body["overrides"]["link"] = {"transmit_power_w": power}
        ids.append(client.post("/v1/scenarios", json=body).json()["id"])
    kinds = [[(t.kind, t.status) for t in _tasks(store, sid)] for sid in ids]
    assert kinds[0] == [("propagate", "queued"), ("propagate", "queued"), ("analyse", "waiting")]
    assert kinds[1] == kinds[2] == [("analyse", "waiting")]  # waits for the first's ephemerides
    assert _drain(settings) == 5  # two propagations and three analyses, nothing retried
    assert all(client.get(f"/v1/scenarios/{sid}").json()["status"] == "succeeded" for sid in ids)


def test_waiting_scenario_gets_its_own_propagation_when_the_producer_is_cancelled(
    client, settings, store
):
    body = small_scenario()
    first = client.post("/v1/scenarios", json=body).json()["id"]
    body["overrides"]["link"] = {"transmit_power_w": 2000.0}
    second = client.post("/v1/scenarios", json=body).json()["id"]
    assert [t.kind for t in _tasks(store, second)] == ["analyse"]
    client.delete(f"/v1/scenarios/{first}")  # its propagation will never deliver
    assert sorted(t.kind for t in _tasks(store, second)) == ["analyse", "propagate"]
    _drain(settings)
    assert client.get(f"/v1/scenarios/{second}").json()["status"] == "succeeded"


def test_drift_free_scenario_reports_its_adjustments_and_formation(client, settings):
    body = small_scenario()
    body["overrides"]["satellites"]["initialisation"] = "mean_rate"
    body["overrides"]["satellites"]["constellation"]["raan_deg"] = [0.0]
    sid = client.post("/v1/scenarios", json=body).json()["id"]
    _drain(settings)
    summary = client.get(f"/v1/scenarios/{sid}/summary").json()
    init = summary["initialisation"]
    assert init["mode"] == "mean_rate" and len(init["adjustments_m"]) == 4
    assert init["adjustments_m"][0] == 0.0 and init["max_rate_mismatch_rad_s"] < 1e-11
    formation = summary["formation"]
    assert set(formation["max_phase_deviation_deg_by_plane"]) == {"1"}
    assert 0.0 < formation["min_altitude_km"] < formation["max_altitude_km"] < 200.0
    series = client.get(f"/v1/scenarios/{sid}/timeseries", params={"fields": "phase_deviation_deg"})
    assert len(series.json()["phase_deviation_deg"]) == 120


def test_station_keeping_estimate_follows_its_first_order_model(client, settings):
    body = small_scenario()
    body["overrides"]["station_keeping"] = {"phase_tolerance_deg": 0.001, "min_altitude_km": 500}
    sid = client.post("/v1/scenarios", json=body).json()["id"]
    _drain(settings)
    formation = client.get(f"/v1/scenarios/{sid}/summary").json()["formation"]
    sk = formation["station_keeping"]
    assert len(sk["delta_v_m_s"]) == 4 and all(v > 0 for v in sk["delta_v_m_s"])
    # The altitude term alone: (n/4)·(Y − h_min) with n of a 1837 km orbit, in m/s.
    n = (4902.8 / 1837.4**3) ** 0.5
    floor = n / 4 * (500 - formation["max_altitude_km"]) * 1000
    assert min(sk["delta_v_m_s"]) >= floor
    assert sk["max_delta_v_m_s"] == max(sk["delta_v_m_s"])
