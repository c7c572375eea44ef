"""The steady circular tow, exactly: the cable's relative equilibrium on a circular orbit.

On a circle of radius ``R`` at constant airspeed ``V`` the aircraft turns at
``omega = V / R``; in the heading frame (:mod:`towcable.models.multi_link_3d`) a steady
orbit is a cable at rest, so its node positions ``X`` solve ``G(X, omega) = 0``: the
accelerations of the 3-D right-hand side at zero velocity.  No time-stepping:

* ``G`` is block-tridiagonal in 3 x 3 blocks; Newton uses a coloured finite-difference
  Jacobian (nine right-hand sides whatever ``n``) and a banded solve, and iterates to
  round-off (the residual reported is the largest net force on a node, N);
* the solution is followed from the straight tow (``omega = 0``, the plane statics of
  :mod:`towcable.statics`) by pseudo-arclength continuation in the dimensionless turn
  rate ``mu = omega L / V = L / R``, which passes folds.

In light drag the continuation curve can fold back, so several orbits exist at one
radius.  Every crossing of the target ``mu`` along the curve is solved exactly; they are
numbered in the order met from the straight tow, **branch 0** (the default) being the one
reached first, i.e. the orbit a slowly tightening turn would settle on.  ``branch = k``
picks another; ``guess`` starts Newton from a state of the user's instead.  As ``R`` grows
the orbit tends to the plane statics (``mu -> 0``).  Wind does not change the orbit in the
air mass (the aircraft flies the circle relative to the air); a vertical wind does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from towcable.case import Case
from towcable.constants import CableConstants
from towcable.errors import OperatingPointError
from towcable.models.multi_link import node_masses
from towcable.models.multi_link_3d import element_tensions_3d, rhs_3d
from towcable.statics import static_shape
from towcable.wind import initial_wind_up

FloatArray = NDArray[np.float64]

#: Newton stops when the largest force imbalance on a node is below this, relative to
#: the weight of payload and cable.
RESIDUAL_TOL = 1e-13
#: An orbit is accepted when Newton ends below this (round-off of very stiff cables).
ACCEPT_TOL = 1e-8
MAX_CONTINUATION_STEPS = 600


class OrbitError(OperatingPointError):
    """No steady orbit (the continuation or Newton failed, or no such branch)."""


@dataclass(frozen=True)
class OrbitEquilibrium:
    """A steady circular tow in the heading frame (x forward, y left, z up) [SI].

    ``turn_radius`` is signed (positive: left turn); the orbit's centre is at
    ``(0, turn_radius, 0)`` in the heading frame.
    """

    speed: float
    turn_radius: float
    positions: FloatArray  # (n + 1, 3), the aircraft first
    tensions: FloatArray  # (n,), element 0 at the aircraft
    unstrained: FloatArray
    residual: float  # largest force imbalance on a node [N]
    branch: int
    branches: tuple[float, ...] = field(default=())  # payload radius of each branch found
    model: str = "multi"

    @property
    def turn_rate(self) -> float:
        """``omega = V / R`` [rad/s], positive left."""
        return self.speed / self.turn_radius

    @property
    def payload(self) -> FloatArray:
        return self.positions[-1]

    @property
    def payload_radius(self) -> float:
        """Signed horizontal distance of the payload from the orbit's axis [m]: negative
        when the payload is across the axis from the aircraft (see :attr:`payload_phase`)."""
        return _polar(self.payload, self.turn_radius)[0]

    @property
    def payload_phase(self) -> float:
        """Payload's polar angle about the axis minus the aircraft's [rad], positive in
        the direction of flight, in ``(-pi/2, pi/2]`` (the sign of the radius takes the
        rest)."""
        return _polar(self.payload, self.turn_radius)[1]

    @property
    def payload_depth(self) -> float:
        """Payload below the aircraft [m]."""
        return float(-self.payload[2])

    @property
    def top_tension(self) -> float:
        return float(self.tensions[0])

    @property
    def tip_behind(self) -> float:
        return float(-self.payload[0])

    @property
    def tip_lateral(self) -> float:
        """Payload to the right of the flight direction [m] (inside a right turn)."""
        return float(-self.payload[1])

    @property
    def chord_length(self) -> float:
        return float(np.linalg.norm(self.payload))

    def state(self) -> FloatArray:
        """The 3-D cable state at rest in the heading frame, ``(6 n,)``."""
        n = self.positions.shape[0] - 1
        y = np.zeros(6 * n)
        for c in range(3):
            y[c::6] = self.positions[1:, c]
        return y

    def to_dict(self) -> dict[str, Any]:
        """The CLI's JSON keys."""
        return {
            "model": self.model,
            "speed_m_s": self.speed,
            "turn_radius_m": self.turn_radius,
            "turn_rate_deg_s": math.degrees(self.turn_rate),
            "payload_radius_m": self.payload_radius,
            "payload_phase_deg": math.degrees(self.payload_phase),
            "payload_depth_m": self.payload_depth,
            "top_tension_N": self.top_tension,
            "tip_behind_m": self.tip_behind,
            "tip_lateral_m": self.tip_lateral,
            "tip_below_m": self.payload_depth,
            "chord_length_m": self.chord_length,
            "branch": self.branch,
            "branches_payload_radius_m": list(self.branches),
            "residual_N": self.residual,
            # the aircraft-relative convention of every output (docs/outputs.md):
            # behind, lateral (positive right), below, as tip_behind_m, tip_lateral_m
            "nodes_behind_m": [float(v) + 0.0 for v in -self.positions[:, 0]],
            "nodes_lateral_m": [float(v) + 0.0 for v in -self.positions[:, 1]],
            "nodes_below_m": [float(v) + 0.0 for v in -self.positions[:, 2]],
        }


