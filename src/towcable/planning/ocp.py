"""Optimal maneuvers on a simple model: direct collocation with CasADi and IPOPT.

Radau collocation of degree ``d`` on ``N`` intervals of equal length ``h = T / N``, with
the controls (aircraft and reel acceleration) constant per interval.  One interval is a
CasADi function (collocation defects, end state) *mapped* over the grid, so building the
NLP costs the same whatever ``N``.  Objectives: minimum time ``T`` (``T <= horizon``), or
minimum effort ``sum h ((u1 / u1_max)^2 + (u2 / u2_max)^2)`` over ``T = horizon``.  The
plan starts at rest in the case's steady tow; it ends at rest in the target's steady tow
(or, with ``at_rest = false``, with only the named quantities reached and the reel at
rest), or with the tip at rest at a point.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.console import quiet
from towcable.case.errors import RunError
from towcable.planning.collocation import transcribe
from towcable.symbolic.plane import PlanModel

FloatArray = NDArray[np.float64]


class PlanningError(RunError):
    """The optimiser found no plan (infeasible bounds or target, or it gave up)."""


@dataclass(frozen=True)
class Plan:
    """A solved optimal maneuver on the design model."""

    model: PlanModel
    duration: float  # T [s]
    states: FloatArray  # (nx, N + 1) at the interval ends
    controls: FloatArray  # (2, N), constant over each interval
    objective_value: float
    iterations: int
    build_time: float  # [s]
    solve_time: float  # [s]
    status: str  # IPOPT's return status
    solution: FloatArray  # the whole NLP solution (for warm starts)
    multipliers: tuple[FloatArray, FloatArray]  # bounds' and constraints' (warm starts)

    @property
    def intervals(self) -> int:
        """The number of collocation intervals."""
        return self.controls.shape[1]

    @property
    def step(self) -> float:
        """The interval length [s]."""
        return self.duration / self.intervals

    @property
    def times(self) -> FloatArray:
        """The interval ends [s]."""
        return np.linspace(0.0, self.duration, self.intervals + 1)

    def control_at(self, t: float) -> tuple[float, float]:
        """The planned controls at ``t`` (after the plan ends: zero, and with the
        aircraft its final trimmed thrust)."""
        k = int(np.floor(t / self.step + 1e-9))
        if k >= self.intervals or t < 0:
            return (float(self.states[-1, -1]) if self.model.flies_aircraft else 0.0), 0.0
        return float(self.controls[0, k]), float(self.controls[1, k])

    def tip(self) -> FloatArray:
        """Predicted tip ``(behind, below)`` at the interval ends, shape ``(2, N + 1)``."""
        return np.hstack([np.array(self.model.tip(self.states[:, k]))
                          for k in range(self.states.shape[1])])


def solve_plan(case: Case, model: PlanModel, warm_start: Plan | None = None,
               max_iterations: int = 3000) -> Plan:
    """Solve ``case.plan`` on ``model`` (see the module docstring); ``warm_start`` is a
    plan of the same size (primal and dual values start IPOPT there)."""
    case.require_plane("motion planning")
    settings = case.plan
    bounds = settings.bounds
    n, degree, nx = settings.intervals, settings.degree, model.nx
    started = time.perf_counter()
    # The calibrated model's B-splines make its Hessian the costly part: evaluate the
    # mapped intervals on two threads there (about 1.2x to 1.3x faster on 2 cores); the
    # cheap SX models gain nothing from threads.
    grid = transcribe(model.f, nx, 2, n, degree, settings.horizon,
                      settings.objective == "time",
                      threads=min(2, os.cpu_count() or 1) if model.name == "calibrated" else 1)
    X, U, T, step = grid.X, grid.U, grid.T, grid.step
    start = model.steady_state(case.tow.speed, case.cable.length)
    final, final_lo, final_hi, final_state = _final_conditions(case, model, X[:, n])
    g = ca.vertcat(ca.vec(grid.defects), ca.vec(grid.continuity), X[:, 0] - start, final)
    lbg = np.concatenate([np.zeros(nx * degree * n + nx * n + nx), final_lo])
    ubg = np.concatenate([np.zeros(nx * degree * n + nx * n + nx), final_hi])
    # A fixed actuator (equal bounds, e.g. a tow without a winch) has nothing to scale.
    # With the aircraft, the effort is the thrust command's departure from the start's
    # trim, over the bound's half-width.
    first = _first_input_bounds(model, bounds)
    offset = np.array([start[-1] if model.flies_aircraft else 0.0, 0.0])
    scale = (0.5 * (first[1] - first[0]) if model.flies_aircraft
             else max(abs(v) for v in first))
    u_scale = np.array([max(scale, 1e-3),
                        max(max(abs(v) for v in bounds.reel_acceleration), 1e-3)])
    effort = ca.sum2(ca.sum1(((U - offset) / u_scale) ** 2)) * step
    objective = T if T is not None else effort
    w = grid.w
    lo_x, hi_x = _state_bounds(model, bounds)
    checks = [("the start's speed", "speed", start[0]),
              ("the start's cable length", "cable_length", start[3])]
    if model.flies_aircraft:
        checks += [("the start's trimmed thrust", "thrust", start[-1]),
                   ("the target's trimmed thrust", "thrust", final_state[-1])]
    for name, key, value in checks:
        low, high = getattr(bounds, key)
        if not low <= value <= high:
            unit = {"speed": "m/s", "cable_length": "m", "thrust": "N"}[key]
            raise PlanningError(f"no plan: {name} {value:.6g} {unit} lies outside "
                                f"plan.bounds.{key} = [{low:g}, {high:g}]")
    lbw, ubw = grid.bounds(
        lo_x, hi_x, [first[0], bounds.reel_acceleration[0]],
        [first[1], bounds.reel_acceleration[1]], (1e-3 * settings.horizon, settings.horizon))
    options: dict[str, Any] = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
               "ipopt.max_iter": max_iterations, "ipopt.tol": 1e-8}
    extra: dict[str, Any] = {}
    if warm_start is not None and warm_start.solution.size == w.numel() \
            and warm_start.multipliers[1].size == g.numel():
        guess = warm_start.solution
        extra = {"lam_x0": warm_start.multipliers[0], "lam_g0": warm_start.multipliers[1]}
        options.update({"ipopt.warm_start_init_point": "yes",
                        "ipopt.warm_start_bound_push": 1e-9,
                        "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.mu_init": 1e-6})
    else:
        guess = _initial_guess(start, final_state, n, degree, 0.5 * settings.horizon,
                               T is not None, offset)
    problem: Any = {"x": w, "f": objective, "g": g}
    with quiet():  # CasADi's warnings (an actuator fixed by equal bounds: "NLP is
        # overconstrained") and IPOPT's banner are not towcable's output
        solver = ca.nlpsol("plan", "ipopt", problem, options)
        build = time.perf_counter() - started
        started = time.perf_counter()
        solution = solver(x0=guess, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, **extra)
    solve = time.perf_counter() - started
    stats = solver.stats()
    status = str(stats["return_status"])
    if not stats["success"]:
        names = ([s for _ in range(n + 1) for s in model.states]
                 + [s for _ in range(n * degree) for s in model.states]
                 + [c for _ in range(n) for c in model.inputs]
                 + (["duration"] if T is not None else []))
        last = np.array(solution["x"]).ravel()
        h_last = (float(last[-1]) if T is not None else settings.horizon) / n
        tau = np.append(0.0, ca.collocation_points(degree, "radau"))
        times = np.concatenate([np.repeat(np.arange(n + 1) * h_last, nx),
                                np.repeat((np.arange(n)[:, None] + tau[None, 1:]).ravel()
                                          * h_last, nx),
                                np.repeat(np.arange(n) * h_last, 2),
                                [np.nan] if T is not None else []])
        # A bound the start itself sits on (e.g. the deployed length at its maximum)
        # is no explanation: leave those out.
        at_start = {name for name, value, lo, hi in zip(model.states, start, lo_x, hi_x,
                                                        strict=True)
                    if abs(value - lo) < 1e-9 * max(1.0, abs(lo))
                    or abs(value - hi) < 1e-9 * max(1.0, abs(hi))}
        raise PlanningError(_explain(status, last, lbw, ubw,
                                     [("" if n in at_start else n) for n in names], times))
    sol = np.array(solution["x"]).ravel()
    states, controls, total = grid.unpack(sol, settings.horizon)
    multipliers = (np.array(solution["lam_x"]).ravel(), np.array(solution["lam_g"]).ravel())
    return Plan(model, total, states, controls, float(solution["f"]),
                int(stats["iter_count"]), build, solve, status, sol, multipliers)


def _first_input_bounds(model: PlanModel, bounds: Any) -> tuple[float, float]:
    """The aircraft's acceleration bounds [m/s^2], or with the aircraft its thrust
    command's [N]."""
    if not model.flies_aircraft:
        return bounds.aircraft_acceleration
    if bounds.thrust is None:
        raise PlanningError("a plan with the aircraft needs plan.bounds.thrust")
    return bounds.thrust


