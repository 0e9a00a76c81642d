"""From a scenario spec to results: the glue between ``service.spec`` and the pure libraries.

``satellite_states`` → ``propagate`` (workers.astro) → ``analyse`` (workers.mission). The
service splits propagation into satellite batches (``propagate_batch``) and runs ``analyse``
once they are all done; ``run_scenario`` does everything in-process for the CLI.
Degrees become radians here, once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import timedelta

import numpy as np

from service.spec import ScenarioSpec
from workers.astro.constants import R_MOON_MEAN_KM
from workers.astro.elements import cartesian_from_elements
from workers.astro.forces.model import ForceModel, SpacecraftSurface
from workers.astro.frames import Frame, rotation_to_icrf
from workers.astro.gravity_field import load_field
from workers.astro.propagation import Ephemeris, IntegratorSettings, propagate
from workers.astro.site import Site
from workers.astro.time import SampleGrid
from workers.mission import access, events, link, metrics, selection
from workers.mission.constellation import ElementSet
from workers.mission.energy import BatteryModel, simulate
from workers.mission.formation import (
    argument_of_latitude_rad,
    mean_rate_rad_s,
    phase_deviation_deg,
)
from workers.mission.schedule import schedule
from workers.satellites import element_set, propagation_keys

__all__ = [
    "AnalysisResult",
    "analyse",
    "grid_of",
    "propagate_batch",
    "run_scenario",
    "satellite_states",
]

ProgressCallback = Callable[[float], None]


def grid_of(spec: ScenarioSpec) -> SampleGrid:
    return SampleGrid(spec.epoch, spec.step_s, int(spec.samples))


def satellite_states(spec: ScenarioSpec) -> np.ndarray:
    """(K, 6) initial MOON_ICRF states (km, km/s) at the epoch, GM of the scenario's field."""
    els = element_set(spec)
    gm = load_field(spec.force_model.gravity.field, 0).gm_km3_s2
    r, v = cartesian_from_elements(
        els.a_km, els.e, els.i_rad, els.raan_rad, els.argp_rad, els.ta_rad, gm
    )
    to_icrf = rotation_to_icrf(Frame(els.frame), grid_of(spec).start_tdb_s)
    if to_icrf.matrix.ndim == 3:
        to_icrf = type(to_icrf)(to_icrf.src, to_icrf.dst, to_icrf.matrix[0])
    return np.hstack([to_icrf.apply(r), to_icrf.apply(v)])


def force_model_of(spec: ScenarioSpec) -> ForceModel:
    fm = spec.force_model
    return ForceModel(
        fm.gravity.field,
        fm.gravity.degree,
        fm.gravity.order,
        tuple(fm.third_bodies),
        fm.srp.enabled,
        fm.albedo.enabled,
        SpacecraftSurface(fm.srp.cr, fm.srp.area_m2, fm.srp.mass_kg),
    )


def integrator_of(spec: ScenarioSpec, threads: int = 2) -> IntegratorSettings:
    return IntegratorSettings(max_step_s=spec.force_model.integrator.max_step_s, threads=threads)


def oem_batch(
    spec: ScenarioSpec, indices: list[int], progress: ProgressCallback | None = None
) -> Ephemeris:
    """Uploaded OEM satellites at 0-based ``indices``, interpolated onto the grid (no
    propagation); ``progress`` as for a propagation."""
    from workers.astro.oem import objects
    from workers.astro.oem_grid import states_on_grid

    grid = grid_of(spec)
    found = objects(spec.satellites.oem)

    def part(j: int) -> ProgressCallback | None:
        if progress is None:
            return None
        return lambda fraction: progress((j + fraction) / len(indices))

    states = np.stack(
        [
            states_on_grid(found[i][1], grid.t_tdb_s, found[i][0], progress=part(j))
            for j, i in enumerate(indices)
        ]
    )
    return Ephemeris(
        grid.t_tdb_s, states[:, :, :3], states[:, :, 3:], np.full(len(indices), -1, dtype=np.int64)
    )


