"""Pseudo-arclength continuation: one predictor-corrector for every solution curve.

The equations ``G(x, p) = 0`` are any object with ``residual(x, p)`` and a banded
``jacobian(x, p, g0)`` (:class:`Equations`): the cable's orbit in ``mu = L / R``
(:mod:`towcable.statics.orbit`), and the branch diagrams' families in turn radius, speed
or cable length (:mod:`towcable.analysis.branches`).  A point of the curve is
``z = (x, p)``; :func:`arclength_steps` walks the curve with the bordered corrector
(:func:`corrector`), halving a step that fails and growing or shrinking the next by the
corrector's iteration count; :func:`solve_at` lands exactly on a value of ``p``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import OperatingPointError

FloatArray = NDArray[np.float64]

#: Newton stops when the largest scaled residual is below this.
RESIDUAL_TOL = 1e-13


class Equations(Protocol):
    """What the continuation needs: ``G(x, p)`` and its banded Jacobian in ``x``."""

    def residual(self, x: FloatArray, mu: float) -> FloatArray:
        """``G(x, p)``."""
        ...

    def jacobian(self, x: FloatArray, mu: float, g0: FloatArray) -> FloatArray:
        """``dG/dx`` at ``(x, p)`` in banded layout (``g0`` is ``G(x, p)``)."""
        ...


class ContinuationStalled(OperatingPointError):
    """The step fell below its floor: the curve could not be followed past ``parameter``."""

    def __init__(self, parameter: float) -> None:
        super().__init__(f"the continuation stalled at p = {parameter:.4g}")
        self.parameter = parameter


@dataclass(frozen=True)
class Step:
    """One accepted step: from ``base`` (with its tangent) to ``point`` (with its)."""

    base: FloatArray
    base_tangent: FloatArray
    point: FloatArray
    tangent: FloatArray


def step_factor(iterations: int) -> float:
    """The next step over this one, by the corrector's iterations (the shared rule)."""
    return 1.6 if iterations <= 3 else 1.0 if iterations <= 6 else 0.6


def arclength_steps(problem: Equations, z: FloatArray, tangent: FloatArray, ds: float,
                    ds_max: float, ds_min: float, max_steps: int) -> Iterator[Step]:
    """Walk the curve from ``z`` along ``tangent``; each accepted step is yielded.

    Raises
    ------
    ContinuationStalled
        When a step halved below ``ds_min`` still fails.
    """
    for _ in range(max_steps):
        trial, ok, iterations = corrector(problem, z + ds * tangent, tangent, z, ds)
        if not ok:
            ds *= 0.5
            if ds < ds_min:
                raise ContinuationStalled(float(z[-1]))
            continue
        following = tangent_at(problem, trial[:-1], float(trial[-1]), tangent)
        yield Step(z, tangent, trial, following)
        z, tangent = trial, following
        ds = min(ds * step_factor(iterations), ds_max)


def solve_band(band: FloatArray, rhs: FloatArray) -> FloatArray:
    """Solve with a (5, 5)-banded Jacobian in :func:`scipy.linalg.solve_banded` layout."""
    from scipy.linalg import solve_banded

    return solve_banded((5, 5), band, rhs)


def newton(problem: Equations, x: FloatArray, mu: float, iterations: int = 30
           ) -> tuple[FloatArray, float]:
    """Newton at fixed ``mu``: ``(best x, its largest scaled residual)``.

    Full steps: on a stiff cable a good step can raise the residual for an iterate or two
    (a sideways move stretches the elements to second order), so no line search on the
    residual; the best iterate is kept, and Newton stops when it is at round-off or no
    longer improving for three iterations.
    """
    g = problem.residual(x, mu)
    best, best_norm = x, float(np.max(np.abs(g)))
    stale = 0
    for _ in range(iterations):
        if best_norm <= RESIDUAL_TOL or stale >= 3:
            break
        try:
            step = solve_band(problem.jacobian(x, mu, g), -g)
        except (np.linalg.LinAlgError, ValueError):
            break
        x = x + step
        g = problem.residual(x, mu)
        norm = float(np.max(np.abs(g)))
        if not math.isfinite(norm):
            break
        if norm < best_norm:
            best, best_norm, stale = x, norm, 0
        else:
            stale += 1
    return best, best_norm


def tangent_at(problem: Equations, x: FloatArray, mu: float, previous: FloatArray | None
             ) -> FloatArray:
    """Unit tangent of the solution curve at ``(x, mu)``, oriented like ``previous``."""
    g = problem.residual(x, mu)
    band = problem.jacobian(x, mu, g)
    dmu = 1e-7
    g_mu = (problem.residual(x, mu + dmu) - g) / dmu
    dx = solve_band(band, -g_mu)
    t = np.append(dx, 1.0)
    t /= np.linalg.norm(t)
    if previous is not None and float(np.dot(t, previous)) < 0:
        t = -t
    return t


def corrector(problem: Equations, z: FloatArray, tangent: FloatArray, base: FloatArray,
               ds: float, iterations: int = 12) -> tuple[FloatArray, bool, int]:
    """Newton on ``G = 0`` with the arclength condition, by bordering."""
    for it in range(iterations):
        x, mu = z[:-1], float(z[-1])
        g = problem.residual(x, mu)
        arc = float(np.dot(tangent, z - base)) - ds
        if not np.all(np.isfinite(g)):
            return z, False, it
        if float(np.max(np.abs(g))) <= 1e-9 and abs(arc) <= 1e-9:
            return z, True, it
        band = problem.jacobian(x, mu, g)
        dmu = 1e-7
        g_mu = (problem.residual(x, mu + dmu) - g) / dmu
        a = solve_band(band, -g)
        b = solve_band(band, -g_mu)
        denominator = float(tangent[-1] + np.dot(tangent[:-1], b))
        if denominator == 0.0 or not math.isfinite(denominator):
            return z, False, it
        delta_mu = (-arc - float(np.dot(tangent[:-1], a))) / denominator
        z = z + np.append(a + delta_mu * b, delta_mu)
    return z, False, iterations


def solve_at(problem: Equations, z: FloatArray, tangent: FloatArray, target: float,
             accept: float) -> tuple[FloatArray, float] | None:
    """The curve's point at ``mu = target`` from the point ``z`` before it: a step along
    the tangent (which keeps element lengths to first order, unlike a chord between two
    points of the curve, which shortens and slackens a swinging cable), then Newton,
    accepted below the scaled residual ``accept``."""
    if tangent[-1] == 0.0:
        return None
    guess = z + (target - float(z[-1])) / float(tangent[-1]) * tangent
    along_mu = np.zeros_like(z)
    along_mu[-1] = 1.0
    base = guess.copy()
    base[-1] = target
    corrected, ok, _ = corrector(problem, guess, along_mu, base, 0.0)
    start = corrected[:-1] if ok else guess[:-1]
    x, norm = newton(problem, start, target)
    return (x, norm) if norm <= accept else None


