"""Exact piecewise polynomials in time, the subset of :class:`scipy.interpolate.PPoly` the
maneuvers need: evaluation and derivatives, antiderivatives, and roots.

Layout as in scipy: breakpoints ``x`` (``m + 1``, increasing) and coefficients ``c``
(``k x m``, highest power first) of each piece in ``t - x[i]``; a point on a breakpoint
belongs to the piece on its right, and evaluation outside ``[x[0], x[-1]]`` extends the
end pieces.  The compiled kernels take ``x`` and ``c`` as they are.  Kept here rather than
imported so that the command line's core path does not load ``scipy.interpolate``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Piecewise:
    """A piecewise polynomial ``sum_j c[j, i] (t - x[i])^(k-1-j)`` on ``[x[i], x[i+1])``."""

    c: FloatArray
    x: FloatArray

    def __post_init__(self) -> None:
        c = np.atleast_2d(np.asarray(self.c, dtype=float))
        x = np.asarray(self.x, dtype=float)
        if x.ndim != 1 or x.size != c.shape[1] + 1 or np.any(np.diff(x) < 0):
            raise ValueError("need increasing breakpoints, one more than the pieces")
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
        c = self.c
        for _ in range(nu):
            k = c.shape[0]
            if k == 1:
                return Piecewise(np.zeros_like(c), self.x)
            powers = np.arange(k - 1, 0, -1, dtype=float)[:, None]
            c = c[:-1] * powers
        return Piecewise(c, self.x)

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
        for i in range(self.c.shape[1]):
            coef = self.c[:, i].copy()
            coef[-1] -= y
            width = self.x[i + 1] - self.x[i]
            # Each term's size over the piece; leading terms far below round-off of the
            # others are zero for root finding (and would overflow np.roots).
            powers = np.arange(coef.size - 1, -1, -1)
            size = np.abs(coef) * max(width, 1e-300) ** powers
            if not size.max() > 0:
                continue  # identically y
            nonzero = np.flatnonzero(size > 1e-14 * size.max())
            if nonzero.size == 0 or nonzero[0] == coef.size - 1:
                continue  # identically y, or a nonzero constant: no isolated root
            for r in np.roots(coef[nonzero[0]:]):
                if abs(r.imag) <= 1e-12 * max(1.0, abs(r.real)):
                    s = r.real
                    if -1e-12 * max(1.0, width) <= s <= width * (1 + 1e-12):
                        found.append(self.x[i] + min(max(s, 0.0), width))
        return np.unique(np.asarray(found, dtype=float))

    def roots(self, extrapolate: bool = False) -> FloatArray:
        return self.solve(0.0)


def constant(value: float, start: float, end: float) -> Piecewise:
    """``value`` on ``[start, end]``."""
    if not end >= start:
        raise ValueError("need increasing breakpoints, one more than the pieces")
    # Built without __post_init__'s checks: this runs once per simple-model run.
    poly = object.__new__(Piecewise)
    object.__setattr__(poly, "c", np.array([[float(value)]]))
    object.__setattr__(poly, "x", np.array([float(start), float(end)]))
    return poly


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
