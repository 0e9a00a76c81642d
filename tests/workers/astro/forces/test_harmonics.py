import numpy as np
import pytest

from tests.workers.astro import reference_gravity as ref
from workers.astro.forces.harmonics import (
    HarmonicsModel,
    acceleration_km_s2,
    harmonics_kernel,
)
from workers.astro.gravity_field import GravityField, load_field

REL = 1e-8


def _random_points(n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=1)[:, None] * rng.uniform(1760.0, 2500.0, (n, 1))


def test_field_header_values_against_pds_label():
    field = load_field("GRGM1200A", 100)
    assert field.gm_km3_s2 == pytest.approx(4902.8001224453001, rel=1e-15)
    assert field.ref_radius_km == 1738.0
    assert field.c_nm[2, 0] == pytest.approx(-9.0884339347424299e-05, rel=1e-14)


def test_harmonics_against_reference_sum():
    field = load_field("GRGM1200A", 100)
    model = HarmonicsModel.from_field(field)
    for r in _random_points(4):
        a = acceleration_km_s2(model, r)[0]
        b = ref.acceleration(r, field.gm_km3_s2, field.ref_radius_km, field.c_nm, field.s_nm)
        assert np.linalg.norm(a - b) / np.linalg.norm(b) < 1e-12


def test_harmonics_against_numerical_gradient_of_potential():
    field = load_field("GRGM1200A", 100)
    model = HarmonicsModel.from_field(field)
    h_km = 1e-3
    for r in _random_points(3, seed=11):
        a = acceleration_km_s2(model, r)[0]
        grad = np.array(
            [
                (
                    ref.potential(
                        r + h_km * e, field.gm_km3_s2, field.ref_radius_km, field.c_nm, field.s_nm
                    )
                    - ref.potential(
                        r - h_km * e, field.gm_km3_s2, field.ref_radius_km, field.c_nm, field.s_nm
                    )
                )
                / (2 * h_km)
                for e in np.eye(3)
            ]
        )
        assert np.linalg.norm(a - grad) / np.linalg.norm(a) < REL


def test_degree_2_against_closed_j2_c22_formula():
    full = load_field("GRGM1200A", 2)
    c = np.zeros((3, 3))
    s = np.zeros((3, 3))
    c[0, 0], c[2, 0], c[2, 2], s[2, 2] = 1.0, full.c_nm[2, 0], full.c_nm[2, 2], full.s_nm[2, 2]
    field = GravityField("test", full.gm_km3_s2, full.ref_radius_km, c, s, 2)
    model = HarmonicsModel.from_field(field)
    mu, R = field.gm_km3_s2, field.ref_radius_km
    j2 = -c[2, 0] * np.sqrt(5.0)
    c22, s22 = c[2, 2] * np.sqrt(5.0 / 12.0), s[2, 2] * np.sqrt(5.0 / 12.0)
    for x, y, z in _random_points(5):
        r2 = x * x + y * y + z * z
        r = np.sqrt(r2)
        k = -1.5 * j2 * mu * R**2 / r**5
        a_j2 = k * np.array(
            [x * (1 - 5 * z * z / r2), y * (1 - 5 * z * z / r2), z * (3 - 5 * z * z / r2)]
        )
        q = c22 * (x * x - y * y) + 2 * s22 * x * y
        a_22 = (
            3
            * mu
            * R**2
            * (
                np.array([2 * c22 * x + 2 * s22 * y, -2 * c22 * y + 2 * s22 * x, 0.0]) / r**5
                - 5 * q * np.array([x, y, z]) / r**7
            )
        )
        a_pm = -mu * np.array([x, y, z]) / r**3
        got = acceleration_km_s2(model, np.array([x, y, z]))[0]
        expected = a_j2 + a_22
        assert np.linalg.norm(got - a_pm - expected) < 1e-10 * np.linalg.norm(expected)


def test_a_satellite_acceleration_does_not_depend_on_its_batch():
    field = load_field("GRGM1200A", 60)
    model = HarmonicsModel.from_field(field)
    r = np.ascontiguousarray(_random_points(9))
    together = acceleration_km_s2(model, r)
    alone = np.array([acceleration_km_s2(model, p)[0] for p in r])
    assert np.array_equal(together, alone)  # bit for bit


def test_truncated_degree_equals_the_field_cut_at_that_degree():
    full = HarmonicsModel.from_field(load_field("GRGM1200A", 60))
    cut = HarmonicsModel.from_field(load_field("GRGM1200A", 4))
    r = np.ascontiguousarray(_random_points(5))
    out = np.empty_like(r)
    harmonics_kernel(r, full.gm_km3_s2, full.ref_radius_km, 4, full.rec, full.col, out)
    np.testing.assert_allclose(out, acceleration_km_s2(cut, r), rtol=1e-14, atol=0.0)


def test_degree_above_the_supported_bound_is_refused():
    with pytest.raises(ValueError, match="degree must be within"):
        load_field("GRGM1200A", 201)
    with pytest.raises(ValueError, match="unknown gravity field"):
        load_field("LP165P", 10)