# Bounds of a state that can belong to a lunar orbiter (km, km/s): inside the Moon (below the
# mean radius less the deepest basin, about 9 km) or faster than ten times the escape speed at
# the surface is an input or integration error, never an orbit.
INSIDE_MOON_KM = R_MOON_MEAN_KM - 10.0
ABSURD_RADIUS_KM = 1.0e6
ABSURD_SPEED_KM_S = 25.0


def check_states(spec: ScenarioSpec, indices: list[int], eph: Ephemeris) -> None:
    """Refuse an ephemeris with a non-finite state, a satellite inside the Moon, or an absurd
    radius or speed, before impact (``ValueError`` naming the satellite and the sample)."""
    radius = np.linalg.norm(eph.r_km, axis=2)
    speed = np.linalg.norm(eph.v_km_s, axis=2)
    finite = np.isfinite(eph.r_km).all(axis=2) & np.isfinite(eph.v_km_s).all(axis=2)
    tests = (
        (~finite, "a non-finite state"),
        (finite & (radius < INSIDE_MOON_KM), "a position inside the Moon"),
        (finite & (radius > ABSURD_RADIUS_KM), f"a radius over {ABSURD_RADIUS_KM:g} km"),
        (finite & (speed > ABSURD_SPEED_KM_S), f"a speed over {ABSURD_SPEED_KM_S:g} km/s"),
    )
    for bad, what in tests:
        bad &= eph.valid
        if bad.any():
            j, n = np.unravel_index(np.argmax(bad), bad.shape)
            when = (spec.epoch + timedelta(seconds=float(n) * spec.step_s)).isoformat()
            raise ValueError(f"satellite {indices[j] + 1} has {what} at sample {n} ({when})")


def propagate_batch(
    spec: ScenarioSpec,
    indices: list[int],
    threads: int = 2,
    progress: ProgressCallback | None = None,
) -> Ephemeris:
    """Propagate the satellites at 0-based ``indices`` of the spec (uploaded OEM satellites
    are interpolated instead); :func:`check_states` holds for the result."""
    eph = _ephemeris_of(spec, indices, threads, progress)
    check_states(spec, indices, eph)
    return eph


def _ephemeris_of(
    spec: ScenarioSpec, indices: list[int], threads: int, progress: ProgressCallback | None
) -> Ephemeris:
    if spec.satellites.oem is not None:
        return oem_batch(spec, indices, progress)
    if spec.satellites.initialisation == "mean_rate":
        from dataclasses import replace

        from workers.initialisation import mean_rate_states

        tuned = mean_rate_states(
            element_set(spec),
            indices,
            grid_of(spec),
            force_model_of(spec),
            load_field(spec.force_model.gravity.field, 0).gm_km3_s2,
            integrator_of(spec, threads),
        )
        eph = propagate(
            tuned.states,
            grid_of(spec),
            force_model_of(spec),
            settings=integrator_of(spec, threads),
            progress=progress,
        )
        return replace(
            eph, adjustment_m=tuned.adjustment_m, rate_mismatch_rad_s=tuned.rate_mismatch_rad_s
        )
    states = satellite_states(spec)[indices]
    return propagate(
        states,
        grid_of(spec),
        force_model_of(spec),
        settings=integrator_of(spec, threads),
        progress=progress,
    )


@dataclass
class AnalysisResult:
    """Summary (docs/metrics.md), time series columns, visibility windows and the beaming
    schedule (``workers.mission.schedule``) of one run."""

    summary: dict
    series: dict[str, np.ndarray]
    windows: list[dict] = field(default_factory=list)
    schedule: dict = field(default_factory=dict)


def link_parameters(spec: ScenarioSpec) -> link.LinkParameters:
    s = spec
    return link.LinkParameters(
        s.link.transmit_power_w,
        s.link.wavelength_nm * 1e-9,
        s.link.laser_efficiency,
        s.link.tx_aperture_m,
        s.link.misalignment_factor,
        s.link.pointing_jitter_urad * 1e-6,
        s.receiver.diameter_m,
        s.receiver.cell_efficiency,
    )


def _panel_model(spec: ScenarioSpec, panel: str) -> str:
    return "tracking" if panel == "tracking" else spec.fixed_model


