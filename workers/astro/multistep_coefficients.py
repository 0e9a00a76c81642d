"""Coefficients of the fixed-step multistep formulas, as exact rationals.

Every coefficient is a weighted integral of a Lagrange basis polynomial ℓⱼ on integer nodes
(the step h = 1, the current epoch at s = 0):

* Adams–Bashforth (k points, nodes 0, −1, …, −(k−1)) and Adams–Moulton (nodes 1, 0, …,
  −(k−2)): βⱼ = ∫₀¹ ℓⱼ(s) ds, for y(tₙ₊₁) − y(tₙ) = h ∫₀¹ f(tₙ + sh) ds.
* Störmer (nodes 0, −1, …) and Cowell (nodes 1, 0, …): σⱼ = ∫₋₁¹ (1 − |s|) ℓⱼ(s) ds, for the
  second difference r(tₙ₊₁) − 2r(tₙ) + r(tₙ₋₁) = h² ∫₋₁¹ (1 − |s|) r̈(tₙ + sh) ds.
* Velocity from the last difference (nodes 0, −1, …): γⱼ = ∫₋₁⁰ (1 + s) ℓⱼ(s) ds, for
  ṙ(tₙ) = (r(tₙ) − r(tₙ₋₁))/h + h ∫₋₁⁰ (1 + s) r̈(tₙ + sh) ds.

(Hairer, Nørsett & Wanner, *Solving ODEs I*, §III.1 and §III.10.)
"""

from __future__ import annotations

from fractions import Fraction
from functools import cache

import numpy as np

__all__ = ["adams_coefficients", "stormer_cowell_coefficients"]


def _basis(nodes: list[int], j: int) -> list[Fraction]:
    """ℓⱼ on integer ``nodes`` as polynomial coefficients in s, lowest power first."""
    coeffs = [Fraction(1)]
    denom = Fraction(1)
    for i, node in enumerate(nodes):
        if i == j:
            continue
        coeffs = [Fraction(0), *coeffs]  # multiply by s …
        for p in range(len(coeffs) - 1):
            coeffs[p] -= node * coeffs[p + 1]  # … then subtract node·(the old polynomial)
        denom *= nodes[j] - node
    return [c / denom for c in coeffs]


def _integral(poly: list[Fraction], weight: tuple[int, int], lo: int, hi: int) -> Fraction:
    """∫ from ``lo`` to ``hi`` of (w₀ + w₁ s)·poly(s) ds."""
    w0, w1 = weight
    prod = [w0 * c for c in poly] + [Fraction(0)]
    for p, c in enumerate(poly):
        prod[p + 1] += w1 * c
    return sum(
        (
            c * (Fraction(hi) ** (p + 1) - Fraction(lo) ** (p + 1)) / (p + 1)
            for p, c in enumerate(prod)
        ),
        Fraction(0),
    )


def _weights(nodes: list[int], pieces: list[tuple[tuple[int, int], int, int]]) -> np.ndarray:
    """Σ over ``pieces`` (weight, lo, hi) of the weighted integrals of each ℓⱼ; read-only,
    since the results are cached."""
    out = np.array(
        [
            float(sum(_integral(_basis(nodes, j), w, lo, hi) for w, lo, hi in pieces))
            for j in range(len(nodes))
        ]
    )
    out.flags.writeable = False
    return out


@cache
def adams_coefficients(k: int) -> tuple[np.ndarray, np.ndarray]:
    """(βᴬᴮ, βᴬᴹ) for k points: AB nodes s = 0, −1, …, −(k−1); AM nodes s = 1, 0, …, −(k−2)."""
    flat = [((1, 0), 0, 1)]
    return _weights([-j for j in range(k)], flat), _weights([1 - j for j in range(k)], flat)


@cache
def stormer_cowell_coefficients(k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(σ Störmer, σ* Cowell, γ velocity) for k points, on the nodes of the module docstring."""
    tent = [((1, 1), -1, 0), ((1, -1), 0, 1)]  # 1 − |s| on [−1, 0] and [0, 1]
    back = [-j for j in range(k)]
    return (
        _weights(back, tent),
        _weights([1 - j for j in range(k)], tent),
        _weights(back, [((1, 1), -1, 0)]),
    )
