"""The constellation, the rover and the beam as a CZML scene for Cesium.

Positions are in the Moon's fixed frame (``MOON_ME``, metres; CZML ``referenceFrame:
FIXED``), which is the globe frame of a Cesium viewer whose globe is the Moon
(``Cesium.Ellipsoid.MOON``; see docs/exports.md). Each satellite's path comes thinned to
``service.exports.bundle.POINTS_PER_ORBIT`` samples per orbital period (Lagrange degree 5
between them, far below a pixel); the rover is a fixed point; each satellite's beam is a
line to the rover, available exactly over the schedule's beaming intervals of that
satellite. Built with czml3.
"""

from __future__ import annotations

import math
from datetime import datetime, timedelta

import numpy as np

__all__ = ["scene"]


def scene(
    name: str,
    epoch_utc: datetime,
    offsets_s: np.ndarray,
    t_tdb_s: np.ndarray,
    r_icrf_km: list[np.ndarray],
    rover_lat_lon_height: tuple[float, float, float],
    beams: dict[int, list[tuple[str, str]]],
) -> str:
    """The CZML document: satellite n's thinned positions ``r_icrf_km[n - 1]`` (m, 3) at
    ``t_tdb_s`` (m,), which are ``offsets_s`` seconds after ``epoch_utc``; the rover at
    (lat°, lon°, height m); ``beams[n]`` = satellite n's beaming intervals (UTC ISO)."""
    from czml3 import (
        Clock,
        Color,
        Document,
        Label,
        Packet,
        Path,
        Point,
        Polyline,
        PolylineMaterial,
        Position,
        PositionList,
        SolidColorMaterial,
        TimeInterval,
        TimeIntervalCollection,
    )

    from workers.astro.constants import R_MOON_MEAN_KM
    from workers.astro.frames import Frame, rotation_to_icrf

    to_icrf = rotation_to_icrf(Frame.MOON_ME, t_tdb_s).matrix  # (m, 3, 3): ME → ICRF
    start = epoch_utc.strftime("%Y-%m-%dT%H:%M:%SZ")
    end_iso = (epoch_utc + timedelta(seconds=float(offsets_s[-1]))).strftime("%Y-%m-%dT%H:%M:%SZ")
    packets = [
        Packet(
            id="document",
            name=name,
            version="1.0",
            clock=Clock(
                interval=TimeInterval(start=start, end=end_iso),
                currentTime=start,
                multiplier=60,
                range="LOOP_STOP",
                step="SYSTEM_CLOCK_MULTIPLIER",
            ),
        )
    ]
    lat, lon, height_m = (
        math.radians(rover_lat_lon_height[0]),
        math.radians(rover_lat_lon_height[1]),
        rover_lat_lon_height[2],
    )
    radius_m = R_MOON_MEAN_KM * 1000.0 + height_m
    rover = [
        radius_m * math.cos(lat) * math.cos(lon),
        radius_m * math.cos(lat) * math.sin(lon),
        radius_m * math.sin(lat),
    ]
    packets.append(
        Packet(
            id="rover",
            name="rover",
            position=Position(referenceFrame="FIXED", cartesian=rover),
            point=Point(pixelSize=8, color=Color(rgba=[255, 200, 0, 255])),
            label=Label(text="rover", font="12pt sans-serif"),
        )
    )
    for n, r in enumerate(r_icrf_km, start=1):
        fixed_m = np.einsum("mji,mj->mi", to_icrf[: r.shape[0]], r) * 1000.0
        samples = np.column_stack([offsets_s[: r.shape[0]], fixed_m]).ravel().tolist()
        packets.append(
            Packet(
                id=f"sat-{n}",
                name=f"SAT-{n:03d}",
                position=Position(
                    referenceFrame="FIXED",
                    epoch=start,
                    cartesian=samples,
                    interpolationAlgorithm="LAGRANGE",
                    interpolationDegree=5,
                ),
                point=Point(pixelSize=5, color=Color(rgba=[120, 200, 255, 255])),
                path=Path(
                    leadTime=0,
                    trailTime=3600,
                    width=1,
                    resolution=120,
                    material=PolylineMaterial(
                        solidColor=SolidColorMaterial(color=Color(rgba=[120, 200, 255, 128]))
                    ),
                ),
            )
        )
        if beams.get(n):
            packets.append(
                Packet(
                    id=f"beam-{n}",
                    name=f"beam from SAT-{n:03d}",
                    availability=TimeIntervalCollection(
                        values=[TimeInterval(start=a, end=b) for a, b in beams[n]]
                    ),
                    polyline=Polyline(
                        positions=PositionList(references=[f"sat-{n}#position", "rover#position"]),
                        width=3,
                        material=PolylineMaterial(
                            solidColor=SolidColorMaterial(color=Color(rgba=[255, 64, 0, 255]))
                        ),
                    ),
                )
            )
    return Document(packets=packets).dumps()
