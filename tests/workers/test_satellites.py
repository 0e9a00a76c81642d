"""What changes a satellite's propagation cache key, and what must not."""

from __future__ import annotations

import pytest

from service.submission import resolve_body
from workers.satellites import propagation_keys


def _keys(**overrides: object) -> list[str]:
    body = {
        "preset": "paper-40-quad",
        "overrides": {"samples": 120, "satellites": {"constellation": {"count": 4}}, **overrides},
    }
    return propagation_keys(resolve_body(body))


BASE = _keys()


def test_keys_are_stable_and_one_per_satellite():
    assert _keys() == BASE
    assert len(set(BASE)) == 4


@pytest.mark.parametrize(
    "overrides",
    [
        {"name": "renamed"},
        {"link": {"transmit_power_w": 500.0, "wavelength_nm": 1064.0}},
        {"receiver": {"diameter_m": 2.0}},
        {"panels": ["tracking"]},
        {"site": {"lat_deg": -89.0, "elevation_mask_deg": 10.0}},
        {"selection": {"rule": "max_power", "min_dwell_s": 600.0}},
        {"battery": {"load_w": 100.0, "capacity_wh": 1000.0}},
        {"station_keeping": {"phase_tolerance_deg": 5.0}},
    ],
    ids=lambda o: next(iter(o)),
)
def test_what_only_the_analysis_reads_keeps_every_key(overrides):
    assert _keys(**overrides) == BASE


@pytest.mark.parametrize(
    "overrides",
    [
        {"epoch": "2025-01-02T00:00:00Z"},
        {"step_s": 30.0},
        {"samples": 121},
        {"force_model": {"gravity": {"degree": 50, "order": 50}}},
        {"force_model": {"third_bodies": ["earth"]}},
        {"force_model": {"srp": {"enabled": False}}},
        {"force_model": {"integrator": {"max_step_s": 10.0}}},
        {"satellites": {"constellation": {"count": 4, "a_km": 1838.0}}},
        {"satellites": {"constellation": {"count": 4}, "initialisation": "mean_rate"}},
    ],
    ids=lambda o: next(iter(o)),
)
def test_what_the_propagation_reads_changes_every_key(overrides):
    changed = _keys(**overrides)
    assert not set(changed) & set(BASE)


def test_moving_one_satellite_changes_only_its_own_key():
    four = {"count": 4, "ta_step_deg": 90.0}
    spaced = _keys(satellites={"constellation": four})
    wider = _keys(satellites={"constellation": {**four, "ta_step_deg": 91.0}})
    assert spaced[0] == wider[0]  # the first satellite sits at ν = 0 in both layouts
    assert not set(spaced[1:]) & set(wider[1:])


def test_flown_keys_cover_the_plane_and_the_station_keeping_settings():
    # count 8 on the quad layout: satellites k and k + 4 share plane k
    eight = {"count": 8, "ta_step_deg": 45.0}
    plain = _keys(satellites={"constellation": eight})
    flown = _keys(satellites={"constellation": eight}, station_keeping={"mode": "flown"})
    assert not set(flown) & set(plain)
    assert _keys(satellites={"constellation": eight}, station_keeping={"mode": "estimate"}) == plain
    tighter = _keys(
        satellites={"constellation": eight},
        station_keeping={"mode": "flown", "phase_tolerance_deg": 2.0},
    )
    assert not set(tighter) & set(flown)
    # turning plane 1 (satellites 2 and 6) changes their flown keys only
    turned = _keys(
        satellites={"constellation": {**eight, "raan_deg": [0.0, 95.0, 225.0, 315.0]}},
        station_keeping={"mode": "flown"},
    )
    assert [k for k in range(8) if turned[k] != flown[k]] == [1, 5]


def test_flown_against_the_constellation_every_key_covers_every_satellite():
    eight = {"count": 8, "ta_step_deg": 45.0}
    keeping = {"mode": "flown", "phase_reference": "constellation"}
    flown = _keys(satellites={"constellation": eight}, station_keeping=keeping)
    turned = _keys(
        satellites={"constellation": {**eight, "raan_deg": [0.0, 95.0, 225.0, 315.0]}},
        station_keeping=keeping,
    )
    assert not set(turned) & set(flown)
