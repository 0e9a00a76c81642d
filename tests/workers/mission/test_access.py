import numpy as np
import pytest

from workers.astro.constants import R_MOON_MEAN_KM
from workers.astro.site import Topocentric
from workers.mission.access import best_elevation_rad, geometry, windows

DEG = np.pi / 180


def _site_at_origin_pole(n: int) -> Topocentric:
    up = np.tile([0.0, 0.0, -1.0], (n, 1))
    return Topocentric(
        np.tile([0.0, 0.0, -R_MOON_MEAN_KM], (n, 1)),
        up,
        np.tile([0.0, 1.0, 0.0], (n, 1)),
        np.tile([1.0, 0.0, 0.0], (n, 1)),
    )


def test_overhead_visible_and_below_horizon_not():
    site = _site_at_origin_pole(1)
    sats = np.array([[[0.0, 0.0, -1837.4]], [[0.0, 0.0, 1837.4]], [[1837.4, 0.0, 0.0]]])
    geo = geometry(sats, np.ones((3, 1), bool), site, 0.0)
    assert geo.visible[:, 0].tolist() == [True, False, False]
    assert geo.elevation_rad[0, 0] == pytest.approx(np.pi / 2)


def test_pass_duration_matches_circular_orbit_geometry():
    # Polar circular orbit through the pole: visible while the central angle from the site is
    # below acos(R/r), i.e. for 2·acos(R/r)/n seconds.
    gm, r = 4902.8, 1837.4
    n = np.sqrt(gm / r**3)
    t = np.arange(0.0, 2 * np.pi / n, 1.0)
    u = n * t + np.pi / 2  # starts over the north pole, passes the south pole at mid-window
    sats = (r * np.stack([np.cos(u), np.zeros_like(u), np.sin(u)], 1))[None]
    geo = geometry(sats, np.ones((1, t.size), bool), _site_at_origin_pole(t.size), 0.0)
    expected = 2 * np.arccos(R_MOON_MEAN_KM / r) / n
    assert geo.visible.sum() == pytest.approx(expected, abs=2.0)
    (w,) = windows(geo.visible, geo.elevation_rad)
    assert w.max_elevation_rad == pytest.approx(np.pi / 2, abs=1e-2)  # 1 s sampling


def test_terrain_mask_blocks_low_satellites_in_its_sector():
    site = _site_at_origin_pole(1)
    # 20° elevation, one toward azimuth 0 (north = +x here) and one toward azimuth 180°.
    el = 20 * DEG
    d = 500.0
    north = np.array([d * np.cos(el), 0, -R_MOON_MEAN_KM - d * np.sin(el)])
    south = np.array([-d * np.cos(el), 0, -R_MOON_MEAN_KM - d * np.sin(el)])
    horizon = (np.radians([0, 90, 180, 270]), np.radians([30, 0, 0, 0]))
    geo = geometry(np.array([[north], [south]]), np.ones((2, 1), bool), site, 0.0, horizon)
    assert geo.visible[:, 0].tolist() == [False, True]


def _seen_at(elevation_deg: np.ndarray, azimuth_deg: float, range_km: float = 500.0):
    """(K, N, 3) positions seen from the pole site at the given elevations (K, N)."""
    site = _site_at_origin_pole(elevation_deg.shape[1])
    el, az = np.radians(elevation_deg), np.radians(azimuth_deg)
    d = range_km * (
        np.cos(el)[..., None] * (np.cos(az) * site.north + np.sin(az) * site.east)[None]
        + np.sin(el)[..., None] * site.up[None]
    )
    return site.r_km[None] + d, site


def test_the_access_margin_is_the_lowest_best_elevation():
    # Two satellites over four samples; the best elevations are 30, 12, 7.5 and 40°, so the
    # margin is 7.5°: continuous under any mask up to 7.5° and not above.
    elevations = np.array([[30.0, 12.0, -20.0, 40.0], [10.0, -5.0, 7.5, 15.0]])
    sats, site = _seen_at(elevations, 45.0)
    geo = geometry(sats, np.ones((2, 4), bool), site, 0.0)
    best = np.degrees(best_elevation_rad(geo))
    assert best == pytest.approx([30.0, 12.0, 7.5, 40.0])
    for mask_deg, continuous in ((7.4, True), (7.6, False)):
        masked = geometry(sats, np.ones((2, 4), bool), site, np.radians(mask_deg))
        assert masked.visible.any(axis=0).all() == continuous


def test_the_margin_is_negative_without_continuous_access_and_skips_blocked_satellites():
    elevations = np.array([[20.0, -3.0], [25.0, -8.0]])
    sats, site = _seen_at(elevations, 90.0)
    flying = np.array([[True, True], [False, True]])  # the second has impacted at sample 0
    geo = geometry(sats, flying, site, 0.0)
    assert np.degrees(best_elevation_rad(geo)) == pytest.approx([20.0, -3.0])
    # A 30° wall towards the east hides both: no satellite is clear, the margin is −90°.
    wall = (np.radians([0.0, 180.0]), np.radians([30.0, 30.0]))
    walled = geometry(sats, flying, site, 0.0, wall)
    assert np.degrees(best_elevation_rad(walled)) == pytest.approx([-90.0, -90.0])