def _initialisation_summary(spec: ScenarioSpec, eph: Ephemeris) -> dict:
    out: dict = {"mode": spec.satellites.initialisation}
    if eph.adjustment_m is not None:
        out.update(
            adjustments_m=[float(x) for x in eph.adjustment_m],
            max_abs_adjustment_m=float(np.abs(eph.adjustment_m).max()),
            max_rate_mismatch_rad_s=float(np.abs(eph.rate_mismatch_rad_s).max()),
        )
    return out


def _station_keeping(
    spec: ScenarioSpec, eph: Ephemeris, els: ElementSet, radius_km: np.ndarray
) -> dict:
    """First-order station-keeping Δv per satellite over the window (m/s).

    Phase: a satellite whose mean rate of argument of latitude differs by δṅ from its plane's
    mean drifts |δṅ|·T; if that exceeds the tolerance X, the rate is corrected once with a
    tangential two-burn change of a, δa = (2/3)(a/n)·δṅ, costing Δv = (n/2)|δa| = (a/3)|δṅ|.
    Altitude: if the lowest altitude h_min falls under Y, raising the periapsis by Y − h_min
    with a tangential burn at apoapsis costs Δv = (n/4)(Y − h_min) (Δr_p = 4Δv/n for a
    near-circular orbit). Impacted satellites are left out (null).
    """
    sk = spec.station_keeping
    t = eph.t_tdb_s - eph.t_tdb_s[0]
    duration = max(float(t[-1]), 1.0)
    flying = eph.impact_index < 0
    rates = np.zeros(els.count)
    if flying.any():
        rates[flying] = mean_rate_rad_s(t, eph.r_km[flying], eph.v_km_s[flying])
    gm = load_field(spec.force_model.gravity.field, 0).gm_km3_s2
    out: list[float | None] = []
    for k in range(els.count):
        if not flying[k]:
            out.append(None)
            continue
        d_rate = rates[k] - rates[flying & (els.plane == els.plane[k])].mean()
        a = float(np.mean(radius_km[k]))
        n = np.sqrt(gm / a**3)
        drift_deg = np.degrees(abs(d_rate) * duration)
        dv = a / 3.0 * abs(d_rate) if drift_deg > sk.phase_tolerance_deg else 0.0
        h_min = float(radius_km[k].min() - R_MOON_MEAN_KM)
        dv += n / 4.0 * max(0.0, sk.min_altitude_km - h_min)
        out.append(dv * 1000.0)
    known = [v for v in out if v is not None]
    return {
        "phase_tolerance_deg": sk.phase_tolerance_deg,
        "min_altitude_km": sk.min_altitude_km,
        "delta_v_m_s": out,
        "max_delta_v_m_s": max(known) if known else 0.0,
    }


def _formation(spec: ScenarioSpec, eph: Ephemeris) -> tuple[dict, np.ndarray]:
    """Phase spread between neighbours in each plane, and the altitude range, over the window
    (satellites that impacted are left out)."""
    els = element_set(spec)
    flying = eph.impact_index < 0
    radius = np.linalg.norm(eph.r_km, axis=2)
    valid = eph.valid
    altitude = radius[valid] - R_MOON_MEAN_KM
    deviation = np.zeros(eph.t_tdb_s.size)
    by_plane: dict[str, float] = {}
    station_keeping = _station_keeping(spec, eph, els, radius)
    if flying.sum() >= 2:
        u = argument_of_latitude_rad(eph.r_km[flying], eph.v_km_s[flying])
        deviation, per_plane = phase_deviation_deg(
            u, els.plane[flying], (els.ta_rad + els.argp_rad)[flying]
        )
        by_plane = {str(p + 1): v for p, v in per_plane.items()}
    return {
        "station_keeping": station_keeping,
        "max_phase_deviation_deg": float(deviation.max()),
        "max_phase_deviation_deg_by_plane": by_plane,
        "min_altitude_km": float(altitude.min()),
        "max_altitude_km": float(altitude.max()),
    }, deviation


