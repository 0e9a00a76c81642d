"""Bring-your-own ephemeris over the API: a scenario exported as OEM and uploaded again runs
without propagation, gives the same ephemerides (< 1 mm) and the same summary; bad files are
refused with 422 naming the line or keyword."""

from __future__ import annotations

import numpy as np
import pytest

from tests.service.conftest import small_scenario
from tests.service.running import run_until_idle

MM_KM = 1e-6


def test_uploaded_oem_round_trips_and_reproduces_the_summary(client, settings):
    original = client.post("/v1/scenarios", json=small_scenario(satellites=2)).json()["id"]
    run_until_idle(settings)
    texts = [
        client.get(
            f"/v1/scenarios/{original}/satellites/{n}/ephemeris", params={"format": "oem"}
        ).text
        for n in (1, 2)
    ]
    spec = client.get(f"/v1/scenarios/{original}").json()["spec"]
    spec["satellites"] = {"oem": texts}
    spec["name"] = "uploaded"
    r = client.post("/v1/scenarios", json=spec)
    assert r.status_code == 202, r.text
    uploaded = r.json()["id"]
    run_until_idle(settings)
    assert client.get(f"/v1/scenarios/{uploaded}").json()["status"] == "succeeded"
    for n in (1, 2):
        a = client.get(f"/v1/scenarios/{original}/satellites/{n}/ephemeris").json()
        b = client.get(f"/v1/scenarios/{uploaded}/satellites/{n}/ephemeris").json()
        assert np.abs(np.array(a["r_km"]) - np.array(b["r_km"])).max() < MM_KM
    s1 = client.get(f"/v1/scenarios/{original}/summary").json()
    s2 = client.get(f"/v1/scenarios/{uploaded}/summary").json()
    assert s1["access"] == s2["access"] and s1["handovers"] == s2["handovers"]
    assert s2["panels"]["tracking"]["mean_harvested_power_w"] == pytest.approx(
        s1["panels"]["tracking"]["mean_harvested_power_w"], rel=1e-9
    )


def test_bad_oem_uploads_are_422_naming_the_line_or_key(client):
    body = {
        "satellites": {
            "oem": [
                "CCSDS_OEM_VERS = 2.0\nMETA_START\nOBJECT_NAME = X\n"
                "OBJECT_ID = X\nCENTER_NAME = EARTH\nREF_FRAME = ICRF\n"
                "TIME_SYSTEM = UTC\nSTART_TIME = 2025-01-01T00:00:00\n"
                "STOP_TIME = 2025-01-02T00:00:00\nMETA_STOP\n"
            ]
        }
    }
    r = client.post("/v1/scenarios", json=body)
    assert r.status_code == 422 and "CENTER_NAME" in r.json()["detail"]
    body["satellites"]["oem"] = ["not an oem"]
    r = client.post("/v1/scenarios", json=body)
    assert r.status_code == 422 and "satellites.oem[0] line 1" in r.json()["detail"]
