"""Orbit design: the aircraft's turn radius that puts the payload where it is wanted.

``[tow] payload_radius = rho`` (in place of ``turn_radius``) asks for every left turn
radius ``R`` whose steady cable orbit has the payload ``rho`` from the orbit's axis.  The
solution curve is traced in ``R`` from the straight tow (:func:`towcable.analysis.branches.trace`)
over ``DESIGN_RANGE``; each crossing of ``|payload radius| = rho`` between two points of
the curve is solved to round-off by a bracketed root in ``R`` (Brent), Newton solving
the orbit at each trial radius from the two points' interpolation.  Solutions are
numbered in the order met along the curve.  Each is reported with the branch that
``towcable equilibrium`` gives it at the solved radius, its stability, and the payload's
speed over the air ``|Omega| |rho|`` (the steady orbit turns rigidly with the aircraft).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from towcable.analysis.branches import trace
from towcable.case.case import Case
from towcable.case.errors import InputError, OperatingPointError
from towcable.control.stability import OrbitStability, orbit_stability
from towcable.statics.continuation import newton
from towcable.statics.orbit import (
    ACCEPT_TOL,
    OrbitEquilibrium,
    orbit_branches,
    orbit_problem,
    orbit_result,
    polar,
)

#: Turn radii searched: from the radius of a 75 deg bank turn, ``V^2 / (g tan 75 deg)``,
#: to 100 cable lengths.
MAX_BANK_DEG = 75.0
LONGEST = 100.0
SAMPLES = 400


class DesignError(OperatingPointError):
    """No orbit puts the payload at the asked radius."""


@dataclass(frozen=True)
class DesignSolution:
    """One turn radius that gives the asked payload radius."""

    number: int
    orbit: OrbitEquilibrium
    equilibrium_branch: int
    stability: OrbitStability
    cable_length: float  # [m]

    @property
    def payload_speed(self) -> float:
        """The payload's speed over the air [m/s]."""
        return abs(self.orbit.turn_rate) * abs(self.orbit.payload_radius)

    def to_dict(self) -> dict[str, Any]:
        """The solution's turn radius, orbit and stability as JSON keys."""
        data = {k: v for k, v in self.orbit.to_dict().items() if not k.startswith("nodes_")}
        data.pop("branches_payload_radius_m", None)
        data.update({"branch": self.number, "equilibrium_branch": self.equilibrium_branch,
                     "cable_length_m": self.cable_length,
                     "payload_speed_m_s": self.payload_speed, **self.stability.to_dict()})
        return data


def search_range(case: Case) -> tuple[float, float]:
    """The turn radii searched [m] (see :data:`MAX_BANK_DEG`)."""
    g = case.environment.gravity
    low = case.tow.speed**2 / (g * math.tan(math.radians(MAX_BANK_DEG)))
    return low, LONGEST * case.cable.length