def analyse(spec: ScenarioSpec, eph: Ephemeris) -> AnalysisResult:
    """Access, selection, link and metrics for a propagated scenario (numpy, no I/O)."""
    grid = grid_of(spec)
    surface = Site(
        np.deg2rad(spec.site.lat_deg), np.deg2rad(spec.site.lon_deg), spec.site.height_m / 1000.0
    )
    site = surface.in_icrf(eph.t_tdb_s)
    horizon = None
    if spec.site.terrain_mask:
        horizon = (
            np.deg2rad([p.azimuth_deg for p in spec.site.terrain_mask]),
            np.deg2rad([p.elevation_deg for p in spec.site.terrain_mask]),
        )
    geo = access.geometry(
        eph.r_km, eph.valid, site, np.deg2rad(spec.site.elevation_mask_deg), horizon
    )
    incidence = np.pi / 2 - geo.elevation_rad  # panel normal = local vertical
    params = link_parameters(spec)
    score_of = _selection_score(spec, params)
    score = score_of(geo.range_km, geo.elevation_rad)
    chosen = selection.select(score, geo.visible, spec.step_s, spec.selection.min_dwell_s)
    linked = chosen > 0
    cols = np.arange(grid.samples)
    pick = np.maximum(chosen - 1, 0)
    sel_range_km = np.where(linked, geo.range_km[pick, cols], 0.0)
    sel_incidence = np.where(linked, incidence[pick, cols], 0.0)
    sel_elevation = np.where(linked, geo.elevation_rad[pick, cols], 0.0)
    series: dict[str, np.ndarray] = {
        "selected_satellite": chosen.astype(np.int32),
        "range_km": sel_range_km,
        "incidence_deg": np.rad2deg(sel_incidence),
        "elevation_deg": np.rad2deg(sel_elevation),
        "visible_count": geo.visible.sum(axis=0).astype(np.int32),
    }
    summary: dict = {
        "samples": grid.samples,
        "step_s": spec.step_s,
        "access": metrics.access_summary(linked, spec.step_s),
        "handovers": selection.count_handovers(chosen),
        "panels": {},
    }
    for panel in spec.panels:
        power = np.where(
            linked,
            link.harvested_power_w(
                sel_range_km * 1000.0, sel_incidence, params, _panel_model(spec, panel)
            ),
            0.0,
        )
        series[f"{panel}_harvested_power_w"] = power
        series[f"{panel}_efficiency"] = power / params.transmit_power_w
        summary["panels"][panel] = metrics.panel_summary(
            power, linked, params.transmit_power_w, spec.step_s
        )
    if spec.battery is not None:
        b = spec.battery
        drive = series[f"{spec.panels[0]}_harvested_power_w"]
        res = simulate(
            drive,
            BatteryModel(b.load_w, b.capacity_wh, b.initial_soc, b.charge_efficiency),
            spec.step_s,
        )
        series["soc"] = res.soc
        summary["battery"] = {
            "panel": spec.panels[0],
            "min_soc": res.min_soc,
            "minutes_at_empty": res.minutes_at_empty,
        }
    summary["impacted_satellites"] = [int(k + 1) for k in np.flatnonzero(eph.impact_index >= 0)]
    summary["initialisation"] = _initialisation_summary(spec, eph)
    if spec.satellites.oem is None:
        summary["formation"], series["phase_deviation_deg"] = _formation(spec, eph)
    event_geometry = events.EventGeometry(
        eph.t_tdb_s,
        eph.r_km,
        eph.v_km_s,
        surface,
        np.deg2rad(spec.site.elevation_mask_deg),
        horizon,
    )
    windows = _windows(spec, event_geometry, geo, eph.valid)
    boundary = events.refine_boundaries(event_geometry, chosen, geo.visible, eph.valid, score_of)
    efficiency = {panel: series[f"{panel}_efficiency"] for panel in spec.panels}
    plan = schedule(chosen, boundary, event_geometry, spec.step_s, efficiency)
    for name, column in series.items():
        if column.dtype.kind == "f" and not np.all(np.isfinite(column)):
            raise ArithmeticError(f"non-finite values in {name}; refusing to store them")
    return AnalysisResult(summary, series, windows, plan)


