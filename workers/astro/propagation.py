"""``propagate``: initial states + epoch + sample grid + force model → ephemeris.

The public entry point of the astro library. It validates everything before any work starts
(``ValueError`` with a message naming the quantity), tabulates the ephemerides, compiles the
force model and runs the multistep integrator on the sample grid, satellites split over threads
(the compiled kernels release the GIL), reporting progress between chunks of steps.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from workers.astro.bodies import build_table
from workers.astro.constants import R_MOON_MEAN_KM
from workers.astro.elements import elements_from_cartesian
from workers.astro.forces.model import CompiledForceModel, ForceModel, compile_force_model
from workers.astro.frames import Frame
from workers.astro.gravity_field import load_field
from workers.astro.integrator import integrate_chunk, start_history
from workers.astro.multistep_coefficients import adams_coefficients, stormer_cowell_coefficients
from workers.astro.steps import METHODS, Method, step_for
from workers.astro.stormer_cowell import integrate_chunk_sc
from workers.astro.time import SampleGrid

__all__ = ["Ephemeris", "IntegratorSettings", "PropagationCancelled", "propagate"]

ProgressCallback = Callable[[float], None]


class PropagationCancelled(Exception):
    """Raised by a progress callback to stop a propagation between chunks."""


@dataclass(frozen=True)
class IntegratorSettings:
    """Multistep PECE settings: the method (``stormer_cowell``, the second-order summed form,
    or ``adams``, Adams–Bashforth–Moulton on the first-order system), points k, largest step
    (s; None = the method's default), RK4 start-up sub-steps, threads and steps between
    progress reports."""

    method: Method = "stormer_cowell"
    order: int = 8
    max_step_s: float | None = None
    corrector_degree: int = 4  # split second evaluation (integrator.py); −1 = full PECE
    startup_substeps: int = 32
    threads: int = 2
    chunk_steps: int = 2160

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"integrator method must be one of {', '.join(METHODS)}")

    def step_for(self, output_step_s: float, degree: int) -> tuple[float, int]:
        """(integration step h, steps per output sample) for a field of ``degree``: see
        ``steps.step_for``."""
        return step_for(self.method, self.max_step_s, output_step_s, degree)


@dataclass(frozen=True)
class Ephemeris:
    """Positions (km) and velocities (km/s), shape (satellites, samples, 3), in ``frame``.

    ``impact_index[k]`` is the first sample at or after satellite k's impact (−1 if none):
    from there on its state is frozen at the impact point and it must not be used.
    """

    t_tdb_s: np.ndarray
    r_km: np.ndarray
    v_km_s: np.ndarray
    impact_index: np.ndarray
    frame: Frame = Frame.MOON_ICRF
    # Set when the initial states were tuned (workers.initialisation): per satellite, the
    # semi-major-axis change (m) and what the tuning left: the mean-rate mismatch (rad/s,
    # mean_rate) or the mean semi-major-axis error (m, mean_elements).
    adjustment_m: np.ndarray | None = None
    rate_mismatch_rad_s: np.ndarray | None = None
    mean_a_residual_m: np.ndarray | None = None

    @property
    def valid(self) -> np.ndarray:
        """(satellites, samples) mask: True where the satellite is still flying."""
        idx = np.arange(self.t_tdb_s.size)
        stop = np.where(self.impact_index < 0, self.t_tdb_s.size, self.impact_index)
        return idx[None, :] < stop[:, None]


def validate_states(states_km: np.ndarray, gm_km3_s2: float) -> None:
    """Refuse non-finite, unbound, or surface-grazing initial states (ValueError)."""
    if states_km.ndim != 2 or states_km.shape[1] != 6 or states_km.shape[0] == 0:
        raise ValueError("initial_states must have shape (satellites, 6)")
    if not np.all(np.isfinite(states_km)):
        raise ValueError("initial_states contain NaN or infinite values")
    for k, state in enumerate(states_km):
        el = elements_from_cartesian(state[:3], state[3:], gm_km3_s2)
        if not (0.0 <= el.e < 1.0) or el.a_km <= 0:
            raise ValueError(f"satellite {k + 1}: orbit is not elliptic (e = {el.e:.6g})")
        periapsis = el.a_km * (1.0 - el.e)
        if periapsis <= R_MOON_MEAN_KM:
            raise ValueError(
                f"satellite {k + 1}: periapsis radius {periapsis:.3f} km is under "
                f"the lunar surface ({R_MOON_MEAN_KM} km)"
            )


def propagate(
    initial_states: np.ndarray,
    grid: SampleGrid,
    force_model: ForceModel,
    *,
    settings: IntegratorSettings | None = None,
    progress: ProgressCallback | None = None,
) -> Ephemeris:
    """Propagate (satellites, 6) MOON_ICRF states (km, km/s) given at ``grid.start_utc``.

    Returns the states on every sample of ``grid``. ``progress(fraction)`` is called between
    chunks; it may raise :class:`PropagationCancelled` to stop.
    """
    settings = settings or IntegratorSettings()
    states = np.array(initial_states, dtype=np.float64, ndmin=2)
    field = load_field(force_model.gravity_field, force_model.degree, force_model.order)
    validate_states(states, field.gm_km3_s2)
    run = _Run.of(grid, force_model, settings)
    n_sat = states.shape[0]
    groups = [g for g in np.array_split(np.arange(n_sat), min(settings.threads, n_sat)) if g.size]
    r_out = np.empty((grid.samples, n_sat, 3))
    v_out = np.empty((grid.samples, n_sat, 3))
    impact_t = np.full(n_sat, np.inf)
    done_steps = [0] * len(groups)
    lock = threading.Lock()
    stop = threading.Event()

    def report(group: int, steps: int) -> None:
        with lock:
            done_steps[group] = steps
            if progress is not None and not stop.is_set():
                progress(sum(done_steps) / max(1, run.total_steps * len(groups)))

    def integrate(group: int) -> None:
        idx = groups[group]
        found = run.integrate(states[idx], stop, lambda steps: report(group, steps))
        if found is not None:
            r_out[:, idx], v_out[:, idx], impact_t[idx] = found

    with ThreadPoolExecutor(max_workers=len(groups)) as pool:
        futures = [pool.submit(integrate, g) for g in range(len(groups))]
        try:
            for f in futures:
                f.result()
        except BaseException:
            stop.set()
            raise
    impact_index = _freeze_after_impact(grid.t_tdb_s, impact_t, r_out, v_out)
    return Ephemeris(
        grid.t_tdb_s,
        np.ascontiguousarray(r_out.transpose(1, 0, 2)),
        np.ascontiguousarray(v_out.transpose(1, 0, 2)),
        impact_index,
    )


@dataclass(frozen=True)
class _Run:
    """One propagation's fixed inputs: the compiled force model on its ephemeris table, the
    step h (s) and steps per output sample, the number of steps, and the method's coefficients
    (Adams: βᴬᴮ, βᴬᴹ; Störmer–Cowell: σ, σ*, γ)."""

    settings: IntegratorSettings
    fm: CompiledForceModel
    t0_tdb_s: float
    h_s: float
    every: int
    samples: int
    total_steps: int
    coefficients: tuple[np.ndarray, ...]

    @classmethod
    def of(cls, grid: SampleGrid, force_model: ForceModel, settings: IntegratorSettings) -> _Run:
        h, every = settings.step_for(grid.step_s, force_model.degree)
        total_steps = (grid.samples - 1) * every
        t0 = grid.start_tdb_s
        table = build_table(t0, t0 + max(total_steps, settings.order) * h)
        coefficients = (
            adams_coefficients(settings.order)
            if settings.method == "adams"
            else stormer_cowell_coefficients(settings.order)
        )
        return cls(
            settings,
            compile_force_model(force_model, table),
            t0,
            h,
            every,
            grid.samples,
            total_steps,
            coefficients,
        )

    def integrate(
        self, states: np.ndarray, stop: threading.Event, report: Callable[[int], None]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """States (samples, n, 3) ×2 and impact epochs (TDB s, inf if none) of (n, 6)
        ``states``: RK4 start-up, then chunks of the method's steps with ``report(steps
        done)`` between them; None when ``stop`` is set."""
        k, n = self.settings.order, states.shape[0]
        r = np.ascontiguousarray(states[:, :3])
        v = np.ascontiguousarray(states[:, 3:])
        alive = np.ones(n, dtype=np.bool_)
        hit = np.full(n, np.inf)
        out_r = np.empty((self.samples, n, 3))
        out_v = np.empty((self.samples, n, 3))
        hist_v = np.empty((k, n, 3))
        hist_a = np.empty((k, n, 3))
        step, d = self._start(r, v, alive, hit, hist_v, hist_a, out_r, out_v)
        while step < self.total_steps:
            if stop.is_set():
                return None
            count = min(self.settings.chunk_steps, self.total_steps - step)
            t, h, c = self.t0_tdb_s + step * self.h_s, self.h_s, self.coefficients
            fm, every, low = self.fm, self.every, self.settings.corrector_degree
            if self.settings.method == "adams":
                integrate_chunk(
                    t, h, step, count, every, r, v, hist_v, hist_a, c[0], c[1],
                    alive, hit, R_MOON_MEAN_KM, fm, out_r, out_v, low,
                )  # fmt: skip
            else:
                integrate_chunk_sc(
                    t, h, step, count, every, r, d, hist_a, c[0], c[1], c[2],
                    alive, hit, R_MOON_MEAN_KM, fm, out_r, out_v, low,
                )  # fmt: skip
            step += count
            report(step)
        return out_r, out_v, hit

    def _start(
        self,
        r: np.ndarray,
        v: np.ndarray,
        alive: np.ndarray,
        hit: np.ndarray,
        hist_v: np.ndarray,
        hist_a: np.ndarray,
        out_r: np.ndarray,
        out_v: np.ndarray,
    ) -> tuple[int, np.ndarray]:
        """The first k − 1 steps by RK4 (filling the history and the samples among them);
        returns the step reached and the last position difference (km)."""
        start_k = min(self.settings.order, self.total_steps + 1)
        n = r.shape[0]
        sr, sv = np.empty((start_k, n, 3)), np.empty((start_k, n, 3))
        start_history(
            self.t0_tdb_s,
            self.h_s,
            start_k,
            self.settings.startup_substeps,
            r,
            v,
            alive,
            hit,
            R_MOON_MEAN_KM,
            self.fm,
            hist_v[:start_k],
            hist_a[:start_k],
            sr,
            sv,
        )
        for j in range(0, start_k, self.every):
            out_r[j // self.every], out_v[j // self.every] = sr[j], sv[j]
        d = sr[-1] - sr[-2] if start_k >= 2 else np.zeros_like(r)
        return start_k - 1, np.ascontiguousarray(d)


def _freeze_after_impact(
    t_samples: np.ndarray, impact_t: np.ndarray, r_out: np.ndarray, v_out: np.ndarray
) -> np.ndarray:
    """Each satellite's first sample at or after its impact (−1 if none); from there on its
    position is held at the last sample before and its velocity is zero (in place)."""
    impact_index = np.full(impact_t.size, -1, dtype=np.int64)
    for s in np.flatnonzero(np.isfinite(impact_t)):
        impact_index[s] = int(np.searchsorted(t_samples, impact_t[s] - 1e-9))
        r_out[impact_index[s] :, s] = r_out[max(impact_index[s] - 1, 0), s]
        v_out[impact_index[s] :, s] = 0.0
    return impact_index
