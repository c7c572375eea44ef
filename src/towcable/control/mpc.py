"""Model predictive control of the tip height, designed on a simple model, flown on any.

Every sample the controller solves, on the design model (``improved``, ``single`` or the
calibrated model: :func:`towcable.symbolic.plane.plan_model`'s equations), an optimal
control problem over a receding horizon of ``[control.mpc] horizon`` seconds, by multiple
shooting on ``intervals`` intervals (controls constant on each, ``substeps`` Runge-Kutta
steps each), and applies the first control until the next sample.

* The cost is the LQR's (:mod:`towcable.control.lqr`), per sample time: the tip error
  over ``error_scale``, the error integral over ``integral_scale`` (the integral is a
  state, advanced by the rectangle rule as the LQR's), the reel speed over its limit, the
  speed's drift when the aircraft input is used, each input over its limit, and, when
  ``input_rate_scale`` is set, the input rates.  With no constraint active and a long
  horizon the first move is the LQR's (tested).
* Hard bounds: the inputs (an input not in ``[control] inputs`` is zero), the reel speed
  and the airspeed range of ``[control.limits]``.
* State constraints, each with an exact-penalty slack so that a disturbed start never
  makes the problem infeasible: the tip's overshoot beyond the target (``max_overshoot``)
  and the design model's link tension (``min_tension``, the estimate of
  :class:`towcable.symbolic.plane.Expressions`).
* The reference is the commanded tip height as it is at the sample, over the whole
  horizon (no preview of a later step, as for the LQR), less the measured tip's offset
  from the design model's (zero on the design model), less an integral of the remaining
  error once the tip is within 10 m of the target and slower than 0.2 m/s
  (``offset_time``; outside the optimiser, so that it cannot wind up against the
  overshoot constraint, which is taken from the target itself).
* The state estimate is the LQR's: the design model's steady tow plus the measured
  deviation from the start (the chord angle and rate from the measured tip, the deployed
  length and reel speed, the airspeed; a calibrated model's lagged speed filtered from
  the measured speed).
* Warm start: the previous solution shifted by one sample, with its multipliers.  A
  failed solve applies the previous solution's next control and is counted; more than
  ``max_failed_fraction`` of the run's samples failed ends the run with
  :attr:`~towcable.simulation.result.Status.MPC_FAILED`.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.case.sections import Limits
from towcable.control.closed_loop import ControllerGaveUp, Measurement, plane_state
from towcable.control.mpc_solver import nlp_solver
from towcable.simulation.result import Status

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]
SLACK_WEIGHT = 1e3  # exact penalty per unit of constraint violation (m, or 100 N)
OFFSET_BAND = 10.0  # [m] the reference's integral shift acts within this of the target
OFFSET_RATE = 0.2  # [m/s] ... and while the tip moves slower than this (a steady error)


class MPCError(InputError):
    """An MPC that cannot be designed for this case; one line for the user."""


@dataclass(frozen=True)
class MPCDesign:
    """The NLP of one MPC, built once; :class:`TipHeightMPC` solves it every sample."""

    model: str
    nx: int  # the design model's states (the error integral is one more)
    lag: float  # calibrated schedule lag [s]; 0 without a lagged speed state
    dt: float  # shooting interval [s]
    intervals: int
    sample_time: float
    solver: Any  # casadi nlpsol
    bounds: dict[str, FloatArray]  # lbx, ubx, lbg, ubg
    tip: Any  # ca.Function x -> (behind, below)
    tension: Any  # ca.Function (x, u) -> link tension [N]
    start_tension: float  # the design model's tension estimate in the steady tow [N]
    sign: float  # direction of the step (overshoot is beyond it)
    start_state: FloatArray  # the design model's steady tow at the case's speed, length
    step: Any = None  # ca.Function (x, u) -> x after one shooting interval
    #: the stage cost's scales (:mod:`towcable.control.mpc_linear` reads them)
    scales: dict[str, Any] = field(default_factory=dict)
    #: the inputs at rest: zero, or with the aircraft the trimmed thrust [N] and zero
    rest_input: FloatArray = field(default_factory=lambda: np.zeros(2))
    #: with the aircraft, the engine's lag [s] (the last state is the thrust); else 0
    thrust_lag: float = 0.0

    @property
    def flies_aircraft(self) -> bool:
        """True if the first input is the thrust command [N] (the last state the thrust)."""
        return self.thrust_lag > 0.0


def design_mpc(case: Case, model: str | None = None,
               calibration: Calibration | None = None,
               max_iterations: int = 25) -> MPCDesign:
    """Build the MPC of ``case.control`` on ``model`` (default: ``design_model``; the
    calibrated model with ``calibration``)."""
    case.require_plane("model predictive control")
    import casadi as ca

    from towcable.symbolic.plane import model_expressions, parameter_values, plan_model

    c, m = case.control, case.control.mpc
    name = model or c.design_model
    aircraft = "thrust" in c.inputs
    plan = plan_model(case, name, calibration, aircraft=aircraft)
    nx, n = plan.nx, m.intervals
    dt = m.horizon / n
    sym: Any = ca.MX if calibration is not None else ca.SX
    x, u = sym.sym("x", nx), sym.sym("u", 2)
    values = parameter_values(case, name, calibration)
    if aircraft:  # the link's tension at the acceleration the thrust gives
        from towcable.matching.pull import pull_correction
        from towcable.symbolic.aircraft import aircraft_values, flown_acceleration

        values = {**values, **aircraft_values(case)}
        matched = pull_correction(case, name, calibration)
        u_model = ca.vertcat(flown_acceleration(x, u, values, name, calibration, matched),
                             u[1])
    else:
        u_model = u
    e = model_expressions(x, u_model, values, name, calibration)
    tension = ca.Function("tension", [x, u], [e.tension])
    f = plan.f
    h = dt / m.substeps
    xe = x
    for _ in range(m.substeps):  # classical Runge-Kutta, the controls held
        k1 = f(xe, u)
        k2 = f(xe + 0.5 * h * k1, u)
        k3 = f(xe + 0.5 * h * k2, u)
        k4 = f(xe + h * k3, u)
        xe = xe + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    step = ca.Function("step", [x, u], [xe])

    # the first input is the aircraft's acceleration, or its thrust command [N]
    used = [0 if i in ("aircraft_acceleration", "thrust") else 1 for i in c.inputs]
    lim = c.limits
    start = plan.steady_state(case.tow.speed, case.cable.length)
    rest = np.zeros(2)
    u_max = np.array([lim.aircraft_acceleration, lim.reel_acceleration])
    u_low, u_high = -u_max, u_max.copy()
    if aircraft:
        from towcable.control.lqr import input_scale

        assert case.aircraft is not None
        rest[0] = float(plan.trim(start))
        u_max[0] = input_scale(case, "thrust")
        u_low[0], u_high[0] = case.aircraft.thrust
    error_scale = m.error_scale or c.error_scale
    weight = dt / c.sample_time  # the LQR's cost is per sample
    # the LQR weighs the model's length rate (1 + p2) dL/dt; the calibrated model's
    # length state is the deployed length itself
    length_scale = 1.0 + values["p2"] if "p2" in values else 1.0
    sign = -1.0 if c.tip_below_step < 0 else 1.0

    X = sym.sym("X", nx + 1, n + 1)  # the design model's states and the error integral
    U = sym.sym("U", 2, n)
    S = sym.sym("S", 2, n + 1)  # slacks of the overshoot and tension constraints
    # start state, reference per node, last input, the target the overshoot is taken from
    P = sym.sym("P", nx + 1 + (n + 1) + 2 + 1)
    x0, refs = P[:nx + 1], P[nx + 1:nx + 2 + n]
    u_last, target = P[nx + 2 + n:nx + 4 + n], P[nx + 4 + n]
    cost: Any = 0
    g = [X[:, 0] - x0]
    lbg, ubg = [np.zeros(nx + 1)], [np.zeros(nx + 1)]
    previous = u_last
    for k in range(n + 1):
        xk, integral = X[:nx, k], X[nx, k]
        below = plan.tip(xk)[1]
        stage = ((below - refs[k]) / error_scale) ** 2
        if m.integral_scale is not None:
            stage += (integral / m.integral_scale) ** 2
        stage += (length_scale * xk[4] / lim.reel_rate) ** 2
        if 0 in used:
            stage += ((xk[0] - case.tow.speed) / 2.0) ** 2
        if k < n:
            uk = U[:, k]
            stage += ca.sumsqr((uk - rest) / u_max)
            if m.input_rate_scale is not None:
                rate = (uk - previous) / c.sample_time / np.array(m.input_rate_scale)
                stage += ca.sumsqr(rate)
            previous = uk
            g.append(X[:, k + 1] - ca.vertcat(step(xk, uk),
                                              integral + dt * (below - refs[k])))
            lbg.append(np.zeros(nx + 1))
            ubg.append(np.zeros(nx + 1))
        cost += weight * stage + SLACK_WEIGHT * (S[0, k] + S[1, k])
        if m.max_overshoot is not None and k > 0:
            g.append(sign * (below - target) - S[0, k])
            lbg.append(np.array([-np.inf]))
            ubg.append(np.array([m.max_overshoot]))
        if m.min_tension is not None and k < n:
            # in units of 100 N, so that one slack weight fits both constraints
            g.append((tension(xk, U[:, k]) - m.min_tension) / 100.0 + S[1, k])
            lbg.append(np.zeros(1))
            ubg.append(np.array([np.inf]))
    w = ca.vertcat(ca.vec(X), ca.vec(U), ca.vec(S))
    lo_x = np.full((nx + 1, n + 1), -np.inf)
    hi_x = np.full((nx + 1, n + 1), np.inf)
    lo_x[0, 1:], hi_x[0, 1:] = lim.speed
    lo_x[4, 1:], hi_x[4, 1:] = -lim.reel_rate, lim.reel_rate
    lo_u = np.zeros((2, n))
    hi_u = np.zeros((2, n))
    lo_u[0] = hi_u[0] = rest[0]  # an input not used stays at rest
    for j in used:
        lo_u[j], hi_u[j] = u_low[j], u_high[j]
    bounds = {"lbx": np.concatenate([lo_x.ravel(order="F"), lo_u.ravel(order="F"),
                                     np.zeros(2 * (n + 1))]),
              "ubx": np.concatenate([hi_x.ravel(order="F"), hi_u.ravel(order="F"),
                                     np.full(2 * (n + 1), np.inf)]),
              "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg)}
    start_tension = float(tension(start, rest))
    if m.min_tension is not None and start_tension < m.min_tension:
        raise MPCError(f"control.mpc.min_tension = {m.min_tension:g} N: the design "
                       f"model's tension in the steady tow is {start_tension:.0f} N, below "
                       "it; the constraint is infeasible from the start")
    problem = {"x": w, "f": cost, "g": ca.vertcat(*g), "p": P}
    solver = nlp_solver(ca, problem, m.solver, max_iterations, jit=calibration is not None)
    scales = {"error": error_scale, "integral": m.integral_scale, "weight": weight,
              "reel_rate": lim.reel_rate / length_scale, "speed": 2.0 if 0 in used else None,
              "inputs": tuple(used), "input_limits": u_max[used],
              "input_rates": None if m.input_rate_scale is None
              else np.array(m.input_rate_scale)[used] * c.sample_time,
              # as the linear models name them (the command is the thrust's)
              "input_names": ("thrust", "reel_acceleration") if aircraft
              else ("aircraft_acceleration", "reel_acceleration")}
    return MPCDesign(plan.name, nx, plan.lag, dt, n, c.sample_time, solver, bounds,
                     plan.tip, tension, start_tension, sign, np.asarray(start, dtype=float),
                     step, scales, rest, plan.thrust_lag)


@dataclass
class TipHeightMPC:
    """The controller of an :class:`MPCDesign`: call it with a :class:`Measurement`.

    ``samples`` is the number of samples of the run, for the failure budget."""

    design: MPCDesign
    step: float  # [m]
    step_time: float  # [s]
    limits: Limits = field(default_factory=Limits)
    samples: int = 0
    max_failed_fraction: float = 0.05
    solve_times: list[float] = field(default_factory=list, init=False)
    failed_solves: int = field(default=0, init=False)
    predictions: list[tuple[FloatArray, FloatArray, FloatArray]] = field(
        default_factory=list, init=False)
    keep_predictions: bool = False
    warm_multipliers: bool = True  # False: each solve starts its duals afresh
    offset_time: float | None = 20.0  # [s] ([control.mpc] offset_time)
    _start_below: float = field(default=0.0, init=False)
    _integral: float = field(default=0.0, init=False)
    _offset: float = field(default=0.0, init=False)  # the reference's integral shift [m]
    _measured_start: FloatArray | None = field(default=None, init=False)
    _lagged: float = field(default=0.0, init=False)
    _guess: FloatArray | None = field(default=None, init=False)
    _multipliers: tuple[FloatArray, FloatArray] | None = field(default=None, init=False)
    _last: FloatArray | None = field(default=None, init=False)
    _plan: FloatArray | None = field(default=None, init=False)  # (2, N) controls
    _thrust: float | None = field(default=None, init=False)  # the thrust estimate [N]

    def reference(self, t: float) -> float:
        """The commanded tip_below at ``t`` [m] (after the first call)."""
        return self._start_below + (self.step if t >= self.step_time else 0.0)

    def estimate(self, m: Measurement) -> FloatArray:
        """The design model's state from a measurement (the LQR's estimate; with the
        aircraft, the thrust is the engine's lag run on the commands it gave)."""
        d = self.design
        x = plane_state(m, self._lagged if d.lag > 0 else None)
        if not d.flies_aircraft:
            return x
        if self._thrust is None:
            self._thrust = float(d.rest_input[0])
        return np.append(x, self._thrust)

    def __call__(self, m: Measurement) -> tuple[float, float]:
        d = self.design
        if self._measured_start is None:
            self._lagged = m.speed
        measured = self.estimate(m)
        if self._measured_start is None:
            self._start_below = m.tip_below
            self._measured_start = measured
        # As the LQR: the design model's own steady tow plus the measured deviation from
        # the start, so that a model whose steady angle differs from the cable's chord
        # (single: 12 deg against 46 deg) is not started off its equilibrium.
        x = d.start_state + (measured - self._measured_start)
        # Offset-free: the measured tip less the design model's, held over the horizon,
        # moves the reference into the model's coordinates (zero on the design model).
        bias = m.tip_below - float(d.tip(x)[1])
        # The reference as it is now, over the whole horizon: no preview of a later
        # step (the LQR has none either).
        target = self.reference(m.t) - bias
        refs = np.full(d.intervals + 1, target - self._offset)
        if self._last is None:
            self._last = d.rest_input.copy()
        p = np.concatenate([x, [self._integral], refs, self._last, [target]])
        started = time.perf_counter()
        kwargs: dict[str, Any] = {"x0": self._shifted(x), "p": p, **d.bounds}
        if self._multipliers is not None and self.warm_multipliers:
            kwargs["lam_x0"], kwargs["lam_g0"] = self._multipliers
        solution = d.solver(**kwargs)
        self.solve_times.append(time.perf_counter() - started)
        n, nx = d.intervals, d.nx + 1
        w = np.array(solution["x"]).ravel()
        if self._usable(solution, w):
            self._guess = w
            self._multipliers = (np.array(solution["lam_x"]).ravel(),
                                 np.array(solution["lam_g"]).ravel())
            self._plan = w[nx * (n + 1): nx * (n + 1) + 2 * n].reshape(n, 2).T
            u = self._plan[:, 0]
            if self.keep_predictions:  # states, controls and references of the plan
                self.predictions.append((w[: nx * (n + 1)].reshape(n + 1, nx).T,
                                         self._plan.copy(), np.full(n + 1, target)))
        else:
            self.failed_solves += 1
            budget = self.max_failed_fraction * max(self.samples, len(self.solve_times))
            if self.failed_solves > budget:
                raise ControllerGaveUp(Status.MPC_FAILED, (
                    f"MPC: {self.failed_solves} of {len(self.solve_times)} solves failed "
                    f"(more than {self.max_failed_fraction:.0%} of the run's samples); "
                    f"last: {d.solver.stats()['return_status']}"))
            # the previous solution's next control, then its last
            u = self._plan[:, min(1, self._plan.shape[1] - 1)] if self._plan is not None \
                else d.rest_input
            self._multipliers = None
        self._last = np.array(u, dtype=float)
        error = m.tip_below - self.reference(m.t)
        self._integral += d.sample_time * error
        if (self.offset_time is not None and abs(error) < OFFSET_BAND
                and abs(m.tip_below_rate) < OFFSET_RATE):
            # integral action outside the optimiser (no windup in its cost): the design
            # model's remaining steady error is removed over offset_time
            self._offset += d.sample_time * error / self.offset_time
        if d.lag > 0:
            self._lagged += d.sample_time * (m.speed - self._lagged) / d.lag
        if d.flies_aircraft and self._thrust is not None:  # the lag on the held command
            given = float(u[0])
            self._thrust = given + (self._thrust - given) * np.exp(-d.sample_time
                                                                    / d.thrust_lag)
        return float(u[0]), float(u[1])

    def _usable(self, solution: Any, w: FloatArray) -> bool:
        """A converged solve; or SQP's stop on a vanishing step (a warm start already at
        the optimum) or at its iteration limit (real-time: a feasible, not yet optimal
        iterate), whose constraints hold to 1e-6."""
        stats = self.design.solver.stats()
        if not np.all(np.isfinite(w)):
            return False
        if stats["success"]:
            return True
        if stats["return_status"] not in ("Search_Direction_Becomes_Too_Small",
                                          "Maximum_Iterations_Exceeded"):
            return False
        g = np.array(solution["g"]).ravel()
        b = self.design.bounds
        return bool(np.all(g >= b["lbg"] - 1e-6) and np.all(g <= b["ubg"] + 1e-6))

    def _shifted(self, x: FloatArray) -> FloatArray:
        """The previous solution moved on by one sample (interpolated on its grid), the
        new start state in front; the steady start before the first solve."""
        d = self.design
        n, nx = d.intervals, d.nx + 1
        if self._guess is None:
            states = np.tile(np.append(x, self._integral)[:, None], (1, n + 1))
            return np.concatenate([states.ravel(order="F"), np.tile(d.rest_input, n),
                                   np.zeros(2 * (n + 1))])
        w = self._guess
        states = w[: nx * (n + 1)].reshape(n + 1, nx).T
        controls = w[nx * (n + 1): nx * (n + 1) + 2 * n].reshape(n, 2).T
        grid = np.arange(n + 1) * d.dt
        later = np.minimum(grid + d.sample_time, grid[-1])
        moved = np.vstack([np.interp(later, grid, row) for row in states])
        moved[:, 0] = np.append(x, self._integral)
        index = np.minimum(np.floor(later[:-1] / d.dt).astype(int), n - 1)
        return np.concatenate([moved.ravel(order="F"), controls[:, index].ravel(order="F"),
                               np.zeros(2 * (n + 1))])

    def statistics(self) -> dict[str, Any]:
        """Solve times and failures over the run so far."""
        times = self.solve_times or [float("nan")]
        return {"controller": "mpc", "solves": len(self.solve_times),
                "solve_time_median_s": statistics.median(times),
                "solve_time_max_s": max(times), "failed_solves": self.failed_solves}