def _selection_score(
    spec: ScenarioSpec, params: link.LinkParameters
) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The selection rule's score from range (km) and elevation (rad), higher is better:
    −range for ``min_range``, harvested power (W) on the rule's panel for ``max_power``."""
    if spec.selection.rule == "min_range":
        return lambda range_km, elevation_rad: -range_km
    model = _panel_model(spec, spec.selection.panel or spec.panels[0])
    return lambda range_km, elevation_rad: link.harvested_power_w(
        range_km * 1000.0, np.pi / 2 - elevation_rad, params, model
    )


def _windows(
    spec: ScenarioSpec,
    geo: events.EventGeometry,
    access_geo: access.AccessGeometry,
    valid: np.ndarray,
) -> list[dict]:
    """Visibility windows: first and last visible sample, duration (samples × step), highest
    elevation, and the refined rise and set (s after the first sample; None at the scenario's
    edges or an impact)."""
    found = access.windows(access_geo.visible, access_geo.elevation_rad)
    sat = np.array([w.satellite for w in found], dtype=int)
    first = np.array([w.start_index for w in found], dtype=int)
    last = np.array([w.end_index for w in found], dtype=int)
    rise, set_ = events.refine_windows(geo, sat, first, last, valid)
    rise_s, set_s = (events.offset_s(x, geo.t_tdb_s, spec.step_s) for x in (rise, set_))
    return [
        {
            "satellite": w.satellite,
            "start_index": w.start_index,
            "end_index": w.end_index,
            "duration_s": (w.end_index - w.start_index + 1) * spec.step_s,
            "max_elevation_deg": float(np.rad2deg(w.max_elevation_rad)),
            "rise_s": None if np.isnan(rise_s[n]) else float(rise_s[n]),
            "set_s": None if np.isnan(set_s[n]) else float(set_s[n]),
        }
        for n, w in enumerate(found)
    ]


@dataclass(frozen=True)
class SatelliteRecord:
    """One satellite's states (N, 6) in km and km/s, first impacted sample (−1 if none), and
    what its propagation reported besides (``adjustment_m``, ``rate_mismatch_rad_s``)."""

    states: np.ndarray
    impact_index: int
    meta: dict | None = None


def records_of(eph: Ephemeris) -> list[SatelliteRecord]:
    out = []
    for j in range(eph.r_km.shape[0]):
        meta = None
        if eph.adjustment_m is not None:
            meta = {
                "adjustment_m": float(eph.adjustment_m[j]),
                "rate_mismatch_rad_s": float(eph.rate_mismatch_rad_s[j]),
            }
        out.append(
            SatelliteRecord(np.hstack([eph.r_km[j], eph.v_km_s[j]]), int(eph.impact_index[j]), meta)
        )
    return out


def ephemeris_from_rows(t_tdb_s: np.ndarray, rows: list) -> Ephemeris:
    """One Ephemeris from per-satellite records (anything with states, impact_index, meta)."""
    states = np.stack([r.states for r in rows])
    metas = [r.meta for r in rows]
    tuned = all(m is not None for m in metas)
    return Ephemeris(
        t_tdb_s,
        states[:, :, :3],
        states[:, :, 3:],
        np.array([r.impact_index for r in rows], dtype=np.int64),
        adjustment_m=np.array([m["adjustment_m"] for m in metas]) if tuned else None,
        rate_mismatch_rad_s=(
            np.array([m["rate_mismatch_rad_s"] for m in metas]) if tuned else None
        ),
    )


def run_scenario(
    spec: ScenarioSpec,
    progress: ProgressCallback | None = None,
    cache: dict[str, SatelliteRecord] | None = None,
) -> tuple[Ephemeris, AnalysisResult]:
    """The whole pipeline in-process: propagate every satellite, then analyse.

    ``cache`` (propagation key → :class:`SatelliteRecord`) lets several runs share
    satellites, as the service's ephemeris cache does.
    """
    keys = propagation_keys(spec)
    cache = {} if cache is None else cache
    todo = sorted({keys.index(k) for k in keys if k not in cache})
    if todo:
        for i, record in zip(
            todo, records_of(propagate_batch(spec, todo, progress=progress)), strict=True
        ):
            cache[keys[i]] = record
    full = ephemeris_from_rows(grid_of(spec).t_tdb_s, [cache[k] for k in keys])
    return full, analyse(spec, full)
