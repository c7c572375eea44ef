"""towcable's piecewise polynomials against scipy's PPoly (the reference)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.interpolate import PPoly

from towcable.case.piecewise import Piecewise, linear_through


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

    from towcable.case.piecewise import hermite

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

    from towcable.statics.roots import brent

    ref = brentq(f, a, b, xtol=1e-15, rtol=8.881784197001252e-16)
    assert brent(f, a, b) == pytest.approx(ref, abs=2e-15 + 1e-14 * abs(ref))


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-1e3, 1e3),
       st.floats(0.1, 100.0))
@example(223.0, 0.0, 2.220446049250313e-16, 1.0)  # no real root: a pair at +-1e-9 i
@example(1.0, 0.0, 1.1754943508222875e-38, 1.0)  # round-off pair: the double root at 0
def test_closed_form_line_and_quadratic_roots_match_numpy(a, b, c, width):
    """Lines and quadratics are solved in closed form (the reel's length, asked at each
    closed-loop sample); cubics go through np.roots.  The roots inside the piece agree
    with np.roots' to 1e-9 of the piece's scale, except near a double root, where both
    are ill-conditioned: there each one's residual is what round-off allows."""
    poly = Piecewise(np.array([[a], [b], [c]]), np.array([0.0, width]))
    ours = poly.solve(0.0)
    coef = np.array([a, b, c])
    scale = np.abs(coef) * width ** np.arange(2, -1, -1)
    if not scale.max() > 0:
        assert ours.size == 0
        return
    allowed = 1e-9 * scale.max()
    for root in ours:
        assert -1e-9 <= root <= width * (1 + 1e-12)
        assert abs(np.polyval(coef, root)) <= allowed + 1e-6 * abs(np.polyval(
            np.polyder(coef), root)) * width
    if abs(b * b - 4 * a * c) > 1e-6 * max(b * b, abs(4 * a * c), 1e-300):
        lead = np.flatnonzero(scale > 1e-14 * scale.max())[0]
        # real: the documented convention, a pair whose imaginary parts are round-off
        # (<= 1e-12 of max(1, |real part|)) is the double root; x^2 + 2.2e-16, a pair at
        # +-1e-9 i, has none
        expected = [r.real for r in np.roots(coef[lead:])
                    if abs(r.imag) <= 1e-12 * max(1.0, abs(r.real))
                    and -1e-12 * width <= r.real <= width * (1 + 1e-12)]
        np.testing.assert_allclose(ours, np.unique(np.clip(expected, 0.0, width)),
                                   atol=1e-9 * max(1.0, width))


def test_quadratic_roots_are_free_of_cancellation():
    """x^2 - 1e8 x + 1 has roots 1e-8 and 1e8: the textbook formula loses the small one
    to cancellation (relative error ~1e-1); the closed form keeps it to round-off."""
    poly = Piecewise(np.array([[1.0], [-1e8], [1.0]]), np.array([0.0, 1e9]))
    small, large = poly.solve(0.0)
    assert small == pytest.approx(1e-8, rel=1e-14)
    assert large == pytest.approx(1e8, rel=1e-14)
    # A double root (b^2 = 4ac up to round-off) is one root.
    double = Piecewise(np.array([[1.0], [-2.0 / 3.0], [1.0 / 9.0]]), np.array([0.0, 1.0]))
    np.testing.assert_allclose(double.solve(0.0), [1.0 / 3.0], rtol=1e-7)
