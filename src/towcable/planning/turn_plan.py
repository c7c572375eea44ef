"""Turn entries planned on the turn-matched pendulum (CasADi and IPOPT), flown on the cable.

The plan starts at rest in the design model's straight tow and ends at rest on its
steady orbit of the target turn radius (``theta_rate = phi_rate = 0`` at the orbit's
angles, the orbit's turn rate, the reel at rest).  The design model is the spherical
pendulum turn-matched to the cable's target orbit (:mod:`towcable.matching.orbit`),
as a CasADi function (:mod:`towcable.symbolic.pendulum_3d`).  Radau collocation of degree
``d`` on ``N`` intervals (the plane planner's, :mod:`towcable.planning.ocp`), the
controls (aircraft and reel acceleration, turn acceleration) constant per interval.

Objectives: minimum time ``T`` (``T <= horizon``), or minimum swing
``integral (theta_rate^2 + phi_rate^2) dt`` over ``T = horizon`` [rad^2/s] (the
controls' effort adds ``1e-3`` of its scaled square so that the plan is unique).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Literal

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.console import quiet
from towcable.case.sections import PlanBounds
from towcable.control.closed_loop import chord_state
from towcable.control.lqr import time_varying_lqr, zero_order_hold
from towcable.matching.orbit import orbit_match
from towcable.planning.collocation import transcribe
from towcable.planning.ocp import PlanningError
from towcable.symbolic.pendulum_3d import STATES, TurnModel, turn_model
from towcable.symbolic.rest import rest_state
from towcable.systems.pendulum_3d import PendulumParameters

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TurnPlan:
    """A solved turn entry on the design model."""

    model: TurnModel
    duration: float  # [s]
    states: FloatArray  # (8, N + 1) at the interval ends
    controls: FloatArray  # (3, N), constant over each interval
    target: FloatArray  # the orbit's state
    iterations: int
    solve_time: float  # [s]
    status: str

    @property
    def intervals(self) -> int:
        """The number of collocation intervals."""
        return self.controls.shape[1]

    def turn_rate(self, t: float) -> float:
        """The planned turn rate at ``t`` [rad/s] (exact: linear over each interval;
        the target's after the plan)."""
        times = np.linspace(0.0, self.duration, self.intervals + 1)
        return float(np.interp(t, times, self.states[7]))

    def accelerations(self, t: float) -> tuple[float, float]:
        """The planned aircraft and reel accelerations at ``t`` (zero after the plan)."""
        k = math.floor(t / (self.duration / self.intervals) + 1e-9)
        if k < 0 or k >= self.intervals:
            return 0.0, 0.0
        return float(self.controls[0, k]), float(self.controls[1, k])


def _rest(model: TurnModel, speed: float, length: float, omega: float,
          guess: tuple[float, float]) -> FloatArray:
    """The model's state at rest at turn rate ``omega``: Newton on the angular
    accelerations in ``(theta, phi)``, continued from ``guess``."""
    theta, phi = guess
    x = rest_state(model.f, np.array([speed, theta, 0.0, phi, 0.0, length, 0.0, omega]),
                   unknowns=[1, 3], equations=[2, 4], inputs=np.zeros(3), iterations=50)
    phi = float(x[3])
    f = np.array(model.f(x, np.zeros(3))).ravel()[[2, 4]]
    if not (np.all(np.isfinite(f)) and np.max(np.abs(f)) < 1e-9 and abs(phi) < 1.4):
        raise PlanningError(f"no plan: the design model has no steady orbit at turn rate "
                            f"{math.degrees(omega):.4g} deg/s (Newton from the straight tow "
                            "did not converge)")
    return x


def plan_turn(case: Case, turn_radius: float, objective: Literal["time", "swing"] = "time",
              horizon: float = 120.0, intervals: int = 40, degree: int = 3,
              bounds: PlanBounds | None = None, start_radius: float | None = None,
              parameters: PendulumParameters | None = None, name: str = "improved",
              expanded: bool = False) -> TurnPlan:
    """The turn entry onto the steady orbit of ``turn_radius`` [m] (positive left) at
    the case's speed and length, from the straight tow or from the orbit of
    ``start_radius`` (see the module docstring).  ``parameters`` are the design model's
    (default: turn-matched to the target orbit; a turn calibration's, named ``name``).
    ``expanded`` builds the whole NLP in SX instead (slower to build and to solve; kept
    for the benchmark's comparison).

    Raises
    ------
    PlanningError
        The start's or the target's turn rate lies outside the bounds, or IPOPT finds no
        plan.
    """
    lim = bounds or PlanBounds()
    target_case = case.updated({"tow": {"path": "circle", "turn_radius": turn_radius,
                                        "payload_radius": None, "payload_depth": None}})
    model = turn_model(case, parameters if parameters is not None
                       else orbit_match(target_case).parameters, name)
    speed, length = case.tow.speed, case.cable.length
    omega = speed / turn_radius
    omega0 = speed / start_radius if start_radius else 0.0
    low, high = (math.radians(v) for v in lim.turn_rate)
    for name, rate in (("start", omega0), ("target", omega)):
        if not low <= rate <= high:
            raise PlanningError(f"no plan: the {name}'s turn rate {math.degrees(rate):.4g} "
                                f"deg/s lies outside plan.bounds.turn_rate = "
                                f"[{lim.turn_rate[0]:g}, {lim.turn_rate[1]:g}] deg/s")
    for name, key, value in (("speed", "speed", speed), ("cable length", "cable_length",
                                                         length)):
        lo_b, hi_b = getattr(lim, key)
        if not lo_b <= value <= hi_b:
            raise PlanningError(f"no plan: the start's {name} {value:g} lies outside "
                                f"plan.bounds.{key} = [{lo_b:g}, {hi_b:g}]")

    def continued(rate: float) -> FloatArray:  # at rest, continued from the straight tow
        state = _rest(model, speed, length, 0.0, (0.3, 0.0))
        for fraction in np.linspace(0.1, 1.0, 10):
            state = _rest(model, speed, length, fraction * rate, (state[1], state[3]))
        return state

    start = continued(omega0)
    goal = continued(omega)
    started = time.perf_counter()
    n, nx, nu = intervals, len(STATES), 3
    # One interval in SX (cheap to evaluate), mapped over the grid in MX: CasADi then
    # differentiates one interval, not the whole grid's expanded graph (with a turn
    # calibration's schedule this halves the solve, building included)
    grid = transcribe(model.f, nx, nu, n, degree, horizon, objective == "time",
                      inner=ca.SX, outer=ca.SX if expanded else ca.MX,
                      integrand=lambda x: x[2] ** 2 + x[4] ** 2)  # the swing rates
    X, U, T, step = grid.X, grid.U, grid.T, grid.step
    g = ca.vertcat(ca.vec(grid.defects), ca.vec(grid.continuity), X[:, 0] - start,
                  X[:, n] - goal)
    zeros = np.zeros(g.numel())
    scale = np.array([max(abs(v) for v in b) or 1.0 for b in (
        lim.aircraft_acceleration, lim.reel_acceleration,
        tuple(math.radians(v) for v in lim.turn_acceleration))])
    effort = ca.sum2(ca.sum1((U / scale) ** 2)) * step
    f_obj = T if T is not None else ca.sum2(grid.integrals) + 1e-3 * effort
    w = grid.w
    lo_x = np.array([lim.speed[0], -1.5, -1.0, -1.4, -1.0, lim.cable_length[0],
                     lim.reel_rate[0], low])
    hi_x = np.array([lim.speed[1], 1.5, 1.0, 1.4, 1.0, lim.cable_length[1],
                     lim.reel_rate[1], high])
    lo_u = [lim.aircraft_acceleration[0], lim.reel_acceleration[0],
            math.radians(lim.turn_acceleration[0])]
    hi_u = [lim.aircraft_acceleration[1], lim.reel_acceleration[1],
            math.radians(lim.turn_acceleration[1])]
    lbw, ubw = grid.bounds(lo_x, hi_x, lo_u, hi_u, (1.0, horizon))
    s = np.linspace(0.0, 1.0, n + 1)
    nodes = start[None, :] + s[:, None] * (goal - start)[None, :]
    guess = np.concatenate([nodes.ravel(),
                            np.repeat(0.5 * (nodes[:-1] + nodes[1:]), degree, axis=0).ravel(),
                            np.zeros(nu * n), [0.5 * horizon] if T is not None else []])
    with quiet():  # CasADi's warnings and IPOPT's banner are not towcable's output
        solver = ca.nlpsol("turn", "ipopt", {"x": w, "f": f_obj, "g": g},
                           {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                            "ipopt.max_iter": 3000, "ipopt.tol": 1e-8})
        solution = solver(x0=guess, lbx=lbw, ubx=ubw, lbg=zeros, ubg=zeros)
    solve = time.perf_counter() - started
    stats = solver.stats()
    if not stats["success"]:
        raise PlanningError(f"no plan: IPOPT: {stats['return_status']}")
    states, controls, total = grid.unpack(np.array(solution["x"]).ravel(), horizon)
    return TurnPlan(model, total, states, controls, goal, int(stats["iter_count"]), solve,
                    str(stats["return_status"]))


#: Bryson scales of the tracking LQR: tip 5 m (as angles over the chord), rates, speed,
#: length and turn rate; inputs at their bounds.
TRACK_TIP = 5.0


def tracking_gains(plan: TurnPlan, sample_time: float, bounds: PlanBounds | None = None
                   ) -> tuple[FloatArray, FloatArray]:
    """Time-varying discrete LQR gains along ``plan`` (one per sample, backward Riccati
    from the target orbit's infinite-horizon solution), and that terminal gain: the
    design model linearised (CasADi Jacobians) at the plan's state and controls at each
    sample, discretised by a matrix exponential (zero-order hold)."""
    lim = bounds or PlanBounds()
    model = plan.model
    x, u = ca.SX.sym("x", 8), ca.SX.sym("u", 3)
    dx = model.f(x, u)
    jac = ca.Function("linear", [x, u], [ca.jacobian(dx, x), ca.jacobian(dx, u)])
    chord = plan.target[5] * (1.0 + model.parameters.p2)
    angle = TRACK_TIP / chord
    q = np.diag([1.0 / 2.0**2, 1.0 / angle**2, 1.0 / (0.1 * angle) ** 2, 1.0 / angle**2,
                 1.0 / (0.1 * angle) ** 2, 1.0 / 5.0**2, 1.0 / 1.0**2,
                 1.0 / math.radians(0.5) ** 2])
    scale = [max(abs(v) for v in lim.aircraft_acceleration) or 1e-3,
             max(abs(v) for v in lim.reel_acceleration) or 1e-3,
             math.radians(max(abs(v) for v in lim.turn_acceleration))]
    r = np.diag([1.0 / s**2 for s in scale])

    def stage(xk: FloatArray, uk: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        a, b = (np.array(m) for m in jac(xk, uk))
        return (*zero_order_hold(a, b, sample_time), q)

    steps = max(1, round(plan.duration / sample_time))
    times = np.linspace(0.0, plan.duration, plan.intervals + 1)
    stages = []
    for k in range(steps):
        t = (k + 0.5) * sample_time
        xk = np.array([np.interp(t, times, row) for row in plan.states])
        uk = plan.controls[:, min(int(t / (plan.duration / plan.intervals)), plan.intervals - 1)]
        stages.append(stage(xk, uk))
    return time_varying_lqr(stages, stage(plan.target, np.zeros(3)), r)


class TurnTracker:
    """Flies ``plan`` with its tracking LQR (:func:`tracking_gains`), then holds the
    target orbit with the terminal gain; the design model's state comes from the
    measured chord (as the orbit-holding LQR's)."""

    def __init__(self, plan: TurnPlan, sample_time: float, bounds: PlanBounds | None = None,
                 closed: bool = True) -> None:
        self.plan, self.ts, self.closed = plan, sample_time, closed
        self.bounds = bounds or PlanBounds()
        self.gains, self.terminal = tracking_gains(plan, sample_time, self.bounds) \
            if closed else (np.zeros((1, 3, 8)), np.zeros((3, 8)))
        self.turn = float(plan.states[7, 0])
        self._times = np.linspace(0.0, plan.duration, plan.intervals + 1)

    def reference(self, t: float) -> tuple[FloatArray, FloatArray]:
        """The plan's state and controls at ``t`` (the target at rest after it)."""
        if t >= self.plan.duration:
            return self.plan.target, np.zeros(3)
        x = np.array([np.interp(t, self._times, row) for row in self.plan.states])
        k = min(int(t / (self.plan.duration / self.plan.intervals)), self.plan.intervals - 1)
        return x, self.plan.controls[:, k]

    def __call__(self, m: Any) -> tuple[float, float, float]:
        x_ref, u_ref = self.reference(m.t)
        command = u_ref.copy()
        if self.closed:
            x = np.append(chord_state(m), self.turn)
            k = int(m.t / self.ts + 1e-9)
            gain = self.gains[k] if k < self.gains.shape[0] else self.terminal
            command = command - gain @ (x - x_ref)
        # the turn rate integrates the turn acceleration over the hold
        self.turn = self.turn + self.ts * float(command[2])
        low, high = (math.radians(v) for v in self.bounds.turn_rate)
        self.turn = min(max(self.turn, low), high)
        return float(command[0]), float(command[1]), self.turn