def design_orbit(case: Case, payload_radius: float | None = None) -> list[DesignSolution]:
    """Every left turn radius (in :func:`search_range`) whose cable orbit has the payload
    ``payload_radius`` [m] (default: ``tow.payload_radius``) from the axis.

    Raises
    ------
    DesignError
        No orbit reaches it; the message gives the payload radii that orbits reach.
    """
    from scipy.optimize import brentq

    target = payload_radius if payload_radius is not None else case.tow.payload_radius
    if target is None or not target > 0:
        raise InputError(f"payload_radius = {target}: must be a number > 0 [m]")
    low, high = search_range(case)
    curve = trace(case.updated({"tow": {"path": "circle", "payload_radius": None,
                                        "payload_depth": None, "turn_radius": high}}),
                  "turn_radius", low, high, SAMPLES)
    length = case.cable.length
    family = curve.family

    def radius_of(x: np.ndarray, turn: float) -> float:
        return abs(polar(x.reshape(-1, 3)[-1] * length, turn)[0])

    misses = np.array([radius_of(z[:-1], curve.value(k)) - target
                       for k, (z, _) in enumerate(curve.points)])
    reached = misses + target
    solutions: list[DesignSolution] = []
    for k in range(1, len(curve.points)):
        if misses[k - 1] == 0.0 or np.sign(misses[k - 1]) == np.sign(misses[k]):
            continue
        (za, _), (zb, _) = curve.points[k - 1], curve.points[k]
        pa, pb = float(za[-1]), float(zb[-1])
        problem = family.problem(pa)[0]
        state = {"x": za[:-1]}

        def miss(turn: float, za: np.ndarray = za, zb: np.ndarray = zb, pa: float = pa,
                 pb: float = pb, problem: Any = problem, state: dict[str, Any] = state
                 ) -> float:
            mu = length / turn
            p = mu / family.reference
            t = (p - pa) / (pb - pa) if pb != pa else 0.0
            x, _ = newton(problem, (1 - t) * za[:-1] + t * zb[:-1], mu)
            state["x"] = x
            return radius_of(x, turn) - target

        ra, rb = curve.value(k - 1), curve.value(k)
        turn = float(brentq(miss, min(ra, rb), max(ra, rb), xtol=1e-10 * max(ra, rb),
                            rtol=1e-13))
        miss(turn)
        at = curve.case_at(turn)
        x, norm = newton(problem, state["x"], length / turn)
        orbit = orbit_result(at, problem, x, length / turn, at.tow.speed, turn,
                           len(solutions), (), norm)
        solutions.append(DesignSolution(len(solutions), orbit, _equilibrium_branch(at, orbit),
                                        orbit_stability(at, orbit=orbit), length))
    if not solutions:
        raise DesignError(
            f"tow.payload_radius = {target:g} m: no orbit reaches it at {case.tow.speed:g} "
            f"m/s with {length:g} m of cable; the payload's radius runs "
            f"{reached.min():.4g}..{reached.max():.4g} m for turn radii "
            f"{low:.4g}..{high:.4g} m")
    return solutions


def design_with_depth(case: Case) -> list[DesignSolution]:
    """``tow.payload_radius`` and ``tow.payload_depth`` together: the turn radius and
    ``tow.design_unknown`` (the cable length or the airspeed) that put the payload there.

    Newton on the two unknowns (forward differences, each orbit solved by Newton from
    the last one's shape, steps halved until the miss falls), started from every
    solution of the radius alone at the case's length and speed
    (:func:`design_orbit`); the distinct solutions it converges to are returned.  A
    solution not connected to one of those starts is not found.

    Raises
    ------
    DesignError
        No start converges (the message says which targets were missed by how much).
    """
    tow = case.tow
    rho, depth = tow.payload_radius, tow.payload_depth
    if rho is None or depth is None:
        raise InputError("a depth design needs tow.payload_radius and tow.payload_depth")
    unknown = tow.design_unknown
    seeds = design_orbit(case)
    found: list[tuple[float, float, OrbitEquilibrium]] = []
    misses: list[float] = []
    for seed in seeds:
        result = _newton_2d(case, unknown, rho, depth, seed.orbit)
        if isinstance(result, float):
            misses.append(result)
            continue
        radius, value, orbit = result
        if not any(abs(radius - r) < 1e-6 * radius and abs(value - v) < 1e-6 * value
                   for r, v, _ in found):
            found.append((radius, value, orbit))
    if not found:
        raise DesignError(
            f"tow.payload_depth = {depth:g} m with payload_radius = {rho:g} m: Newton on "
            f"the turn radius and {unknown} did not converge from the "
            f"{len(seeds)} radius-only solution(s) (closest miss {min(misses):.3g} m)")
    out = []
    for k, (radius, value, orbit) in enumerate(found):
        at = _design_case(case, unknown, radius, value)
        out.append(DesignSolution(k, orbit, _equilibrium_branch(at, orbit),
                                  orbit_stability(at, orbit=orbit), at.cable.length))
    return out


def _design_case(case: Case, unknown: str, radius: float, value: float) -> Case:
    changes: dict[str, Any] = {"tow": {"path": "circle", "turn_radius": radius,
                                       "payload_radius": None, "payload_depth": None}}
    if unknown == "speed":
        changes["tow"]["speed"] = value
    else:
        changes["cable"] = {"length": value}
    return case.updated(changes)


