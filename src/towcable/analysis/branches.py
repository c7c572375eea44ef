"""Branch diagrams of the steady circular tow, and orbit design.

**Branch diagram** (:func:`branch_diagram`, ``towcable orbits``): the cable's steady
orbits over a range of the aircraft's turn radius, airspeed or cable length, each with
its stability (:mod:`towcable.control.stability`), by one pseudo-arclength continuation
of the orbit equations (:mod:`towcable.statics.orbit`) in that parameter, which passes
folds.  A fold is where the parameter turns back along the curve; it is placed where the
tangent's parameter component, linear between the two points that straddle it, is zero.
The curve's pieces between folds are its branches, numbered from the start (the straight
tow for the radius).  At one radius, ``equilibrium --branch k`` counts the crossings
along the same curve, so its numbers are the pieces' order there, not their numbers.
Orbits on another curve (isolated ones) are not found.

**Orbit design** (:func:`design_orbit`, ``[tow] payload_radius``): the aircraft turn
radius that puts the payload on an orbit of a given radius, by a bracketed root of the
payload radius along each branch.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.control.stability import orbit_stability
from towcable.statics.continuation import (
    ContinuationStalled,
    arclength_steps,
    newton,
    solve_at,
    tangent_at,
)
from towcable.statics.orbit import (
    ACCEPT_TOL,
    MAX_CONTINUATION_STEPS,
    OrbitEquilibrium,
    OrbitError,
    orbit_branches,
    orbit_problem,
    orbit_result,
)

Parameter = Literal["turn_radius", "speed", "cable_length"]
#: Each parameter's case key and its column in orbits.csv.
PARAMETERS: dict[str, tuple[str, str, str]] = {
    "turn_radius": ("tow", "turn_radius", "turn_radius_m"),
    "speed": ("tow", "speed", "speed_m_s"),
    "cable_length": ("cable", "length", "cable_length_m"),
}
#: Each parameter's command-line name: ``--radius-min`` ...
OPTIONS = {"turn_radius": "radius", "speed": "speed", "cable_length": "length"}
COLUMNS = ("turn_radius_m", "speed_m_s", "cable_length_m", "payload_radius_m",
           "payload_phase_deg", "payload_depth_m", "top_tension_N", "stable", "branch",
           "leading_real_1_s")


@dataclass(frozen=True)
class OrbitPoint:
    """One orbit of the diagram (SI; the CSV's columns)."""

    turn_radius_m: float
    speed_m_s: float
    cable_length_m: float
    payload_radius_m: float
    payload_phase_deg: float
    payload_depth_m: float
    top_tension_N: float
    stable: bool
    branch: int
    leading_real_1_s: float


@dataclass(frozen=True)
class Fold:
    """A turning point of the curve at ``value`` of the parameter, where branch
    ``from_branch`` turns back into ``from_branch + 1``."""

    value: float
    from_branch: int


@dataclass(frozen=True)
class BranchDiagram:
    """The orbits over a parameter range (see the module docstring)."""

    parameter: str
    values: tuple[float, ...]
    points: tuple[OrbitPoint, ...]
    folds: tuple[Fold, ...]

    def rows(self) -> list[dict[str, Any]]:
        """One dict per orbit of the diagram (its CSV rows)."""
        return [asdict(p) for p in self.points]

    def summary(self) -> dict[str, Any]:
        """The diagram's parameter, range, folds and counts for ``summary.json``."""
        column = PARAMETERS[self.parameter][2]
        return {"parameter": column, "samples": len(self.values),
                "orbits": len(self.points),
                "most_branches": max((p.branch for p in self.points), default=-1) + 1,
                "unstable_orbits": sum(1 for p in self.points if not p.stable),
                "folds": [{column: f.value, "from_branch": f.from_branch,
                           "to_branch": f.from_branch + 1} for f in self.folds]}


def _at(case: Case, parameter: str, value: float) -> Case:
    section, key, _ = PARAMETERS[parameter]
    changes: dict[str, Any] = {section: {key: value}}
    if parameter == "turn_radius" or not case.tow.circling:
        changes.setdefault("tow", {})["path"] = "circle"
    return case.updated(changes)


def _point(case: Case, orbit: OrbitEquilibrium) -> OrbitPoint:
    verdict = orbit_stability(case, orbit=orbit)
    return OrbitPoint(orbit.turn_radius, orbit.speed, case.cable.length,
                      orbit.payload_radius, math.degrees(orbit.payload_phase),
                      orbit.payload_depth, orbit.top_tension, verdict.stable, orbit.branch,
                      verdict.leading_eigenvalue.real)


def check_range(name: str, low: float, high: float) -> None:
    """One line naming the option when a range is empty, reversed or not positive."""
    for label, v in ((f"--{name}-min", low), (f"--{name}-max", high)):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"{label} = {v:g}: must be a finite number > 0")
    if low > high:
        raise InputError(f"--{name}-min = {low:g} > --{name}-max = {high:g}: the range is "
                         "reversed")
    if low == high:
        raise InputError(f"--{name}-min = --{name}-max = {low:g}: the range is empty")


