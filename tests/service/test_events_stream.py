"""The status stream (Server-Sent Events) of a scenario, on SQLite and PostgreSQL: it carries
the progress and ends with the final status; it keeps itself alive with heartbeats; a key holds
a bounded number of streams, and a slot comes back when its client disconnects."""

from __future__ import annotations

import json
import threading

import httpx
from fastapi.testclient import TestClient

from service.api.main import create_app
from tests.service.conftest import small_scenario
from tests.service.processes import live_server
from tests.service.running import run_until_idle


def _events(lines) -> list[tuple[str, dict]]:
    out, event = [], "message"
    for line in lines:
        if line.startswith("event:"):
            event = line[6:].strip()
        elif line.startswith("data:"):
            out.append((event, json.loads(line[5:])))
    return out


def test_the_stream_carries_the_progress_and_ends_with_the_final_status(settings):
    with TestClient(create_app(settings)) as client:
        sid = client.post("/v1/scenarios", json=small_scenario(satellites=4, samples=240)).json()[
            "id"
        ]
        engine = threading.Thread(target=run_until_idle, args=(settings,))
        engine.start()
        with client.stream("GET", f"/v1/scenarios/{sid}/events") as stream:
            assert stream.headers["content-type"].startswith("text/event-stream")
            events = _events(stream.iter_lines())  # returns when the server ends the stream
        engine.join()
    statuses = [data["status"] for _, data in events]
    assert statuses[0] in ("queued", "running") and statuses[-1] == "succeeded"
    assert all(kind == "status" and data["id"] == sid for kind, data in events)
    progress = [data["progress"] for _, data in events]
    assert progress == sorted(progress) and progress[-1] == 1.0


def test_streams_are_capped_per_key_kept_alive_and_freed_on_disconnect(database_url):
    server = live_server(
        database_url,
        LUNARBEAM_EMBEDDED_WORKERS="0",  # nothing runs: the scenario stays queued
        LUNARBEAM_EVENTS_MAX_STREAMS_PER_KEY="1",
        LUNARBEAM_EVENTS_HEARTBEAT_S="0.2",
        LUNARBEAM_EVENTS_POLL_S="0.05",
    )
    with server as base, httpx.Client(base_url=base, timeout=10.0) as http:
        sid = http.post("/v1/scenarios", json=small_scenario()).json()["id"]
        url = f"/v1/scenarios/{sid}/events"
        with http.stream("GET", url) as first:
            lines = first.iter_lines()
            seen = [next(lines) for _ in range(6)]
            assert any(line.startswith("event: status") for line in seen)
            assert ": heartbeat" in [next(lines) for _ in range(3)]
            refused = http.get(url)
            assert refused.status_code == 429 and refused.headers["retry-after"] == "5"
            assert refused.headers["content-type"] == "application/problem+json"
        # the first client went away: its slot is free again (give the server a moment)
        for _ in range(50):
            with http.stream("GET", url) as again:
                if again.status_code == 200:
                    break
            threading.Event().wait(0.1)
        assert again.status_code == 200
        missing = "/v1/scenarios/00000000-0000-0000-0000-000000000000/events"
        assert http.get(missing).status_code == 404
