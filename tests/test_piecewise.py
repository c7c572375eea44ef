"""towcable's piecewise polynomials against scipy's PPoly (the reference)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PPoly

from towcable.piecewise import Piecewise, linear_through


@pytest.fixture
def pair():
    rng = np.random.default_rng(3)
    x = np.cumsum(np.concatenate([[0.0], rng.uniform(0.5, 3.0, 7)]))
    c = rng.normal(size=(4, 7))
    return Piecewise(c, x), PPoly(c, x)


def test_values_derivatives_and_antiderivative(pair):
    ours, ref = pair
    t = np.linspace(-1.0, ours.x[-1] + 1.0, 997)
    for nu in range(4):
        np.testing.assert_allclose(ours(t, nu), ref(t, nu), rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(ours.antiderivative()(t), ref.antiderivative()(t),
                               rtol=1e-12, atol=1e-9)
    assert float(ours(ours.x[2])) == pytest.approx(float(ref(ref.x[2])), rel=1e-14)


def test_roots_match_scipy(pair):
    ours, ref = pair
    for level in (-0.5, 0.0, 0.7):
        expected = ref.solve(level, discontinuity=False, extrapolate=False)
        expected = np.unique(expected[np.isfinite(expected)])
        np.testing.assert_allclose(ours.solve(level), expected, atol=1e-9)


def test_linear_interpolant_and_shift():
    t = np.array([0.0, 1.0, 3.0])
    v = np.array([2.0, 0.0, 4.0])
    p = linear_through(t, v)
    grid = np.linspace(0, 3, 31)
    np.testing.assert_allclose(p(grid), np.interp(grid, t, v), atol=1e-14)
    np.testing.assert_allclose(p.shifted(1.5)(grid), np.interp(grid, t, v) + 1.5, atol=1e-14)
    np.testing.assert_allclose(p.roots(), [1.0])


def test_hermite_matches_scipy():
    from scipy.interpolate import CubicHermiteSpline

    from towcable.piecewise import hermite

    t = np.array([0.0, 0.5, 2.0, 2.2, 4.0])
    y = np.sin(t)
    d = np.cos(t)
    grid = np.linspace(0, 4, 401)
    ref = CubicHermiteSpline(t, y, d)
    for nu in range(3):
        np.testing.assert_allclose(hermite(t, y, d)(grid, nu), ref(grid, nu), atol=1e-12)


@pytest.mark.parametrize("f, a, b", [
    (lambda x: x**3 - 2 * x - 5, 2.0, 3.0),
    (lambda x: np.cos(x) - x, 0.0, 1.0),
    (lambda x: np.exp(x) - 1e-3, -10.0, 5.0),
    (lambda x: np.tanh(5 * (x - 0.3)), -1.0, 1.0),
])
def test_brent_matches_scipy(f, a, b):
    from scipy.optimize import brentq

    from towcable.roots import brent

    ref = brentq(f, a, b, xtol=1e-15, rtol=8.881784197001252e-16)
    assert brent(f, a, b) == pytest.approx(ref, abs=2e-15 + 1e-14 * abs(ref))
