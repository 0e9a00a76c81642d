"""Completion webhooks against a real HTTP receiver on 127.0.0.1, on SQLite and PostgreSQL: the
notice arrives signed (checked with the Standard Webhooks reference library), a 500 is
retried, the attempts show in the scenario, a sweep is announced once it is final, and callback
hosts outside the allow-list are refused."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest
from fastapi.testclient import TestClient
from standardwebhooks.webhooks import Webhook, WebhookVerificationError

from service.api.main import create_app
from service.settings import Settings
from service.webhooks import sign
from tests.service.conftest import small_scenario
from tests.service.running import run_until_idle


class Receiver:
    """An HTTP server that records each POST and answers from ``answers`` (then 200)."""

    def __init__(self, answers: list[int]) -> None:
        self.answers: list[int] = list(answers)
        self.received: list[tuple[dict[str, str], bytes]] = []
        receiver = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:
                body = self.rfile.read(int(self.headers["content-length"]))
                receiver.received.append(({k.lower(): v for k, v in self.headers.items()}, body))
                self.send_response(receiver.answers.pop(0) if receiver.answers else 200)
                self.end_headers()

            def log_message(self, *args: object) -> None:
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_port}/hook"
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def wait_for(self, count: int, timeout: float = 30.0) -> list[tuple[dict[str, str], bytes]]:
        deadline = time.monotonic() + timeout
        while len(self.received) < count and time.monotonic() < deadline:
            time.sleep(0.05)
        assert len(self.received) >= count, f"{len(self.received)} of {count} notices arrived"
        return self.received


@pytest.fixture
def receiver() -> Iterator[Receiver]:
    r = Receiver([500])
    r.thread.start()
    yield r
    r.server.shutdown()


@pytest.fixture
def hooked(settings: Settings) -> Settings:
    return settings.model_copy(
        update={"webhook_allowed_hosts": "127.0.0.1", "webhook_backoff_s": 0.2}
    )


def _until(check, timeout: float = 15.0):
    deadline = time.monotonic() + timeout
    while not (value := check()) and time.monotonic() < deadline:
        time.sleep(0.05)
    return value


def test_a_scenario_notice_is_signed_retried_after_a_500_and_shown(hooked, receiver):
    with TestClient(create_app(hooked)) as client:
        body = {**small_scenario(satellites=2, samples=30), "callback_url": receiver.url}
        sid = client.post("/v1/scenarios", json=body).json()["id"]
        assert client.get(f"/v1/scenarios/{sid}").json()["callback"]["state"] == "waiting"
        run_until_idle(hooked)
        (first_headers, first), (headers, raw) = receiver.wait_for(2)
        secret = client.get("/v1/webhooks/secret").json()["secret"]
        notice = Webhook(secret).verify(raw, headers)
        assert notice["type"] == "scenario.succeeded" and notice["data"]["id"] == sid
        assert first == raw and first_headers["webhook-id"] == headers["webhook-id"]
        with pytest.raises(WebhookVerificationError):
            Webhook(secret).verify(raw.replace(b"succeeded", b"failed"), headers)
        callback = _until(
            lambda: (
                (c := client.get(f"/v1/scenarios/{sid}").json()["callback"])["state"] == "delivered"
                and c
            )
        )
    assert callback and callback["webhook_id"] == headers["webhook-id"]
    assert [a["status_code"] for a in callback["attempts"]] == [500, 200]


def test_a_sweep_is_announced_once_every_point_has_finished(hooked, receiver):
    receiver.answers.clear()
    with TestClient(create_app(hooked)) as client:
        grid = {"link.transmit_power_w": [500.0, 1000.0]}
        body = {"base": small_scenario(2, 30), "grid": grid, "callback_url": receiver.url}
        sweep = client.post("/v1/sweeps", json=body).json()["id"]
        run_until_idle(hooked)
        _, raw = receiver.wait_for(1)[0]
        time.sleep(1.0)  # later rounds find nothing new to announce
        assert len(receiver.received) == 1
        assert _until(
            lambda: client.get(f"/v1/sweeps/{sweep}").json()["callback"]["state"] == "delivered"
        )
    notice = json.loads(raw)
    assert notice["type"] == "sweep.succeeded" and notice["data"]["id"] == sweep


@pytest.mark.parametrize(
    "url",
    [
        "http://10.0.0.1/hook",
        "http://169.254.169.254/latest/meta-data",
        "http://user:pw@127.0.0.1/hook",
        "ftp://127.0.0.1/hook",
        "http://127.0.0.1:99999/hook",
    ],
)
def test_callbacks_outside_the_allow_list_are_refused(hooked, url):
    with TestClient(create_app(hooked)) as client:
        r = client.post("/v1/scenarios", json={**small_scenario(), "callback_url": url})
        assert r.status_code == 422 and r.headers["content-type"] == "application/problem+json"
        assert "callback_url" in r.text
        design = {"planes_raan_deg": [0.0], "k_min": 2, "k_max": 3, "callback_url": url}
        assert client.post("/v1/designs", json=design).status_code == 422
        assert client.get("/v1/scenarios").json()["data"] == []  # nothing was stored


def test_webhooks_are_off_while_the_allow_list_is_empty(client):
    url = "http://127.0.0.1:9/hook"
    r = client.post("/v1/scenarios", json={**small_scenario(), "callback_url": url})
    assert r.status_code == 422 and "webhooks are off" in r.text


def test_the_signature_is_the_reference_one():
    # the example of the Standard Webhooks specification
    secret, msg, at = (
        "whsec_MfKQ9r8GKYqrTwjUPD8ILPZIo2LaLaSw",
        "msg_p5jXN8AQM9LWM0D4loKWxJek",
        1614265330,
    )
    expected = "v1,g0hM9SsE+OTPJTGt/tmIKtSyZlE3uFJELVlNIOLJ1OE="
    assert sign(secret, msg, at, b'{"test": 2432232314}') == expected
