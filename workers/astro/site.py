"""Surface sites: latitude, longitude, height in MOON_ME, and their local topocentric axes.

The Moon is taken as a sphere of radius 1737.4 km (IAU WGCCRE mean radius), so the local
vertical is radial. Topocentric axes: up = (cos φ cos λ, cos φ sin λ, sin φ),
east = (−sin λ, cos λ, 0), north = up × east. At a pole these stay defined by the given
longitude: at 90° S, λ = 0°, north points along +x of MOON_ME (the prime meridian).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from workers.astro.constants import R_MOON_MEAN_KM
from workers.astro.frames import Frame, rotation_to_icrf

__all__ = ["Site", "Topocentric"]


@dataclass(frozen=True)
class Topocentric:
    """Site position (km) and its up/east/north unit vectors, each (n, 3), in MOON_ICRF."""

    r_km: np.ndarray
    up: np.ndarray
    east: np.ndarray
    north: np.ndarray


@dataclass(frozen=True)
class Site:
    """A surface site: latitude and longitude (rad) and height (km) above the mean sphere."""

    lat_rad: float
    lon_rad: float
    height_km: float = 0.0

    def axes_me(self) -> np.ndarray:
        """(4, 3): position (km), up, east, north in MOON_ME."""
        cl, sl = np.cos(self.lat_rad), np.sin(self.lat_rad)
        co, so = np.cos(self.lon_rad), np.sin(self.lon_rad)
        up = np.array([cl * co, cl * so, sl])
        east = np.array([-so, co, 0.0])
        north = np.cross(up, east)
        return np.vstack([(R_MOON_MEAN_KM + self.height_km) * up, up, east, north])

    def in_icrf(self, t_tdb_s: np.ndarray) -> Topocentric:
        """The site and its axes at each instant, MOON_ICRF."""
        rot = rotation_to_icrf(Frame.MOON_ME, np.atleast_1d(t_tdb_s))
        axes = self.axes_me()
        r, up, east, north = (rot.apply(np.broadcast_to(a, (rot.matrix.shape[0], 3))) for a in axes)
        return Topocentric(r, up, east, north)