class _Family:
    """The orbit equations ``G(x, p) = 0`` along one parameter, for the continuation
    functions of :mod:`towcable.statics.orbit` (they call only ``residual`` and
    ``jacobian``).  ``p`` is the parameter over its reference value, so that its steps
    weigh like the node positions' (which are in cable lengths)."""

    def __init__(self, case: Case, parameter: str, reference: float) -> None:
        self.case, self.parameter, self.reference = case, parameter, reference
        self._cache: dict[float, tuple[Any, float]] = {}
        self._fixed: Any = None  # the radius family's one problem

    def value(self, p: float) -> float:
        """The parameter's value [SI] at ``p`` (the turn radius: positive)."""
        if self.parameter == "turn_radius":  # p = mu / mu_ref, mu = L / R
            return self.case.cable.length / (p * self.reference)
        return p * self.reference

    def problem(self, p: float) -> tuple[Any, float]:
        hit = self._cache.get(p)
        if hit is not None:
            return hit
        case, radius = self.case, abs(self.case.tow.turn_radius or 0.0)
        if self.parameter == "turn_radius":
            if self._fixed is None:
                self._fixed = orbit_problem(case, case.tow.speed)[0]
            made = (self._fixed, p * self.reference)
        elif self.parameter == "speed":
            problem = orbit_problem(case, case.tow.speed)[0]
            from dataclasses import replace

            made = (replace(problem, speed=p * self.reference), case.cable.length / radius)
        else:
            length = p * self.reference
            at = case.updated({"cable": {"length": length}})
            made = (orbit_problem(at, case.tow.speed)[0], length / radius)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[p] = made
        return made

    def residual(self, x: Any, p: float) -> Any:
        problem, mu = self.problem(float(p))
        return problem.residual(x, mu)

    def jacobian(self, x: Any, p: float, g0: Any) -> Any:
        problem, mu = self.problem(float(p))
        return problem.jacobian(x, mu, g0)


@dataclass(frozen=True)
class Curve:
    """A traced solution curve: the family, the accepted points ``(z, dp/ds)`` inside
    the range, the case it belongs to and the turn's side (+1 left, -1 right)."""

    family: _Family
    points: tuple[tuple[np.ndarray, float], ...]
    base: Case
    side: float
    parameter: str

    def value(self, k: int) -> float:
        """The parameter's value [SI] at point ``k``."""
        return self.family.value(float(self.points[k][0][-1]))

    def case_at(self, value: float) -> Case:
        """The base case with the traced parameter set to ``value`` [SI]."""
        return _at(self.base, self.parameter,
                   self.side * value if self.parameter == "turn_radius" else value)

    def orbit(self, k: int, piece: int = 0) -> OrbitEquilibrium:
        """Point ``k`` as an orbit, Newton-polished at its parameter (the corrector
        stops at 1e-9)."""
        z = self.points[k][0]
        at = self.case_at(self.value(k))
        problem, mu = self.family.problem(float(z[-1]))
        x, norm = newton(problem, z[:-1], mu)
        return orbit_result(at, problem, x, mu, at.tow.speed, float(at.tow.turn_radius or 0.0),
                          piece, (), norm)


def trace(case: Case, parameter: Parameter, low: float, high: float, samples: int = 40
          ) -> Curve:
    """The solution curve from ``low`` to ``high`` of ``parameter`` by one
    pseudo-arclength continuation, at most one step in ``samples`` of the range.

    The turn radius is continued from the straight tow (``L / R = 0``), the airspeed or
    cable length from the case's first orbit (branch 0) at ``low``.  A turn radius keeps
    the sign of the case's (a case with none turns left).
    """
    if parameter not in PARAMETERS:
        raise InputError(f"parameter = {parameter!r}: must be one of {', '.join(PARAMETERS)}")
    check_range(OPTIONS[parameter], low, high)
    if samples < 2:
        raise InputError(f"samples = {samples}: at least 2")
    if parameter != "turn_radius" and not (case.tow.circling and case.tow.turn_radius):
        raise InputError("a speed or cable-length diagram needs a circle case "
                         "(tow.path = \"circle\", tow.turn_radius)")
    side = -1.0 if (case.tow.turn_radius or 1.0) < 0 else 1.0
    base = case.updated({"tow": {"path": "circle", "turn_radius": case.tow.turn_radius
                                 or side * high, "payload_radius": None,
                                 "payload_depth": None}})
    if parameter == "turn_radius":
        family = _Family(base, parameter, case.cable.length / low)
        lo_p, hi_p = low / high, 1.0  # in mu / mu_ref, mu = L / R
        problem, x0 = orbit_problem(base, base.tow.speed)
        x, norm = newton(problem, x0, 0.0)
        if norm > ACCEPT_TOL:
            raise OrbitError("the straight-tow statics do not solve the 3-D equations")
        z = np.append(x, 0.0)
    else:
        family = _Family(base, parameter, low)
        lo_p, hi_p = 1.0, high / low
        start = orbit_branches(_at(base, parameter, low))[0]
        scaled = start.positions[1:].copy() / start.unstrained.sum()
        scaled[:, 1] *= side
        z = np.append(scaled.ravel(), 1.0)
    tangent = tangent_at(family, z[:-1], float(z[-1]), _unit_last(z.size))
    span = hi_p - lo_p
    ds_max = span / samples
    curve: list[tuple[np.ndarray, float]] = []
    if parameter != "turn_radius":
        curve.append((z.copy(), float(tangent[-1])))
    steps = arclength_steps(family, z, tangent, ds=min(ds_max, 0.05), ds_max=ds_max,
                            ds_min=1e-9 * span, max_steps=20 * samples + MAX_CONTINUATION_STEPS)
    try:
        for step in steps:
            p0, p = float(step.base[-1]), float(step.point[-1])
            if not curve and p0 < lo_p <= p:  # entering (the radius): a point on the edge
                _edge(family, step.base, step.base_tangent, lo_p, curve)
            inside = lo_p * (1 - 1e-9) <= p <= hi_p * (1 + 1e-9)
            if curve and not inside:  # leaving: a point on the edge it crosses, and stop
                _edge(family, step.base, step.base_tangent, hi_p if p > hi_p else lo_p, curve)
                break
            if inside:
                curve.append((step.point.copy(), float(step.tangent[-1])))
    except ContinuationStalled:
        pass  # the curve as far as it could be followed
    if not curve:
        raise OrbitError(f"the continuation did not reach the range {low:g}..{high:g}")
    return Curve(family, tuple(curve), base, side, parameter)


