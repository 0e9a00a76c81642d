import numpy as np
import pytest

from workers.astro.bodies import moon_to_earth_km
from workers.astro.frames import Frame, Rotation, me_from_pa, rotation_to_icrf

M_KM = 1e-3
ET_2022_SEP_30 = 717768000.0  # TDB s past J2000


def test_pa_and_me_against_naif_kernel_example():
    # moon_de440_220930.tf, "Program output": Earth from Moon at 2022 SEP 30 TDB.
    earth, _ = moon_to_earth_km(np.array([ET_2022_SEP_30]))
    pa = rotation_to_icrf(Frame.MOON_PA, ET_2022_SEP_30).inverse().apply(earth)[0]
    me = rotation_to_icrf(Frame.MOON_ME, ET_2022_SEP_30).inverse().apply(earth)[0]
    assert np.allclose(pa, [373997.028, -23558.987, 10284.057], atol=5 * M_KM)
    assert np.allclose(me, [374008.654, -23435.970, 10141.334], atol=5 * M_KM)


def test_pa_me_angle_is_about_0_03_deg():
    angle = np.degrees(np.arccos((np.trace(me_from_pa().matrix) - 1) / 2))
    assert angle == pytest.approx(0.0289, abs=0.001)


def test_moon_j2000_eq_pole_matches_iau():
    # The MOON_J2000_EQ z axis is the IAU 2009 pole at J2000 (α 266.86°, δ 65.64° with the
    # periodic terms); it must lie within 0.02° of DE440's mean-Earth pole at J2000.
    z_eq = rotation_to_icrf(Frame.MOON_J2000_EQ, 0.0).apply(np.array([0.0, 0.0, 1.0]))
    z_me = rotation_to_icrf(Frame.MOON_ME, 0.0).apply(np.array([[0.0, 0.0, 1.0]]))[0]
    assert np.degrees(np.arccos(np.dot(z_eq, z_me))) < 0.02
    assert np.degrees(np.arctan2(z_eq[1], z_eq[0])) % 360 == pytest.approx(266.86, abs=0.02)


@pytest.mark.parametrize("frame", list(Frame))
def test_round_trip_to_1e_12(frame):
    t = np.array([0.0, 7.9e8])
    rot = rotation_to_icrf(frame, t)
    v = np.random.default_rng(0).normal(size=(2, 3))
    if rot.matrix.ndim == 2:
        v = v[0]
    assert np.allclose(rot.inverse().apply(rot.apply(v)), v, atol=1e-12)


def test_rotation_chaining_checks_frames():
    a = Rotation(Frame.MOON_ICRF, Frame.MOON_PA, np.eye(3))
    with pytest.raises(ValueError, match="cannot chain"):
        _ = a @ a
