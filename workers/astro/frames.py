"""Named reference frames and typed rotations between them.

Frames (README: Physics, frames and data):

* ``MOON_ICRF``: Moon-centred, ICRF axes; the integration frame.
* ``MOON_J2000_EQ``: Moon-centred inertial, z along the lunar pole of the IAU/WGCCRE 2009 model
  (Archinal et al. 2011, Table 2, periodic terms included) evaluated at the J2000 epoch
  (d = 0, T = 0), x along the ascending node of that equator on the ICRF equator. This is our
  reading of the study tool's "Moon Inertial" (lunar equator frozen at J2000, not of date);
  ``tests/workers/astro/test_frames.py::test_moon_j2000_eq_pole_matches_iau`` pins it.
* ``MOON_PA``: DE440 lunar principal axes, from the Euler angles (φ, θ, ψ) of the binary PCK
  ``moon_pa_de440_200625.bpc``: PA ← ICRF = R3(ψ)·R1(θ)·R3(φ), Rk the frame rotation about axis k.
* ``MOON_ME``: mean-Earth/polar axis, ME ← PA the constant rotation of NAIF's
  ``moon_de440_220930.tf`` (MOON_ME_DE440_ME421): TK angles (67.8526″, 78.6944″, 0.2785″) about
  axes (3, 2, 1), i.e. PA ← ME = R1(0.2785″)·R2(78.6944″)·R3(67.8526″) (checked against the
  Earth vectors NAIF prints in that kernel's example, to 1 m).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from jplephem.pck import PCK
from numba import njit

from workers.astro.constants import ARCSEC_RAD, DAY_S, J2000_JD
from workers.astro.data import data_file
from workers.astro.frame_names import Frame

__all__ = [
    "Frame",
    "Rotation",
    "me_from_pa",
    "pa_euler_angles",
    "rotation_to_icrf",
]


@dataclass(frozen=True)
class Rotation:
    """A rotation taking vectors from frame ``src`` to frame ``dst``.

    ``matrix`` is (3, 3) or (n, 3, 3) for one rotation per instant. Compose destination-first:
    ``me_from_icrf = me_from_pa @ pa_from_icrf``; frames must chain or ``ValueError`` is raised.
    """

    src: Frame
    dst: Frame
    matrix: np.ndarray

    def apply(self, vectors: np.ndarray) -> np.ndarray:
        """Rotate (3,) or (n, 3) vectors (one matrix for all, or one per row)."""
        vectors = np.asarray(vectors, dtype=np.float64)
        if self.matrix.ndim == 2:
            return vectors @ self.matrix.T
        return np.einsum("nij,nj->ni", self.matrix, vectors)

    def inverse(self) -> Rotation:
        return Rotation(self.dst, self.src, np.swapaxes(self.matrix, -1, -2))

    def __matmul__(self, other: Rotation) -> Rotation:
        if other.dst != self.src:
            raise ValueError(f"cannot chain {self.dst}←{self.src} after {other.dst}←{other.src}")
        return Rotation(other.src, self.dst, self.matrix @ other.matrix)


def _r1(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([one, zero, zero], -1), np.stack([zero, c, s], -1), np.stack([zero, -s, c], -1)],
        -2,
    )


def _r2(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, zero, -s], -1), np.stack([zero, one, zero], -1), np.stack([s, zero, c], -1)],
        -2,
    )


def _r3(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, s, zero], -1), np.stack([-s, c, zero], -1), np.stack([zero, zero, one], -1)],
        -2,
    )


_IAU_E_AT_J2000_DEG = {
    1: 125.045,
    2: 250.089,
    3: 260.008,
    4: 176.625,
    6: 311.589,
    7: 134.963,
    10: 15.134,
    13: 25.053,
}


def iau_moon_pole_j2000_rad() -> tuple[float, float]:
    """Right ascension and declination (rad, ICRF) of the lunar pole, IAU/WGCCRE 2009, at J2000.

    α0 = 269.9949° + 0.0031°T − 3.8787° sin E1 − 0.1204° sin E2 + 0.0700° sin E3 − 0.0172° sin E4
         + 0.0072° sin E6 − 0.0052° sin E10 + 0.0043° sin E13,
    δ0 = 66.5392° + 0.0130°T + 1.5419° cos E1 + 0.0239° cos E2 − 0.0278° cos E3
         + 0.0068° cos E4 − 0.0029° cos E6 + 0.0009° cos E7 + 0.0008° cos E10 − 0.0009° cos E13,
    with the E_k at d = 0 (Archinal et al. 2011, Celest. Mech. Dyn. Astr. 109, 101, Table 2).
    """
    E = {k: np.deg2rad(v) for k, v in _IAU_E_AT_J2000_DEG.items()}
    ra_deg = (
        269.9949
        - 3.8787 * np.sin(E[1])
        - 0.1204 * np.sin(E[2])
        + 0.0700 * np.sin(E[3])
        - 0.0172 * np.sin(E[4])
        + 0.0072 * np.sin(E[6])
        - 0.0052 * np.sin(E[10])
        + 0.0043 * np.sin(E[13])
    )
    dec_deg = (
        66.5392
        + 1.5419 * np.cos(E[1])
        + 0.0239 * np.cos(E[2])
        - 0.0278 * np.cos(E[3])
        + 0.0068 * np.cos(E[4])
        - 0.0029 * np.cos(E[6])
        + 0.0009 * np.cos(E[7])
        + 0.0008 * np.cos(E[10])
        - 0.0009 * np.cos(E[13])
    )
    return float(np.deg2rad(ra_deg)), float(np.deg2rad(dec_deg))


@cache
def _j2000eq_from_icrf_matrix() -> np.ndarray:
    ra, dec = iau_moon_pole_j2000_rad()
    z = np.array([np.cos(dec) * np.cos(ra), np.cos(dec) * np.sin(ra), np.sin(dec)])
    x = np.array([-np.sin(ra), np.cos(ra), 0.0])  # ascending node: ICRF z × pole, normalised
    y = np.cross(z, x)
    return np.vstack([x, y, z])


@cache
def _pck() -> PCK:
    return PCK.open(str(data_file("moon_pa_de440_200625.bpc").path))


def pa_euler_angles(t_tdb_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """DE440 lunar Euler angles (φ, θ, ψ) in rad and their rates in rad/s, shape (n, 3) each."""
    t = np.atleast_1d(np.asarray(t_tdb_s, dtype=np.float64))
    angles = np.empty((t.size, 3))
    rates = np.empty((t.size, 3))
    done = np.zeros(t.size, dtype=bool)
    for segment in _pck().segments:
        inside = (t >= segment.initial_second) & (t <= segment.final_second) & ~done
        if inside.any():
            jd = J2000_JD + t[inside] / DAY_S
            whole = np.floor(jd)
            a, r = segment.compute(whole, jd - whole, derivative=True)
            angles[inside], rates[inside] = np.asarray(a).T, np.asarray(r).T
            done |= inside
    if not done.all():
        raise ValueError("instant outside the lunar orientation file (1549-12-31 to 2650-01-25)")
    return angles, rates


def pa_from_euler(angles_rad: np.ndarray) -> np.ndarray:
    """PA ← ICRF matrices R3(ψ)·R1(θ)·R3(φ) for (n, 3) Euler angles, shape (n, 3, 3)."""
    a = np.atleast_2d(angles_rad)
    return _r3(a[:, 2]) @ _r1(a[:, 1]) @ _r3(a[:, 0])


@cache
def me_from_pa() -> Rotation:
    """The constant ME ← PA rotation of DE440 (MOON_ME_DE440_ME421), ≈ 104″ in all."""
    a1, a2, a3 = (np.array(v * ARCSEC_RAD) for v in (67.8526, 78.6944, 0.2785))
    pa_from_me = _r1(a3) @ _r2(a2) @ _r3(a1)  # SPICE: [a3]_1 [a2]_2 [a1]_3 maps TK → RELATIVE
    return Rotation(Frame.MOON_PA, Frame.MOON_ME, pa_from_me.T)


def rotation_to_icrf(frame: Frame, t_tdb_s: np.ndarray | float) -> Rotation:
    """``frame`` → MOON_ICRF rotation at each instant (n, 3, 3); constant frames give (3, 3)."""
    frame = Frame(frame)
    if frame is Frame.MOON_ICRF:
        return Rotation(frame, Frame.MOON_ICRF, np.eye(3))
    if frame is Frame.MOON_J2000_EQ:
        return Rotation(Frame.MOON_ICRF, frame, _j2000eq_from_icrf_matrix()).inverse()
    pa_from_icrf = Rotation(
        Frame.MOON_ICRF, Frame.MOON_PA, pa_from_euler(pa_euler_angles(np.atleast_1d(t_tdb_s))[0])
    )
    if frame is Frame.MOON_PA:
        return pa_from_icrf.inverse()
    return (me_from_pa() @ pa_from_icrf).inverse()


@njit(cache=True, nogil=True)
def pa_matrix_kernel(phi: float, theta: float, psi: float, out: np.ndarray) -> None:
    """Fill ``out`` (3, 3) with PA ← ICRF = R3(ψ)·R1(θ)·R3(φ) (same convention as above)."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    out[0, 0] = cp * cf - sp * ct * sf
    out[0, 1] = cp * sf + sp * ct * cf
    out[0, 2] = sp * st
    out[1, 0] = -sp * cf - cp * ct * sf
    out[1, 1] = -sp * sf + cp * ct * cf
    out[1, 2] = cp * st
    out[2, 0] = st * sf
    out[2, 1] = -st * cf
    out[2, 2] = ct
