"""The scenario plots the API offers and the series each one draws, without matplotlib: the
API process checks a request against them; the render process draws (``service.plots``)."""

from __future__ import annotations

__all__ = ["PLOTS", "PLOT_FIELDS"]

PLOTS = ("power", "visibility", "access", "soc")
PLOT_FIELDS = {
    "power": ("tracking_harvested_power_w", "fixed_harvested_power_w"),
    "visibility": ("selected_satellite",),
    "access": ("visible_count",),
    "soc": ("soc",),
}
