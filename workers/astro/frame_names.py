"""The names of the frames (no rotations here, so that modules which only name a frame —
gravity-field readers, the API — need not load the ephemeris kernels or compiled code)."""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Frame"]


class Frame(StrEnum):
    MOON_ICRF = "MOON_ICRF"
    MOON_J2000_EQ = "MOON_J2000_EQ"
    MOON_PA = "MOON_PA"
    MOON_ME = "MOON_ME"