def _state_bounds(model: PlanModel, bounds: Any) -> tuple[FloatArray, FloatArray]:
    lo = [bounds.speed[0], -1.5, -1.0, bounds.cable_length[0], bounds.reel_rate[0]]
    hi = [bounds.speed[1], 1.5, 1.0, bounds.cable_length[1], bounds.reel_rate[1]]
    if "lagged_speed" in model.states:
        lo.append(bounds.speed[0])
        hi.append(bounds.speed[1])
    if model.flies_aircraft:  # the engine follows a bounded command
        low, high = _first_input_bounds(model, bounds)
        lo.append(low)
        hi.append(high)
    return np.array(lo), np.array(hi)


def _final_conditions(case: Case, model: PlanModel, x_end: Any
                      ) -> tuple[Any, FloatArray, FloatArray, FloatArray]:
    """Constraints on the final state, their bounds, and a guess of that state."""
    target = case.plan.target
    if target.tip_behind is not None and target.tip_below is not None:
        tip = np.array([target.tip_behind, target.tip_below])
        chord = float(np.hypot(*tip))
        guess = model.steady_state(case.tow.speed, min(max(chord, case.plan.bounds
                                                           .cable_length[0]),
                                                       case.plan.bounds.cable_length[1]))
        rest = [x_end[2], x_end[4], model.f(x_end, ca.DM.zeros(2))[2]]
        if "lagged_speed" in model.states:
            rest.append(x_end[5] - x_end[0])
        if model.flies_aircraft:  # the speed held: the thrust trimmed
            rest.append(model.f(x_end, ca.DM.zeros(2))[0])
        expr = ca.vertcat(model.tip(x_end) - tip, *rest)
        zeros = np.zeros(expr.numel())
        return expr, zeros, zeros, guess
    speed = target.speed if target.speed is not None else case.tow.speed
    length = target.cable_length if target.cable_length is not None else case.cable.length
    goal = model.steady_state(speed, length)
    if target.at_rest:
        expr = x_end - goal
    else:
        parts = []
        if target.speed is not None:
            parts.append(x_end[0] - speed)
        if target.cable_length is not None:
            parts += [x_end[3] - length, x_end[4]]
        expr = ca.vertcat(*parts)
    zeros = np.zeros(expr.numel())
    return expr, zeros, zeros, goal


