"""Exact piecewise polynomials in time, the subset of :class:`scipy.interpolate.PPoly` the
maneuvers need: evaluation and derivatives, antiderivatives, and roots.

Layout as in scipy: breakpoints ``x`` (``m + 1``, increasing) and coefficients ``c``
(``k x m``, highest power first) of each piece in ``t - x[i]``; a point on a breakpoint
belongs to the piece on its right, and evaluation outside ``[x[0], x[-1]]`` extends the
end pieces.  The compiled kernels take ``x`` and ``c`` as they are.  Kept here rather than
imported so that the command line's core path does not load ``scipy.interpolate``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Piecewise:
    """A piecewise polynomial ``sum_j c[j, i] (t - x[i])^(k-1-j)`` on ``[x[i], x[i+1])``."""

    c: FloatArray
    x: FloatArray

    @classmethod
    def unchecked(cls, c: FloatArray, x: FloatArray) -> Piecewise:
        """From arrays already in layout (float, C-contiguous, ``c`` 2-D, ``x`` increasing,
        one more than the pieces), without :meth:`__post_init__`'s checks: for the
        polynomials this module and the closed loop build at every sample."""
        poly = object.__new__(cls)
        object.__setattr__(poly, "c", c)
        object.__setattr__(poly, "x", x)
        return poly

    def __post_init__(self) -> None:
        c = np.atleast_2d(np.asarray(self.c, dtype=float))
        x = np.asarray(self.x, dtype=float)
        if x.ndim != 1 or x.size != c.shape[1] + 1 or np.any(np.diff(x) < 0):
            raise InputError("need increasing breakpoints, one more than the pieces")
        object.__setattr__(self, "c", np.ascontiguousarray(c))
        object.__setattr__(self, "x", np.ascontiguousarray(x))

    def __call__(self, t: Any, nu: int = 0) -> Any:
        """Value, or ``nu``-th derivative, at ``t`` (scalar or array)."""
        poly = self.derivative(nu) if nu else self
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(poly.x, t, side="right") - 1, 0, poly.c.shape[1] - 1)
        s = t - poly.x[i]
        out = np.zeros_like(s)
        for row in poly.c:
            out = out * s + row[i]
        return out

    def derivative(self, nu: int = 1) -> Piecewise:
        """The ``nu``-th derivative as a piecewise polynomial."""
        c = self.c
        for _ in range(nu):
            k = c.shape[0]
            if k == 1:
                return Piecewise.unchecked(np.zeros_like(c), self.x)
            powers = np.arange(k - 1, 0, -1, dtype=float)[:, None]
            c = c[:-1] * powers
        return Piecewise.unchecked(c, self.x)

    def antiderivative(self) -> Piecewise:
        """The integral from ``x[0]``: continuous, zero at ``x[0]``."""
        k, m = self.c.shape
        powers = np.arange(k, 0, -1, dtype=float)[:, None]
        c = np.vstack([self.c / powers, np.zeros((1, m))])
        widths = np.diff(self.x)
        for i in range(1, m):
            # value of piece i-1 at its right end
            c[-1, i] = np.polyval(c[:, i - 1], widths[i - 1])
        return Piecewise(c, self.x)

    def shifted(self, constant: float) -> Piecewise:
        """This polynomial plus a constant."""
        c = self.c.copy()
        c[-1] += constant
        return Piecewise(c, self.x)

    def solve(self, y: float = 0.0, extrapolate: bool = False) -> FloatArray:
        """All real ``t`` in ``[x[0], x[-1]]`` with ``p(t) = y`` (isolated roots only).

        ``extrapolate`` is accepted for scipy's signature; roots are never sought outside.
        """
        found: list[float] = []
        k = self.c.shape[0]
        columns = self.c.T.tolist()  # Python floats: the pieces are a few coefficients
        x = self.x.tolist()
        for i, coef in enumerate(columns):
            coef[-1] -= y
            width = x[i + 1] - x[i]
            # Each term's size over the piece; leading terms far below round-off of the
            # others are zero for root finding (and would overflow np.roots).
            span = max(width, 1e-300)
            size = [abs(v) * span ** (k - 1 - j) for j, v in enumerate(coef)]
            largest = max(size)
            if not largest > 0:
                continue  # identically y
            first = 0
            while size[first] <= 1e-14 * largest:
                first += 1
            if first == k - 1:
                continue  # a nonzero constant: no isolated root
            for s in _real_roots(coef[first:]):
                if -1e-12 * max(1.0, width) <= s <= width * (1 + 1e-12):
                    found.append(x[i] + min(max(s, 0.0), width))
        if len(found) < 2:
            return np.asarray(found, dtype=float)
        return np.unique(np.asarray(found, dtype=float))

    def roots(self, extrapolate: bool = False) -> FloatArray:
        """The times where the function equals ``level``."""
        return self.solve(0.0)


def _real_roots(coef: list[float]) -> list[float]:
    """Real roots of ``coef`` (highest power first, leading term nonzero).

    Lines and quadratics (every length under a constant reel acceleration, asked at each
    closed-loop sample) in closed form, the quadratic in the cancellation-free form
    ``q = -(b + sign(b) sqrt(b^2 - 4ac)) / 2``, roots ``q / a`` and ``c / q``; a pair whose
    imaginary parts are round-off (``<= 1e-12`` of the real part) counts as the double
    root, as for higher degrees through ``np.roots``.
    """
    if len(coef) == 2:
        return [-coef[1] / coef[0]]
    if len(coef) == 3:
        a, b, c = coef
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            centre = -b / (2.0 * a)
            if math.sqrt(-disc) / (2.0 * abs(a)) <= 1e-12 * max(1.0, abs(centre)):
                return [centre]
            return []
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        if q == 0.0:  # b = 0 and c = 0: the double root at 0
            return [0.0]
        return [q / a, c / q]
    return [r.real for r in np.roots(coef) if abs(r.imag) <= 1e-12 * max(1.0, abs(r.real))]


def constant(value: float, start: float, end: float) -> Piecewise:
    """``value`` on ``[start, end]``."""
    if not end >= start:
        raise InputError("need increasing breakpoints, one more than the pieces")
    # Without __post_init__'s checks: this runs once per simple-model run.
    return Piecewise.unchecked(np.array([[float(value)]]), np.array([float(start), float(end)]))


def linear_through(t: FloatArray, values: FloatArray) -> Piecewise:
    """The piecewise-linear interpolant of samples (as ``np.interp`` inside)."""
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    slope = np.diff(values) / np.diff(t)
    return Piecewise(np.vstack([slope, values[:-1]]), t)


def hermite(t: FloatArray, values: FloatArray, slopes: FloatArray) -> Piecewise:
    """The C1 piecewise cubic through samples with given slopes (as scipy's
    ``CubicHermiteSpline``)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(values, dtype=float)
    d = np.asarray(slopes, dtype=float)
    h = np.diff(t)
    dy = np.diff(y)
    c3 = (d[:-1] + d[1:] - 2 * dy / h) / h**2
    c2 = (3 * dy / h - 2 * d[:-1] - d[1:]) / h
    return Piecewise(np.vstack([c3, c2, d[:-1], y[:-1]]), t)


def concatenate(pieces: list[Piecewise]) -> Piecewise:
    """Consecutive piecewise polynomials (each starting where the last ends) as one."""
    width = max(p.c.shape[0] for p in pieces)
    cs = [np.vstack([np.zeros((width - p.c.shape[0], p.c.shape[1])), p.c]) for p in pieces]
    xs = [p.x[:-1] for p in pieces] + [pieces[-1].x[-1:]]
    return Piecewise(np.hstack(cs), np.concatenate(xs))
