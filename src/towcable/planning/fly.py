"""A plan flown on the models: replayed open loop, and tracked by a time-varying LQR.

The plan's controls are constant over its intervals, so flying it with the closed-loop
simulator at the plan's step replays it exactly (zero-order hold on the same grid).  The
tracking controller linearises the design model along the plan (CasADi Jacobians,
zero-order-hold discretisation), runs the Riccati recursion backwards from the infinite
horizon gain at the target, and commands ``u_plan(t) - K_k (x - x_plan(t))`` with the
state estimated from the measurement as the tip-height LQR does; after the plan it holds
the target with the final gain.  Weights: 3 m on the tip (through the tip's Jacobian),
and a light hold, 0.1 of Bryson's (1 m/s of speed, 0.01 rad and 0.01 rad/s of angle and
rate, 5 m of length, 1 m/s of reel speed), on the states; the input limits.  (Chosen
over a small grid: weighting the plan's angle instead lets the cable's tip, which the
simple model only approximates, drift from the plan.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.sections import Limits
from towcable.control.closed_loop import Measurement, plane_state, simulate_closed_loop
from towcable.control.lqr import time_varying_lqr, zero_order_hold
from towcable.planning.ocp import Plan
from towcable.simulation.result import Result

FloatArray = NDArray[np.float64]
#: The light hold's Bryson scales of each state [SI].
STATE_SCALES = {"speed": 1.0, "theta": 0.01, "theta_rate": 0.01, "cable_length": 5.0,
                "reel_rate": 1.0, "lagged_speed": 1.0, "thrust": 1000.0}
TIP_SCALE = 3.0  # m
#: With the aircraft, the Bryson scale of the speed error's integral [m]
SPEED_INTEGRAL = 2.0


#: The tracking LQR's limit on an actuator the plan's bounds fix (equal bounds, e.g.
#: ``reel_rate = [0.0, 0.0]``): its weight then holds the command there, and the
#: saturation clips anything left.
FIXED = 1e-9


def limits_of(case: Case) -> Limits:
    """The tracking LQR's limits from the plan's bounds; an actuator they fix (a reel
    held by a zero reel-rate range, or a zero acceleration range) is held fixed."""
    b = case.plan.bounds
    reel_rate = max(abs(v) for v in b.reel_rate)
    reel = max(abs(v) for v in b.reel_acceleration) if reel_rate > 0 else 0.0
    return Limits(aircraft_acceleration=max(FIXED, *(abs(v) for v in b.aircraft_acceleration)),
                  reel_acceleration=max(FIXED, reel), reel_rate=max(FIXED, reel_rate),
                  speed=b.speed)


def input_scales(case: Case, plan: Plan) -> FloatArray:
    """The tracking LQR's input scales: the limits of :func:`limits_of`, and with the
    aircraft half the thrust bound's width [N] in place of the acceleration's."""
    limits = limits_of(case)
    thrust = case.plan.bounds.thrust
    if plan.model.flies_aircraft and thrust is not None:
        return np.array([max(0.5 * (thrust[1] - thrust[0]), FIXED),
                         limits.reel_acceleration])
    return np.array([limits.aircraft_acceleration, limits.reel_acceleration])


def tracking_gains(plan: Plan, scales: FloatArray) -> FloatArray:
    """Gains ``K_k`` (N + 1, 2, nx) of the time-varying LQR along ``plan``, weighing
    the inputs by ``scales`` (:func:`input_scales`); with the aircraft (N + 1, 2, nx + 1),
    the last column on the speed error's integral (module docstring)."""
    model = plan.model
    x = ca.MX.sym("x", model.nx)
    u = ca.MX.sym("u", 2)
    rates = model.f(x, u)
    jac = ca.Function("plan_jacobians", [x, u], [ca.jacobian(rates, x), ca.jacobian(rates, u),
                                                  ca.jacobian(model.tip(x), x)])
    base = np.diag([1.0 / STATE_SCALES[name] ** 2 for name in model.states])
    r = np.diag(1.0 / np.asarray(scales, dtype=float) ** 2)

    integral = model.flies_aircraft

    def stage(k: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        uk = np.array(plan.control_at(k * plan.step))
        a, b, c = (np.array(m) for m in jac(plan.states[:, k], uk))
        # The tip, not the model's angle, is what must follow the plan: TIP_SCALE on the
        # tip, and a light hold (0.1 of the Bryson scales) on the states themselves.
        q = c.T @ c / TIP_SCALE**2 + 0.1 * base
        if integral:  # z' = V - V_plan: the design model's trimmed thrust is not the truth's
            a = np.block([[a, np.zeros((model.nx, 1))],
                          [np.eye(1, model.nx), np.zeros((1, 1))]])
            b = np.vstack([b, np.zeros((1, 2))])
            q = np.block([[q, np.zeros((model.nx, 1))],
                          [np.zeros((1, model.nx)), np.full((1, 1), 1.0 / SPEED_INTEGRAL**2)]])
        return (*zero_order_hold(a, b, plan.step), q)

    gains, terminal = time_varying_lqr([stage(k) for k in range(plan.intervals)],
                                       stage(plan.intervals), r)
    return np.concatenate([gains, terminal[None]])


@dataclass
class OpenLoop:
    """The plan's controls, replayed."""

    plan: Plan

    def __call__(self, m: Measurement) -> tuple[float, float]:
        return self.plan.control_at(m.t)


@dataclass
class TrackingLQR:
    """``u_plan(t) - K_k (x - x_plan(t))`` along the plan, then the final gain.

    With the aircraft the first command is the thrust [N], clipped to ``thrust_bounds``;
    the state's thrust is the engine's lag run on the commands given (as the lagged
    speed is the schedule's lag run on the measured speed): neither is measured."""

    plan: Plan
    gains: FloatArray
    thrust_bounds: tuple[float, float] | None = None
    _lagged: float | None = field(default=None, init=False)
    _thrust: float | None = field(default=None, init=False)
    _speed_integral: float = field(default=0.0, init=False)

    def __call__(self, m: Measurement) -> tuple[float, float]:
        model = self.plan.model
        lag = model.lag
        if lag > 0:
            if self._lagged is None:
                self._lagged = m.speed
        x = plane_state(m, self._lagged if lag > 0 else None)
        k = min(math.floor(m.t / self.plan.step + 1e-9), self.plan.intervals)
        state = x
        if model.flies_aircraft:
            if self._thrust is None:
                self._thrust = float(self.plan.states[-1, 0])  # the trim it starts in
            state = np.append(x, self._thrust)
        error = state - self.plan.states[:, k]
        if model.flies_aircraft:
            error = np.append(error, self._speed_integral)
            self._speed_integral += (m.speed - self.plan.states[0, k]) * self.plan.step
        feedforward = np.array(self.plan.control_at(m.t))
        command = feedforward - self.gains[k] @ error
        if lag > 0 and self._lagged is not None:  # the schedule's lag filter, exactly
            self._lagged = m.speed + (self._lagged - m.speed) * math.exp(
                -self.plan.step / lag)
        if model.flies_aircraft and self._thrust is not None:
            if self.thrust_bounds is not None:
                command[0] = min(max(command[0], self.thrust_bounds[0]),
                                 self.thrust_bounds[1])
            self._thrust = command[0] + (self._thrust - command[0]) * math.exp(
                -self.plan.step / model.thrust_lag)  # the engine's lag, exactly
        return float(command[0]), float(command[1])


def fly(plan: Plan, system: Any, controller: Any, case: Case) -> Result:
    """Fly ``system`` under ``controller`` for the plan and ``case.plan.settle`` after."""
    return simulate_closed_loop(system, controller, plan.duration + case.plan.settle,
                                plan.step, limits_of(case))


def target_tip(case: Case) -> FloatArray:
    """Where the tip must end: the given point, or the multi-link cable's steady tip at the
    target speed and length (the truth's, not the design model's)."""
    from towcable.statics.equilibria import multi_link_equilibrium

    t = case.plan.target
    if t.tip_behind is not None and t.tip_below is not None:
        return np.array([t.tip_behind, t.tip_below])
    speed = t.speed if t.speed is not None else case.tow.speed
    length = t.cable_length if t.cable_length is not None else case.cable.length
    eq = multi_link_equilibrium(case.updated({"cable": {"length": length}}), speed)
    return np.array([eq.tip_behind, eq.tip_below])


def tip_errors(result: Result, target: FloatArray) -> FloatArray:
    """The tip's distance from the target over a flight [m]."""
    return np.hypot(result.tip_behind - target[0], result.tip_below - target[1])


def settle_time(result: Result, target: FloatArray, band: float = 1.0) -> float | None:
    """The time after which the tip stays within ``band`` metres of the target."""
    outside = np.flatnonzero(tip_errors(result, target) >= band)
    if outside.size == 0:
        return 0.0
    if outside[-1] == result.t.size - 1:
        return None
    return float(result.t[outside[-1] + 1])
