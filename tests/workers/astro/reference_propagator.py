"""An independent reference propagator for tests: scipy DOP853 at rtol 1e-13 on a pure-numpy
force model (direct DE440 reads, direct PCK rotation, spherical-coordinate gravity sum)."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from tests.workers.astro import reference_gravity as ref
from workers.astro.bodies import moon_to_earth_km, moon_to_sun_km
from workers.astro.constants import GM_EARTH_DE440_KM3_S2, GM_SUN_DE440_KM3_S2
from workers.astro.forces import srp
from workers.astro.forces.model import ForceModel
from workers.astro.frames import Frame, rotation_to_icrf
from workers.astro.gravity_field import load_field


def _third(r: np.ndarray, body: np.ndarray, gm: float) -> np.ndarray:
    d = body - r
    return gm * (d / np.linalg.norm(d) ** 3 - body / np.linalg.norm(body) ** 3)


def reference_states(
    state: np.ndarray, t0_tdb_s: float, offsets_s: np.ndarray, model: ForceModel
) -> np.ndarray:
    """Positions (km) at ``offsets_s`` after ``t0_tdb_s`` of one MOON_ICRF state."""
    field = load_field(model.gravity_field, model.degree, model.order)
    sc = model.spacecraft

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        tt = np.array([t0_tdb_s + t])
        icrf_from_pa = rotation_to_icrf(Frame.MOON_PA, tt).matrix[0]
        r = y[:3]
        a = icrf_from_pa @ ref.acceleration(
            icrf_from_pa.T @ r, field.gm_km3_s2, field.ref_radius_km, field.c_nm, field.s_nm
        )
        earth = moon_to_earth_km(tt)[0][0]
        sun = moon_to_sun_km(tt)[0][0]
        if "earth" in model.third_bodies:
            a = a + _third(r, earth, GM_EARTH_DE440_KM3_S2)
        if "sun" in model.third_bodies:
            a = a + _third(r, sun, GM_SUN_DE440_KM3_S2)
        if model.srp:
            a = a + srp.acceleration_km_s2(r[None], sun, earth, sc.cr, sc.area_m2, sc.mass_kg)[0]
        return np.concatenate([y[3:], a])

    sol = solve_ivp(
        rhs,
        (0.0, float(offsets_s[-1])),
        state,
        method="DOP853",
        rtol=1e-13,
        atol=1e-12,
        t_eval=offsets_s,
    )
    return sol.y[:3].T