def _newton_2d(case: Case, unknown: str, rho: float, depth: float,
               start: OrbitEquilibrium, iterations: int = 40
               ) -> tuple[float, float, OrbitEquilibrium] | float:
    """``(turn radius, unknown, orbit)`` hitting both targets to 1e-6 m, or the smallest
    miss [m] if Newton fails."""
    def solve(radius: float, value: float, guess: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, OrbitEquilibrium] | None:
        if not (radius > 0 and value > 0):
            return None
        at = _design_case(case, unknown, radius, value)
        problem, _ = orbit_problem(at, at.tow.speed)
        x, norm = newton(problem, guess, at.cable.length / radius)
        if norm > ACCEPT_TOL:
            return None
        orbit = orbit_result(at, problem, x, at.cable.length / radius, at.tow.speed, radius,
                           0, (), norm)
        miss = np.array([abs(orbit.payload_radius) - rho, orbit.payload_depth - depth])
        return x, miss, orbit

    length = case.cable.length
    guess = (start.positions[1:] / length).ravel()
    u = np.array([start.turn_radius, case.tow.speed if unknown == "speed" else length])
    first = solve(u[0], u[1], guess)
    if first is None:
        return math.inf
    x, miss, orbit = first
    best = float(np.max(np.abs(miss)))
    for _ in range(iterations):
        if best < 1e-6:
            return float(u[0]), float(u[1]), orbit
        jac = np.empty((2, 2))
        for j in range(2):
            step = 1e-6 * u[j]
            v = u.copy()
            v[j] += step
            moved = solve(v[0], v[1], x)
            if moved is None:
                return best
            jac[:, j] = (moved[1] - miss) / step
        try:
            delta = np.linalg.solve(jac, -miss)
        except np.linalg.LinAlgError:
            return best
        scale = 1.0
        for _ in range(12):  # halve until the miss falls (and the unknowns stay > 0)
            moved_u = u + scale * delta
            trial = solve(float(moved_u[0]), float(moved_u[1]), x)
            if trial is not None and float(np.max(np.abs(trial[1]))) < best:
                break
            scale *= 0.5
        else:
            return best
        u = u + scale * delta
        x, miss, orbit = trial
        best = float(np.max(np.abs(miss)))
    return best if best >= 1e-6 else (float(u[0]), float(u[1]), orbit)


def _equilibrium_branch(case: Case, orbit: OrbitEquilibrium) -> int:
    """The ``equilibrium --branch`` number of ``orbit`` at its radius (the nearest of the
    crossings there)."""
    found = orbit_branches(case)
    gaps = [float(np.max(np.abs(o.positions - orbit.positions))) for o in found]
    return int(np.argmin(gaps)) if gaps else 0


def recovery_chart(case: Case, speeds: tuple[float, ...], lengths: tuple[float, ...],
                   bank_deg: float = 45.0) -> list[dict[str, float | bool]]:
    """The aerial-recovery design chart: at each speed and cable length, the payload's
    orbit at the tightest turn a bank of ``bank_deg`` allows, ``R = V^2 / (g tan
    bank)``.  The payload's distance from the axis falls as the turn tightens (on every
    diagram of docs/orbits.md), so that is the smallest payload orbit the bank limit
    reaches; ``stable`` says whether it is a stable one."""
    from towcable.statics.orbit import orbit_equilibrium

    rows: list[dict[str, float | bool]] = []
    for speed in speeds:
        for length in lengths:
            at = case.updated({"tow": {"speed": speed, "path": "circle",
                                       "payload_radius": None, "payload_depth": None,
                                       "turn_radius": speed**2 / (
                                           case.environment.gravity
                                           * math.tan(math.radians(bank_deg)))},
                               "cable": {"length": length}})
            orbit = orbit_equilibrium(at)
            rows.append({"speed_m_s": speed, "cable_length_m": length,
                         "turn_radius_m": orbit.turn_radius,
                         "payload_radius_m": abs(orbit.payload_radius),
                         "payload_speed_m_s": abs(orbit.turn_rate * orbit.payload_radius),
                         "payload_depth_m": orbit.payload_depth,
                         "top_tension_N": orbit.top_tension,
                         "stable": orbit_stability(at, orbit=orbit).stable})
    return rows
