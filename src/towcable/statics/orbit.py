"""The steady circular tow, exactly: the cable's relative equilibrium on a circular orbit.

On a circle of radius ``R`` at constant airspeed ``V`` the aircraft turns at
``omega = V / R``; in the heading frame (:mod:`towcable.kernels.multi_link_3d`) a steady
orbit is a cable at rest, so its node positions ``X`` solve ``G(X, omega) = 0``: the
accelerations of the 3-D right-hand side at zero velocity.  No time-stepping:

* ``G`` is block-tridiagonal in 3 x 3 blocks; Newton uses a coloured finite-difference
  Jacobian (nine right-hand sides whatever ``n``) and a banded solve, and iterates to
  round-off (the residual reported is the largest net force on a node, N);
* the solution is followed from the straight tow (``omega = 0``, the plane statics of
  :mod:`towcable.statics.shape`) by pseudo-arclength continuation in the dimensionless turn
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
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import OperatingPointError
from towcable.case.wind import initial_wind_up
from towcable.kernels.multi_link import node_masses
from towcable.kernels.multi_link_3d import element_tensions_3d, rhs_3d
from towcable.statics.continuation import (
    ContinuationStalled,
    arclength_steps,
    newton,
    solve_at,
    tangent_at,
)
from towcable.statics.shape import static_shape

FloatArray = NDArray[np.float64]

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
        """The payload's position in the heading frame [m]."""
        return self.positions[-1]

    @property
    def payload_radius(self) -> float:
        """Signed horizontal distance of the payload from the orbit's axis [m]: negative
        when the payload is across the axis from the aircraft (see :attr:`payload_phase`)."""
        return polar(self.payload, self.turn_radius)[0]

    @property
    def payload_phase(self) -> float:
        """Payload's polar angle about the axis minus the aircraft's [rad], positive in
        the direction of flight, in ``(-pi/2, pi/2]`` (the sign of the radius takes the
        rest)."""
        return polar(self.payload, self.turn_radius)[1]

    @property
    def payload_depth(self) -> float:
        """Payload below the aircraft [m]."""
        return float(-self.payload[2])

    @property
    def top_tension(self) -> float:
        """The tension at the aircraft [N]."""
        return float(self.tensions[0])

    @property
    def tip_behind(self) -> float:
        """The payload behind the aircraft [m]."""
        return float(-self.payload[0])

    @property
    def tip_lateral(self) -> float:
        """Payload to the right of the flight direction [m] (inside a right turn)."""
        return float(-self.payload[1])

    @property
    def chord_length(self) -> float:
        """The aircraft-payload distance [m]."""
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


def polar(point: FloatArray, radius: float) -> tuple[float, float]:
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


@dataclass(frozen=True)
class OrbitProblem:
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
        """The scaled net force on every node of the cable at rest at ``mu = L / R``."""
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