def _initial_guess(start: FloatArray, goal: FloatArray, n: int, degree: int,
                   duration: float, free_time: bool, controls: FloatArray) -> FloatArray:
    """States on the straight line from start to goal, ``controls`` held."""
    s = np.linspace(0.0, 1.0, n + 1)
    nodes = start[None, :] + s[:, None] * (goal - start)[None, :]
    colloc = np.repeat(0.5 * (nodes[:-1] + nodes[1:]), degree, axis=0)
    parts = [nodes.ravel(), colloc.ravel(), np.tile(controls, n)]
    if free_time:
        parts.append(np.array([duration]))
    return np.concatenate(parts)


def _explain(status: str, x: FloatArray, lower: FloatArray, upper: FloatArray,
             names: list[str], times: FloatArray) -> str:
    """A one-line reason, with the bounds the last iterate presses against: which state
    or control, at which bound, and over which part of the plan (``times`` [s] of each
    variable; NaN for the duration)."""
    span = upper - lower
    free = span > 0  # a fixed variable (equal bounds) always sits on them: no reason
    scale = np.maximum(span, 1e-9)
    at_low = free & (np.abs(x - lower) < 1e-6 * scale)
    at_high = free & (np.abs(upper - x) < 1e-6 * scale)
    hits: dict[tuple[str, str, float], list[float]] = {}
    for k in np.flatnonzero(at_low | at_high):
        if not names[k]:
            continue
        side, bound = ("lower", lower[k]) if at_low[k] else ("upper", upper[k])
        hits.setdefault((names[k], side, float(bound)), []).append(float(times[k]))
    parts = []
    for (name, side, bound), when in sorted(hits.items(), key=lambda kv: -len(kv[1]))[:2]:
        kind = "control" if name.endswith(("acceleration", "command")) else (
            "duration" if name == "duration" else "state")
        finite = [t for t in when if np.isfinite(t)]
        span_text = (f" from t = {min(finite):.3g} s to {max(finite):.3g} s"
                     if finite else "")
        parts.append(f"{kind} {name} at its {side} bound {bound:g}{span_text} "
                     f"({len(when)} points)")
    binding = ", ".join(parts)
    reason = {"Infeasible_Problem_Detected": "the target cannot be reached within the "
              "bounds (IPOPT: infeasible problem)",
              "Maximum_Iterations_Exceeded": "IPOPT stopped at its iteration limit",
              "Restoration_Failed": "IPOPT could not restore feasibility: the target is "
              "probably out of reach within the bounds"}.get(status, f"IPOPT: {status}")
    return f"no plan: {reason}" + (f"; binding: {binding}" if binding else "")
