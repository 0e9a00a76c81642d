"""The names of the stored time-series columns, defined once (docs/metrics.md gives each
one's definition and unit). One value per sample; 0 where no satellite is beaming."""

from __future__ import annotations

__all__ = [
    "ELEVATION_DEG",
    "FLEET_MIN_SOC",
    "INCIDENCE_DEG",
    "PHASE_DEVIATION_DEG",
    "RANGE_KM",
    "SELECTED_SATELLITE",
    "SLOT_DEVIATION_DEG",
    "SOC",
    "VISIBLE_COUNT",
    "efficiency",
    "harvested_power",
    "satellite_soc",
]

SELECTED_SATELLITE = "selected_satellite"  # 1-based number of the beaming satellite, 0 = none
RANGE_KM = "range_km"  # to the beaming satellite
INCIDENCE_DEG = "incidence_deg"  # of the beam on a horizontal panel
ELEVATION_DEG = "elevation_deg"  # of the beaming satellite
VISIBLE_COUNT = "visible_count"  # satellites above the masks
SOC = "soc"  # rover battery state of charge, fraction 0…1
PHASE_DEVIATION_DEG = "phase_deviation_deg"  # worst neighbour-spacing error, any plane
FLEET_MIN_SOC = "fleet_min_soc"  # lowest state of charge of any satellite on its own power
SLOT_DEVIATION_DEG = "slot_deviation_deg"  # worst departure of a satellite from its slot


def harvested_power(panel: str) -> str:
    """Electrical power out of ``panel`` (W)."""
    return f"{panel}_harvested_power_w"


def efficiency(panel: str) -> str:
    """End-to-end efficiency on ``panel``: harvested over transmitted power, fraction 0…1."""
    return f"{panel}_efficiency"


def satellite_soc(k: int) -> str:
    """State of charge of satellite ``k`` (1-based) on its own power, fraction 0…1."""
    return f"satellite_{k}_soc"
