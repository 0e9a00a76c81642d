"""The multistep coefficients against their textbook values and their defining property:
each formula integrates polynomials of degree < k exactly."""

from fractions import Fraction

import numpy as np
import pytest

from workers.astro.multistep_coefficients import adams_coefficients, stormer_cowell_coefficients


def test_low_orders_are_the_textbook_formulas():
    ab, am = adams_coefficients(2)
    np.testing.assert_array_equal(ab, [1.5, -0.5])  # two-step Adams–Bashforth
    np.testing.assert_array_equal(am, [0.5, 0.5])  # trapezoidal rule
    stormer, cowell, _ = stormer_cowell_coefficients(3)
    np.testing.assert_allclose(stormer, [13 / 12, -2 / 12, 1 / 12], rtol=1e-15)
    np.testing.assert_allclose(cowell, [1 / 12, 10 / 12, 1 / 12], rtol=1e-15)  # Numerov
    # ṙₙ = (rₙ − rₙ₋₁)/h + h(aₙ/3 + aₙ₋₁/6): the velocity of a linear acceleration
    np.testing.assert_allclose(stormer_cowell_coefficients(2)[2], [1 / 3, 1 / 6], rtol=1e-15)


def _tent(p: int) -> Fraction:
    """∫₋₁¹ (1 − |s|) sᵖ ds."""
    return Fraction(2, (p + 1) * (p + 2)) if p % 2 == 0 else Fraction(0)


@pytest.mark.parametrize("k", [4, 8, 12])
def test_each_formula_is_exact_for_polynomials_below_degree_k(k):
    stormer, cowell, gamma = stormer_cowell_coefficients(k)
    back = np.array([-j for j in range(k)], dtype=float)
    ahead = back + 1.0
    ab, am = adams_coefficients(k)

    def check(weights: np.ndarray, nodes: np.ndarray, p: int, exact: float) -> None:
        scale = np.abs(weights) @ np.abs(nodes) ** p  # the size of the round-off
        assert weights @ nodes**p == pytest.approx(exact, abs=1e-14 * scale)

    for p in range(k):
        # second difference of r with r̈ = sᵖ, and the velocity term ∫₋₁⁰ (1 + s) sᵖ ds
        check(stormer, back, p, float(_tent(p)))
        check(cowell, ahead, p, float(_tent(p)))
        check(gamma, back, p, (-1) ** p * (1.0 / (p + 1) - 1.0 / (p + 2)))
        check(ab, back, p, 1.0 / (p + 1))
        check(am, ahead, p, 1.0 / (p + 1))
