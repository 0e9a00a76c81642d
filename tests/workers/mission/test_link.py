import numpy as np
import pytest
from scipy.integrate import dblquad

from workers.mission.link import LinkParameters, beam_radius_m, capture_fraction, harvested_power_w

EFF_TOL = 1e-4  # 0.01 percentage point
LINK = LinkParameters()


def test_tracking_power_against_brief_sanity_figure():
    p = harvested_power_w(np.array([100e3]), np.array([0.0]), LINK, "tracking")[0]
    assert beam_radius_m(100e3, LINK.waist_m, LINK.wavelength_m) == pytest.approx(0.367, abs=1e-3)
    assert p / LINK.transmit_power_w == pytest.approx(0.3514, abs=EFF_TOL)


def test_capture_fraction_against_numerical_2d_integral():
    w, a = 1.3, 1.0
    numeric, _ = dblquad(
        lambda r, t: 2 / (np.pi * w**2) * np.exp(-2 * r**2 / w**2) * r,
        0,
        2 * np.pi,
        0,
        a,
        epsabs=1e-12,
    )
    assert capture_fraction(np.array([w]), a, np.array([0.0]), "tracking")[0] == pytest.approx(
        numeric, rel=1e-9
    )


def test_projected_equals_cosine_at_normal_incidence_and_differs_at_60_deg():
    w = np.array([1.5, 1.5])
    psi = np.array([0.0, np.radians(60.0)])
    cos = capture_fraction(w, 1.0, psi, "cosine")
    proj = capture_fraction(w, 1.0, psi, "projected")
    assert proj[0] == pytest.approx(cos[0], rel=1e-12)
    assert abs(proj[1] - cos[1]) > 0.01


def test_projected_against_numerical_integral_over_tilted_disc():
    w, a, psi = 1.2, 1.0, np.radians(50.0)
    b = a * np.cos(psi)
    numeric, _ = dblquad(
        lambda y, x: 2 / (np.pi * w**2) * np.exp(-2 * (x * x + y * y) / w**2),
        -a,
        a,
        lambda x: -b * np.sqrt(1 - (x / a) ** 2),
        lambda x: b * np.sqrt(1 - (x / a) ** 2),
        epsabs=1e-12,
    )
    assert capture_fraction(np.array([w]), a, np.array([psi]), "projected")[0] == pytest.approx(
        numeric, rel=1e-8
    )


def test_jitter_loss_vanishes_as_sigma_goes_to_zero():
    z = np.array([300e3])
    base = harvested_power_w(z, np.zeros(1), LINK, "tracking")[0]
    losses = [
        base
        - harvested_power_w(z, np.zeros(1), LinkParameters(pointing_jitter_rad=s), "tracking")[0]
        for s in (1e-6, 1e-7, 1e-8)
    ]
    assert losses[0] > losses[1] > losses[2] >= 0
    assert losses[2] < 0.02 * losses[1]  # the loss falls as σ²


def test_edge_on_and_behind_panels_receive_nothing_and_stay_finite():
    psi = np.radians([90.0, 95.0, 180.0])
    w = np.full(3, 0.5)
    for model in ("cosine", "projected"):
        got = capture_fraction(w, 1.0, psi, model)
        assert np.all(np.isfinite(got)) and np.all(np.abs(got) < 1e-15), model
