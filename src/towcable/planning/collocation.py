"""Direct collocation, written once: Radau points, the defects of one interval mapped
over the grid, the decision vector's layout, its bounds and its unpacking.  The plane
plans (:mod:`~towcable.planning.ocp`) and the turn plans
(:mod:`~towcable.planning.turn_plan`) transcribe their models with it.

The decision vector is ``w = (X (nx, n + 1), XC (nx, n d), U (nu, n), [T])``: the
states at the interval ends, at the collocation points, the controls (held over each
interval) and, for a minimum-time plan, the duration.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def radau_collocation(degree: int) -> tuple[FloatArray, FloatArray]:
    """Radau points' derivative matrix ``C`` (d+1 x d+1) and end weights ``D``."""
    tau = np.append(0.0, ca.collocation_points(degree, "radau"))
    c = np.zeros((degree + 1, degree + 1))
    d = np.zeros(degree + 1)
    for j in range(degree + 1):
        basis = np.poly1d([1.0])
        for r in range(degree + 1):
            if r != j:
                basis *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        d[j] = basis(1.0)
        derivative = np.polyder(basis)
        for r in range(degree + 1):
            c[j, r] = derivative(tau[r])
    return c, d


@dataclass(frozen=True)
class Transcription:
    """A model transcribed on ``n`` intervals of degree ``d`` (see the module docstring):
    the symbols, the interval step (``T / n`` or ``horizon / n``), the collocation
    ``defects`` and ``continuity`` constraints and the interval ``integrals``."""

    nx: int
    nu: int
    n: int
    degree: int
    X: Any
    XC: Any
    U: Any
    T: Any  # None for a fixed horizon
    step: Any
    defects: Any
    continuity: Any
    integrals: Any  # None without an integrand

    @property
    def w(self) -> Any:
        """The decision vector."""
        return ca.vertcat(ca.vec(self.X), ca.vec(self.XC), ca.vec(self.U),
                          *([self.T] if self.T is not None else []))

    def bounds(self, lo_x: Any, hi_x: Any, lo_u: Any, hi_u: Any,
               duration: tuple[float, float]) -> tuple[FloatArray, FloatArray]:
        """``(lbw, ubw)``: the state and control bounds on every node, and ``duration``
        [s] on a free time."""
        free = self.T is not None
        low = np.concatenate([np.tile(lo_x, self.n + 1), np.tile(lo_x, self.n * self.degree),
                              np.tile(lo_u, self.n), [duration[0]] if free else []])
        high = np.concatenate([np.tile(hi_x, self.n + 1), np.tile(hi_x, self.n * self.degree),
                               np.tile(hi_u, self.n), [duration[1]] if free else []])
        return low, high

    def unpack(self, solution: FloatArray, horizon: float
               ) -> tuple[FloatArray, FloatArray, float]:
        """``(states (nx, n + 1), controls (nu, n), duration)`` of a solution."""
        nx, n = self.nx, self.n
        states = solution[: nx * (n + 1)].reshape(n + 1, nx).T
        offset = nx * (n + 1) + nx * n * self.degree
        controls = solution[offset: offset + self.nu * n].reshape(n, self.nu).T
        total = float(solution[-1]) if self.T is not None else horizon
        return states, controls, total


def transcribe(f: Callable[[Any, Any], Any], nx: int, nu: int, n: int, degree: int,
               horizon: float, free_time: bool, inner: Any = ca.MX, outer: Any = ca.MX,
               integrand: Callable[[Any], Any] | None = None, threads: int = 1
               ) -> Transcription:
    """Transcribe ``x' = f(x, u)`` by Radau collocation (see the module docstring).

    One interval is built in ``inner`` symbols and mapped over the grid in ``outer`` ones
    (``threads`` > 1 evaluates the map on threads); ``integrand(x)`` adds each interval's
    right-point quadrature of it on the collocation points (``integrals``)."""
    c_mat, d_vec = radau_collocation(degree)
    x0, xc = inner.sym("x0", nx), inner.sym("xc", nx, degree)
    u, h = inner.sym("u", nu), inner.sym("h")
    weights = np.diff(np.append(0.0, ca.collocation_points(degree, "radau")))
    defects = []
    quadrature: Any = 0.0
    for j in range(1, degree + 1):
        slope = c_mat[0, j] * x0
        for r in range(degree):
            slope = slope + c_mat[r + 1, j] * xc[:, r]
        defects.append(h * f(xc[:, j - 1], u) - slope)
        if integrand is not None:
            quadrature = quadrature + weights[j - 1] * h * integrand(xc[:, j - 1])
    x_end = d_vec[0] * x0
    for r in range(degree):
        x_end = x_end + d_vec[r + 1] * xc[:, r]
    outputs = [ca.vertcat(*defects), x_end] + ([quadrature] if integrand is not None else [])
    interval = ca.Function("interval", [x0, xc, u, h], outputs)
    grid = interval.map(n, "thread", threads) if threads > 1 else interval.map(n, "serial")
    X, XC, U = outer.sym("X", nx, n + 1), outer.sym("XC", nx, n * degree), outer.sym("U", nu, n)
    T = outer.sym("T") if free_time else None
    step = (T if T is not None else horizon) / n
    mapped = grid(X[:, :n], XC, U, ca.repmat(step, 1, n))
    return Transcription(nx, nu, n, degree, X, XC, U, T, step, mapped[0],
                         X[:, 1:] - mapped[1], mapped[2] if integrand is not None else None)