def _polar(point: FloatArray, radius: float) -> tuple[float, float]:
    """Signed radius and phase of ``point`` about the axis at ``(0, radius)``."""
    side = 1.0 if radius > 0 else -1.0
    # mirror a right turn into a left one: the formulas below are for a left turn
    x, y = float(point[0]), side * float(point[1])
    big = abs(radius)
    phase = math.atan2(x, big - y)  # aircraft at angle 0, flight direction positive
    rho = math.hypot(x, big - y)
    if phase > 0.5 * math.pi:
        phase, rho = phase - math.pi, -rho
    elif phase <= -0.5 * math.pi:
        phase, rho = phase + math.pi, -rho
    return rho, phase


class OrbitEquations(Protocol):
    """What the continuation needs: ``G(x, p)`` and its banded Jacobian in ``x``."""

    def residual(self, x: FloatArray, mu: float) -> FloatArray: ...

    def jacobian(self, x: FloatArray, mu: float, g0: FloatArray) -> FloatArray: ...


@dataclass(frozen=True)
class _Problem:
    """``G(X, mu)``: the net force on each node of a cable at rest, scaled by the weight
    of payload and cable (so tiny node masses do not swamp the scale)."""

    unstrained: FloatArray
    speed: float
    length_scale: float
    wind_up: float
    args: tuple[Any, ...]
    masses: FloatArray  # per node, repeated for x, y, z
    weight: float

    def residual(self, x: FloatArray, mu: float) -> FloatArray:
        n = self.unstrained.shape[0]
        y = np.zeros(6 * n)
        pos = x.reshape(n, 3) * self.length_scale
        for c in range(3):
            y[c::6] = pos[:, c]
        omega = mu * self.speed / self.length_scale
        f = rhs_3d(y, self.unstrained, 0.0, self.speed, 0.0, omega, 0.0, 0.0, 0.0,
                   self.wind_up, *self.args)
        acc = np.empty(3 * n)
        for c in range(3):
            acc[c::3] = f[3 + c::6]
        return acc * self.masses / self.weight

    def jacobian(self, x: FloatArray, mu: float, g0: FloatArray) -> FloatArray:
        """Banded (5, 5) Jacobian in :func:`scipy.linalg.solve_banded` layout."""
        size = x.size
        band = np.zeros((11, size))
        h = 1e-7
        for colour in range(3):
            for comp in range(3):
                cols = np.arange(3 * colour + comp, size, 9)
                xp = x.copy()
                xp[cols] += h
                dg = (self.residual(xp, mu) - g0) / h
                for col in cols:
                    node = int(col) // 3  # rows of this node and its neighbours only
                    lo, hi = max(0, 3 * node - 3), min(size, 3 * node + 6)
                    for row in range(lo, hi):
                        band[5 + row - col, col] = dg[row]
        return band


def _solve(band: FloatArray, rhs: FloatArray) -> FloatArray:
    from scipy.linalg import solve_banded

    return solve_banded((5, 5), band, rhs)


