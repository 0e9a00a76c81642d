"""Point-mass third-body attraction with the indirect term (Moon-centred frame).

    a = GM_b·[(r_b − r)/|r_b − r|³ − r_b/|r_b|³]

(Montenbruck & Gill 2000, eq. 3.37), r the satellite and r_b the body, both from the Moon's
centre, km; GM_b in km³/s²; result km/s² in the frame of the inputs.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["acceleration_km_s2", "third_body_kernel"]


@njit(cache=True, nogil=True)
def third_body_kernel(
    r_km: np.ndarray, r_body_km: np.ndarray, gm_km3_s2: float, out: np.ndarray
) -> None:
    """Add the third-body acceleration of one body to ``out`` (3,)."""
    dx = r_body_km[0] - r_km[0]
    dy = r_body_km[1] - r_km[1]
    dz = r_body_km[2] - r_km[2]
    d3 = (dx * dx + dy * dy + dz * dz) ** 1.5
    b3 = (r_body_km[0] ** 2 + r_body_km[1] ** 2 + r_body_km[2] ** 2) ** 1.5
    out[0] += gm_km3_s2 * (dx / d3 - r_body_km[0] / b3)
    out[1] += gm_km3_s2 * (dy / d3 - r_body_km[1] / b3)
    out[2] += gm_km3_s2 * (dz / d3 - r_body_km[2] / b3)


def acceleration_km_s2(r_km: np.ndarray, r_body_km: np.ndarray, gm_km3_s2: float) -> np.ndarray:
    """Third-body acceleration (km/s²) at (n, 3) positions for (n, 3) or (3,) body positions."""
    r = np.atleast_2d(np.asarray(r_km, dtype=np.float64))
    rb = np.broadcast_to(np.asarray(r_body_km, dtype=np.float64), r.shape)
    d = rb - r
    return gm_km3_s2 * (
        d / np.linalg.norm(d, axis=1, keepdims=True) ** 3
        - rb / np.linalg.norm(rb, axis=1, keepdims=True) ** 3
    )