def branch_diagram(case: Case, parameter: Parameter, low: float, high: float,
                   samples: int = 40, progress: Callable[[int, int], None] | None = None
                   ) -> BranchDiagram:
    """Every orbit of :func:`trace`'s curve with its stability, and the curve's folds
    (see the module docstring); ``branch`` is the piece of the curve between folds,
    counted from the start."""
    curve = trace(case, parameter, low, high, samples)
    points: list[OrbitPoint] = []
    folds: list[Fold] = []
    piece = 0
    for k, (_, slope) in enumerate(curve.points):
        if k > 0 and np.sign(slope) != np.sign(curve.points[k - 1][1]) and slope != 0.0:
            folds.append(Fold(curve.family.value(_vertex(list(curve.points), k)), piece))
            piece += 1
        orbit = curve.orbit(k, piece)
        points.append(_point(curve.case_at(curve.value(k)), orbit))
        if progress is not None:
            progress(k + 1, len(curve.points))
    values = tuple(curve.value(k) for k in range(len(curve.points)))
    return BranchDiagram(parameter, values, tuple(points), tuple(folds))


def _edge(family: _Family, z: np.ndarray, tangent: np.ndarray, edge: float,
          curve: list[tuple[np.ndarray, float]]) -> None:
    """Append the curve's point at the range's ``edge`` (solved from ``z``)."""
    found = solve_at(family, z, tangent, edge, ACCEPT_TOL)
    if found is not None:
        point = np.append(found[0], edge)
        slope = tangent_at(family, found[0], edge, tangent)
        curve.append((point, float(slope[-1])))


def _unit_last(size: int) -> np.ndarray:
    t = np.zeros(size)
    t[-1] = 1.0
    return t


def _vertex(curve: list[tuple[np.ndarray, float]], k: int) -> float:
    """The parameter at the fold between points ``k - 1`` and ``k``: where the slope
    ``dp/ds``, linear between them, vanishes (the extreme of ``p``)."""
    (za, sa), (zb, sb) = curve[k - 1], curve[k]
    pa, pb = float(za[-1]), float(zb[-1])
    # p(s) quadratic with p'(0) = sa, p'(h) = sb; h from p(h) - p(0) = h (sa + sb) / 2
    if sa == sb:
        return 0.5 * (pa + pb)
    extreme = max(pa, pb) if sa > 0 else min(pa, pb)
    if sa + sb == 0.0:
        return extreme
    h = 2.0 * (pb - pa) / (sa + sb)
    at = h * sa / (sa - sb)
    value = pa + sa * at + 0.5 * (sb - sa) / h * at * at if h > 0 else extreme
    return value if math.isfinite(value) else extreme


def csv_text(diagram: BranchDiagram) -> str:
    """orbits.csv: :data:`COLUMNS`, one orbit per row."""
    lines = [",".join(COLUMNS)]
    for row in diagram.rows():
        lines.append(",".join(str(row[c]).lower() if isinstance(row[c], bool)
                              else repr(row[c]) for c in COLUMNS))
    return "\n".join(lines) + "\n"


def by_branch(points: Sequence[OrbitPoint]) -> dict[int, list[OrbitPoint]]:
    """The diagram's orbits grouped by branch, each in parameter order."""
    out: dict[int, list[OrbitPoint]] = {}
    for p in points:
        out.setdefault(p.branch, []).append(p)
    return out