def _newton(problem: _Problem, x: FloatArray, mu: float, iterations: int = 30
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
            step = _solve(problem.jacobian(x, mu, g), -g)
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


def _tangent(problem: OrbitEquations, x: FloatArray, mu: float, previous: FloatArray | None
             ) -> FloatArray:
    """Unit tangent of the solution curve at ``(x, mu)``, oriented like ``previous``."""
    g = problem.residual(x, mu)
    band = problem.jacobian(x, mu, g)
    dmu = 1e-7
    g_mu = (problem.residual(x, mu + dmu) - g) / dmu
    dx = _solve(band, -g_mu)
    t = np.append(dx, 1.0)
    t /= np.linalg.norm(t)
    if previous is not None and float(np.dot(t, previous)) < 0:
        t = -t
    return t


def _corrector(problem: OrbitEquations, z: FloatArray, tangent: FloatArray, base: FloatArray,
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
        a = _solve(band, -g)
        b = _solve(band, -g_mu)
        denominator = float(tangent[-1] + np.dot(tangent[:-1], b))
        if denominator == 0.0 or not math.isfinite(denominator):
            return z, False, it
        delta_mu = (-arc - float(np.dot(tangent[:-1], a))) / denominator
        z = z + np.append(a + delta_mu * b, delta_mu)
    return z, False, iterations


def _problem(case: Case, speed: float) -> tuple[_Problem, FloatArray]:
    constants = CableConstants.from_params(case)
    n = case.cable.elements
    unstrained = np.full(n, case.cable.length / n)
    wind_up = initial_wind_up(case.environment.wind)
    masses = node_masses(unstrained, constants.mass_per_length, constants.payload_mass)
    weight = float(masses.sum()) * max(case.environment.gravity, 1e-3)
    problem = _Problem(unstrained, speed, case.cable.length, wind_up,
                       constants.kernel_args(), np.repeat(masses, 3), weight)
    plane = static_shape(constants, unstrained, speed)
    x0 = np.zeros(3 * n)
    x0[0::3] = plane.node_x[1:] / case.cable.length
    x0[2::3] = plane.node_z[1:] / case.cable.length
    return problem, x0


def orbit_equilibrium(case: Case, turn_radius: float | None = None,
                      speed: float | None = None, branch: int = 0,
                      guess: FloatArray | None = None) -> OrbitEquilibrium:
    """The steady circular orbit of the case's cable (see the module docstring).

    Parameters
    ----------
    case : Case
        The cable, payload and air; ``tow.turn_radius`` and ``tow.speed`` by default.
    turn_radius : float, optional
        Signed radius [m] (positive: left turn).
    speed : float, optional
        Airspeed [m/s].
    branch : int
        Which orbit, counted along the continuation from the straight tow (0: first).
    guess : array, optional
        A 3-D state ``(6 n,)`` (heading frame) to start Newton from instead.

    Raises
    ------
    OrbitError
        If the continuation or Newton fails, or there is no such branch.
    """
    radius = turn_radius if turn_radius is not None else case.tow.turn_radius
    radius = _check_radius(case, radius)
    v = float(speed if speed is not None else case.tow.speed)
    problem, x0 = _problem(case, v)
    side = 1.0 if radius > 0 else -1.0
    target = case.cable.length / abs(radius)
    if guess is not None:
        n = case.cable.elements
        pos = np.asarray(guess, dtype=float).reshape(n, 6)[:, :3] / case.cable.length
        pos[:, 1] *= side
        x, norm = _newton(problem, pos.ravel(), target)
        if norm > ACCEPT_TOL:
            raise OrbitError(f"no steady orbit near the given guess (residual "
                             f"{norm * problem.weight:.3g} N)")
        return _result(case, problem, x, target, v, radius, branch, (), norm)
    solutions = _trace(problem, x0, target, branch)
    if branch >= len(solutions):
        raise missing_branch(branch, len(solutions))
    # solved as a left turn; the mirror image has the same radius
    radii = tuple(_polar(x.reshape(-1, 3)[-1] * case.cable.length, abs(radius))[0]
                  for x, _ in solutions)
    x, norm = solutions[branch]
    return _result(case, problem, x, target, v, radius, branch, radii, norm)


def missing_branch(branch: int, count: int) -> OrbitError:
    """The error for a ``branch`` beyond the ``count`` orbits found."""
    return OrbitError(f"branch = {branch}: {count} steady orbit(s) found along the "
                      f"continuation from the straight tow (branches 0..{count - 1})")


def _check_radius(case: Case, radius: float | None) -> float:
    if radius is None and case.tow.payload_radius is not None:
        from towcable.spatial.path import DESIGN_ONLY

        raise OrbitError(DESIGN_ONLY)
    if radius is None or radius == 0.0 or not math.isfinite(radius):
        raise OrbitError(f"turn_radius = {radius}: a steady orbit needs a finite non-zero "
                         "radius [m]")
    return float(radius)


def orbit_branches(case: Case, turn_radius: float | None = None,
                   speed: float | None = None) -> list[OrbitEquilibrium]:
    """Every steady orbit the continuation from the straight tow meets at this radius
    (to 1.5 times its ``L / R``), numbered as :func:`orbit_equilibrium`'s branches."""
    radius = turn_radius if turn_radius is not None else case.tow.turn_radius
    radius = _check_radius(case, radius)
    v = float(speed if speed is not None else case.tow.speed)
    problem, x0 = _problem(case, v)
    target = case.cable.length / abs(radius)
    solutions = _trace(problem, x0, target, 10**6)
    radii = tuple(_polar(x.reshape(-1, 3)[-1] * case.cable.length, abs(radius))[0]
                  for x, _ in solutions)
    return [_result(case, problem, x, target, v, radius, k, radii, norm)
            for k, (x, norm) in enumerate(solutions)]


def _trace(problem: _Problem, x0: FloatArray, target: float, wanted: int
           ) -> list[tuple[FloatArray, float]]:
    """Continue from ``mu = 0`` past ``target``; every crossing solved exactly."""
    x, norm = _newton(problem, x0, 0.0)
    if norm > ACCEPT_TOL:
        raise OrbitError("the straight-tow statics do not solve the 3-D equations "
                         f"(residual {norm:.3g} g)")
    if target == 0.0:
        return [(x, norm)]
    z = np.append(x, 0.0)
    tangent = _tangent(problem, x, 0.0, np.append(np.zeros_like(x), 1.0))
    ds = min(0.05, 0.25 * target)
    found: list[tuple[FloatArray, float]] = []
    limit = 1.5 * target + 0.5
    for _ in range(MAX_CONTINUATION_STEPS):
        trial, ok, iterations = _corrector(problem, z + ds * tangent, tangent, z, ds)
        if not ok:
            ds *= 0.5
            if ds < 1e-8:
                raise OrbitError(f"the continuation from the straight tow stalled at "
                                 f"L/R = {z[-1]:.4g} (target {target:.4g})")
            continue
        mu0, mu1 = float(z[-1]), float(trial[-1])
        if (mu0 - target) * (mu1 - target) <= 0.0 and mu1 != mu0:
            crossing = _solve_at(problem, z, tangent, target)
            if crossing is not None:
                found.append(crossing)
            if len(found) > wanted and mu1 > target:
                return found
        z = trial
        tangent = _tangent(problem, z[:-1], float(z[-1]), tangent)
        if float(z[-1]) > limit or float(z[-1]) < -0.5:
            break
        ds = min(ds * (1.6 if iterations <= 3 else 1.0 if iterations <= 6 else 0.6),
                 0.25 * max(target, 0.2))
    return found


def _solve_at(problem: _Problem, z: FloatArray, tangent: FloatArray, target: float
              ) -> tuple[FloatArray, float] | None:
    """The curve's point at ``mu = target`` from the point ``z`` before it: a step along
    the tangent (which keeps element lengths to first order, unlike a chord between two
    points of the curve, which shortens and slackens a swinging cable), then Newton."""
    if tangent[-1] == 0.0:
        return None
    guess = z + (target - float(z[-1])) / float(tangent[-1]) * tangent
    along_mu = np.zeros_like(z)
    along_mu[-1] = 1.0
    base = guess.copy()
    base[-1] = target
    corrected, ok, _ = _corrector(problem, guess, along_mu, base, 0.0)
    start = corrected[:-1] if ok else guess[:-1]
    x, norm = _newton(problem, start, target)
    return (x, norm) if norm <= ACCEPT_TOL else None


def _result(case: Case, problem: _Problem, x: FloatArray, target: float, speed: float,
            radius: float, branch: int, radii: tuple[float, ...], norm: float
            ) -> OrbitEquilibrium:
    n = case.cable.elements
    side = 1.0 if radius > 0 else -1.0
    pos = x.reshape(n, 3) * case.cable.length
    pos[:, 1] *= side  # the problem is solved for a left turn; mirror a right one
    positions = np.vstack([np.zeros(3), pos])
    y = np.zeros(6 * n)
    for c in range(3):
        y[c::6] = pos[:, c]
    constants = CableConstants.from_params(case)
    tensions, _ = element_tensions_3d(y, problem.unstrained, 0.0, constants.axial_stiffness,
                                      constants.damping)
    return OrbitEquilibrium(speed, radius, positions, tensions, problem.unstrained.copy(),
                            norm * problem.weight, branch, radii)