def orbit_problem(case: Case, speed: float) -> tuple[OrbitProblem, FloatArray]:
    """The orbit equations of ``case`` at ``speed`` and the straight tow's state, scaled."""
    constants = CableConstants.from_params(case)
    n = case.cable.elements
    unstrained = np.full(n, case.cable.length / n)
    wind_up = initial_wind_up(case.environment.wind)
    masses = node_masses(unstrained, constants.mass_per_length, constants.payload_mass)
    weight = float(masses.sum()) * max(case.environment.gravity, 1e-3)
    problem = OrbitProblem(unstrained, speed, case.cable.length, wind_up,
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
    problem, x0 = orbit_problem(case, v)
    side = 1.0 if radius > 0 else -1.0
    target = case.cable.length / abs(radius)
    if guess is not None:
        n = case.cable.elements
        pos = np.asarray(guess, dtype=float).reshape(n, 6)[:, :3] / case.cable.length
        pos[:, 1] *= side
        x, norm = newton(problem, pos.ravel(), target)
        if norm > ACCEPT_TOL:
            raise OrbitError(f"no steady orbit near the given guess (residual "
                             f"{norm * problem.weight:.3g} N)")
        return orbit_result(case, problem, x, target, v, radius, branch, (), norm)
    solutions = _trace(problem, x0, target, branch)
    if branch >= len(solutions):
        raise missing_branch(branch, len(solutions))
    # solved as a left turn; the mirror image has the same radius
    radii = tuple(polar(x.reshape(-1, 3)[-1] * case.cable.length, abs(radius))[0]
                  for x, _ in solutions)
    x, norm = solutions[branch]
    return orbit_result(case, problem, x, target, v, radius, branch, radii, norm)


def missing_branch(branch: int, count: int) -> OrbitError:
    """The error for a ``branch`` beyond the ``count`` orbits found."""
    return OrbitError(f"branch = {branch}: {count} steady orbit(s) found along the "
                      f"continuation from the straight tow (branches 0..{count - 1})")


def _check_radius(case: Case, radius: float | None) -> float:
    if radius is None and case.tow.payload_radius is not None:
        from towcable.case.path import DESIGN_ONLY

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
    problem, x0 = orbit_problem(case, v)
    target = case.cable.length / abs(radius)
    solutions = _trace(problem, x0, target, 10**6)
    radii = tuple(polar(x.reshape(-1, 3)[-1] * case.cable.length, abs(radius))[0]
                  for x, _ in solutions)
    return [orbit_result(case, problem, x, target, v, radius, k, radii, norm)
            for k, (x, norm) in enumerate(solutions)]


def _trace(problem: OrbitProblem, x0: FloatArray, target: float, wanted: int
           ) -> list[tuple[FloatArray, float]]:
    """Continue from ``mu = 0`` past ``target``; every crossing solved exactly."""
    x, norm = newton(problem, x0, 0.0)
    if norm > ACCEPT_TOL:
        raise OrbitError("the straight-tow statics do not solve the 3-D equations "
                         f"(residual {norm:.3g} g)")
    if target == 0.0:
        return [(x, norm)]
    start = np.append(x, 0.0)
    tangent = tangent_at(problem, x, 0.0, np.append(np.zeros_like(x), 1.0))
    found: list[tuple[FloatArray, float]] = []
    limit = 1.5 * target + 0.5
    steps = arclength_steps(problem, start, tangent, ds=min(0.05, 0.25 * target),
                            ds_max=0.25 * max(target, 0.2), ds_min=1e-8,
                            max_steps=MAX_CONTINUATION_STEPS)
    try:
        for step in steps:
            mu0, mu1 = float(step.base[-1]), float(step.point[-1])
            if (mu0 - target) * (mu1 - target) <= 0.0 and mu1 != mu0:
                crossing = solve_at(problem, step.base, step.base_tangent, target,
                                    ACCEPT_TOL)
                if crossing is not None:
                    found.append(crossing)
                if len(found) > wanted and mu1 > target:
                    return found
            if mu1 > limit or mu1 < -0.5:
                break
    except ContinuationStalled as exc:
        raise OrbitError(f"the continuation from the straight tow stalled at "
                         f"L/R = {exc.parameter:.4g} (target {target:.4g})") from None
    return found


def orbit_result(case: Case, problem: OrbitProblem, x: FloatArray, target: float, speed: float,
            radius: float, branch: int, radii: tuple[float, ...], norm: float
            ) -> OrbitEquilibrium:
    """The orbit of the solved state ``x`` (scaled, a left turn) as an equilibrium."""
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


def straight_orbit(case: Case, speed: float | None = None) -> OrbitEquilibrium:
    """The straight steady tow as an orbit of infinite radius (turn rate 0), in the
    heading frame: the plane statics (:func:`~towcable.statics.shape.static_shape`) laid
    in the vertical plane of flight, at the case's airspeed (or ``speed``)."""
    v = case.tow.speed if speed is None else float(speed)
    n = case.cable.elements
    unstrained = np.full(n, case.cable.length / n)
    shape = static_shape(CableConstants.from_params(case), unstrained, v)
    positions = np.zeros((n + 1, 3))
    positions[:, 0], positions[:, 2] = shape.node_x, shape.node_z
    return OrbitEquilibrium(v, math.inf, positions, np.asarray(shape.tensions, dtype=float),
                            np.asarray(shape.unstrained, dtype=float), 0.0, 0)
