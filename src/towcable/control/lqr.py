"""A tip-height LQR designed on a simple model and flown on the multi-link "truth".

Design (:func:`design`): the design model (``improved`` or ``single``, optionally the
calibrated one) is linearised at the case's steady tow; the states the chosen inputs
cannot move are dropped (with the reel alone, the speed; without the reel, its length
and rate); an integrator of the
tip_below error is appended; the plant is discretised with a zero-order hold at the
sample time, the integrator by the rectangle rule; and the gain comes from python-control's
``dlqr`` with Bryson-style weights: ``Q = C_y^T C_y / e^2`` on the tip error, ``1 / s^2`` on
the error integral, ``1 / r_max^2`` on the reel rate and ``1 / u_max^2`` on each input
(``e`` = ``error_scale``, ``s`` = ``integral_scale``, limits from ``[control.limits]``).

The controller (:class:`TipHeightLQR`) works in deviations from the steady tow it starts
in: its state estimate comes from the measurement (chord angle and rate from the tip,
the model's length ``(1 + p2) L`` from the deployed length), and its set point moves by
the design model's linear steady state for the commanded step, so the same controller
can fly any model, its own (the prediction) or the multi-link one (the truth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.case.sections import Limits
from towcable.control.closed_loop import Measurement, chord_angle
from towcable.control.linear_model import LinearModel
from towcable.control.linearize import linearize

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]


class DesignError(InputError):
    """An LQR design that cannot be used (not stabilisable, unstable loop)."""


@dataclass(frozen=True)
class Design:
    """A discrete LQR with integral action on the tip_below error."""

    model: str
    linear: LinearModel
    keep: tuple[int, ...]  # indices of the linear model's states kept
    inputs: tuple[int, ...]  # indices of the inputs used
    gain: FloatArray  # (n_inputs, n_kept + 1)
    sample_time: float
    set_point_shift: FloatArray  # state change per metre of tip_below step
    length_scale: float  # 1 + p2 of the design model
    closed_loop_poles: NDArray[np.complex128]

    def gains(self) -> dict[str, Any]:
        """The gains by input and state (``summary.json``'s ``gains``)."""
        names = [self.linear.states[i] for i in self.keep] + ["tip_below_error_integral"]
        return {self.linear.inputs[j]: dict(zip(names, map(float, self.gain[r]), strict=True))
                for r, j in enumerate(self.inputs)}


def design(case: Case, model: str | None = None,
           calibration: Calibration | None = None) -> Design:
    """The LQR of ``case.control`` on ``model`` (default ``case.control.design_model``);
    with ``thrust`` among its inputs, on the model with the tow aircraft in the loop
    (``linearize --aircraft``)."""
    case.require_plane("control design")
    name = model or case.control.design_model
    lm = linearize(case, name, calibration=calibration,
                   aircraft="thrust" in case.control.inputs)
    return design_on(case, lm, 1.0 if calibration is not None
                     else lm.operating_point.state[3] / case.cable.length)


def design_on(case: Case, lm: LinearModel, length_scale: float = 1.0) -> Design:
    """The LQR of ``case.control`` on the linear model ``lm`` (any plane model whose
    states include the reel rate; ``length_scale``: its length state over the deployed
    length)."""
    settings = case.control
    name = lm.model
    used = tuple(sorted(lm.inputs.index(i) for i in settings.inputs))
    # what the inputs cannot move is left out: the speed without the aircraft's input,
    # the reel's states without the reel
    drives = {"aircraft_acceleration", "thrust"} & set(settings.inputs)
    reels = "reel_acceleration" in settings.inputs
    fixed = (() if drives else ("speed",)) + (() if reels else REEL_STATES)
    keep = tuple(i for i, s in enumerate(lm.states) if s not in fixed)
    a = lm.A[np.ix_(keep, keep)]
    b = lm.B[np.ix_(keep, used)]
    c_y = lm.C[1, list(keep)]
    lim = settings.limits
    extra = np.zeros(len(keep))
    for i, k in enumerate(keep):
        if lm.states[k] in ("model_length_rate", "reel_rate"):
            extra[i] += 1.0 / lim.reel_rate**2
        if lm.states[k] == "speed":
            extra[i] += 1.0 / 2.0**2  # hold the tow speed to a couple of m/s
    ts = settings.sample_time
    gain, poles = integral_lqr(
        a, b, c_y[None, :], np.zeros((1, len(used))), ts, extra, settings.error_scale,
        settings.integral_scale,
        np.array([1.0 / input_scale(case, lm.inputs[j]) ** 2 for j in used]),
        f"LQR design on {name}")
    shift = _set_point_shift(a, c_y, [lm.states[k] for k in keep])
    # The model's own length l = L (1 + p2) over the deployed L; the scheduled and the
    # reduced models' length state is the deployed length itself.
    return Design(lm.model, lm, keep, used, gain, ts, shift, length_scale, poles)


#: The reel's states (a design without the reel leaves them out).
REEL_STATES = ("model_length", "model_length_rate", "cable_length", "reel_rate")


def input_scale(case: Case, name: str) -> float:
    """The LQR's Bryson scale of an input: its ``[control.limits]`` limit [m/s^2], and
    for the thrust a quarter of the aircraft's thrust range [N]."""
    lim = case.control.limits
    if name == "thrust":
        assert case.aircraft is not None
        return 0.25 * (case.aircraft.thrust[1] - case.aircraft.thrust[0])
    return lim.aircraft_acceleration if name == "aircraft_acceleration" \
        else lim.reel_acceleration


def integral_lqr(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray,
                 sample_time: float, state_weights: FloatArray, error_scale: float,
                 integral_scale: float, input_weights: FloatArray, what: str
                 ) -> tuple[FloatArray, NDArray[np.complex128]]:
    """The discrete LQR with integral action that every design here uses (plane and orbit).

    The plant ``x' = A x + B u`` is sampled with a zero-order hold at ``sample_time``; the
    outputs ``e = C x + D u`` (deviations to hold at zero) are integrated by the rectangle
    rule, ``z+ = z + T e``.  Bryson-style weights: ``e^T e / error_scale^2`` on the
    outputs (with its cross term through ``D``), ``z^T z / integral_scale^2`` on their
    integrals, ``diag(state_weights)`` on the states and ``diag(input_weights)`` on the
    inputs.  Gain (python-control's ``dlqr``) on ``[x, z]``, and the closed-loop poles.

    Raises
    ------
    DesignError
        If no stabilising gain exists, or the loop is unstable; ``what`` names the design.
    """
    import control

    n, outputs = a.shape[0], c.shape[0]
    plant = control.sample_system(control.ss(a, b, c, d), sample_time, method="zoh")
    ad = np.block([[np.asarray(plant.A), np.zeros((n, outputs))],
                   [sample_time * c, np.eye(outputs)]])
    bd = np.vstack([np.asarray(plant.B), sample_time * d])
    q = np.zeros((n + outputs, n + outputs))
    q[:n, :n] = c.T @ c / error_scale**2 + np.diag(state_weights)
    q[n:, n:] = np.eye(outputs) / integral_scale**2
    r = np.diag(input_weights) + d.T @ d / error_scale**2
    cross = np.zeros((n + outputs, b.shape[1]))
    cross[:n] = c.T @ d / error_scale**2
    try:
        gain, _, poles = control.dlqr(ad, bd, q, r, cross)
    except Exception as exc:  # python-control: not stabilisable / no Riccati solution
        raise DesignError(f"{what} failed: {exc}".splitlines()[0]) from None
    poles = np.asarray(poles, dtype=complex)
    if not np.all(np.abs(poles) < 1.0):
        raise DesignError(f"{what} is unstable: closed-loop pole at "
                          f"|z| = {np.abs(poles).max():.4g}")
    return np.asarray(gain), poles


def zero_order_hold(a: FloatArray, b: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """``(A_d, B_d)`` of ``x' = A x + B u`` with ``u`` held over ``dt`` [s] (the matrix
    exponential of ``[[A, B], [0, 0]] dt``)."""
    from scipy.linalg import expm

    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a * dt, b * dt
    e = expm(block)
    return e[:n, :n], e[:n, n:]


def time_varying_lqr(stages: list[tuple[FloatArray, FloatArray, FloatArray]],
                     terminal: tuple[FloatArray, FloatArray, FloatArray], r: FloatArray
                     ) -> tuple[FloatArray, FloatArray]:
    """The discrete LQR along a trajectory (plane plans and turn plans alike).

    ``stages[k] = (A_k, B_k, Q_k)`` in time order; the Riccati recursion runs backward
    from the infinite-horizon solution of ``terminal = (A, B, Q)`` (the state the plan
    ends in), ``P_k = Q_k + A_k^T P_{k+1} (A_k - B_k K_k)`` with
    ``K_k = (R + B_k^T P_{k+1} B_k)^-1 B_k^T P_{k+1} A_k``.  Returns the gains
    ``(len(stages), m, n)`` and the terminal gain.
    """
    from scipy.linalg import solve_discrete_are

    a_end, b_end, q_end = terminal
    p = solve_discrete_are(a_end, b_end, q_end, r)
    terminal_gain = np.linalg.solve(r + b_end.T @ p @ b_end, b_end.T @ p @ a_end)
    gains = np.empty((len(stages), *terminal_gain.shape))
    for k in reversed(range(len(stages))):
        a, b, q = stages[k]
        gains[k] = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
        p = q + a.T @ p @ (a - b @ gains[k])
        p = 0.5 * (p + p.T)
    return gains, terminal_gain


def _set_point_shift(a: FloatArray, c_y: FloatArray, names: list[str]) -> FloatArray:
    """The design model's steady state per metre of tip_below: ``A x = 0``, ``C_y x = 1``,
    speed unchanged."""
    rows = [a, c_y[None, :]]
    rhs = [np.zeros(a.shape[0]), np.ones(1)]
    if "speed" in names:
        e = np.zeros(len(names))
        e[names.index("speed")] = 1.0
        rows.append(e[None, :])
        rhs.append(np.zeros(1))
    solution, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)
    return solution


@dataclass
class TipHeightLQR:
    """The controller of a :class:`Design`: call it with a :class:`Measurement`.

    A design that commands thrust returns the thrust command [N] first (the trim plus
    the LQR's change, within ``thrust_bounds``); its state's thrust is the engine's lag
    run on the commands it gave (not measured)."""

    design: Design
    step: float  # [m]
    step_time: float  # [s]
    limits: Limits = field(default_factory=Limits)
    thrust_bounds: tuple[float, float] | None = None
    thrust_lag: float = 1.0  # the engine's time constant [s]
    _start: FloatArray | None = field(default=None, init=False)
    _start_below: float = field(default=0.0, init=False)
    _integral: float = field(default=0.0, init=False)
    _thrust: float | None = field(default=None, init=False)

    @property
    def commands_thrust(self) -> bool:
        """True if the first command is the aircraft's thrust [N]."""
        return "thrust" in self.design.linear.inputs

    def estimate(self, m: Measurement) -> FloatArray:
        """The design model's state from a measurement."""
        theta, theta_rate = chord_angle(m)
        s = self.design.length_scale
        values = {"speed": m.speed, "theta": theta, "theta_rate": theta_rate,
                  "model_length": s * m.cable_length, "model_length_rate": s * m.reel_rate,
                  "cable_length": m.cable_length, "reel_rate": m.reel_rate,
                  "lagged_speed": m.speed}
        if self.commands_thrust:
            values["thrust"] = self._trimmed_thrust()
        states = self.design.linear.states
        return np.array([values[states[k]] for k in self.design.keep])

    def _trimmed_thrust(self) -> float:
        if self._thrust is None:  # the trim it starts in
            self._thrust = float(self.design.linear.operating_point.state[-1])
        return self._thrust

    def statistics(self) -> dict[str, Any]:
        """Run-time solve statistics (the MPC's); an LQR solves nothing: none."""
        return {}

    def reference(self, t: float) -> float:
        """The commanded tip_below at ``t`` [m] (after the first call)."""
        return self._start_below + (self.step if t >= self.step_time else 0.0)

    def __call__(self, m: Measurement) -> tuple[float, float]:
        x = self.estimate(m)
        if self._start is None:
            self._start, self._start_below = x, m.tip_below
        target = self.step if m.t >= self.step_time else 0.0
        dx = x - self._start - target * self.design.set_point_shift
        command = -self.design.gain @ np.append(dx, self._integral)
        u = [0.0, 0.0]
        for r, j in enumerate(self.design.inputs):
            u[j] = float(command[r])
        ts = self.design.sample_time
        if self.commands_thrust:
            trim = float(self.design.linear.operating_point.state[-1])
            wanted = trim + u[0]
            low, high = self.thrust_bounds or (-math.inf, math.inf)
            given = min(max(wanted, low), high)
            reel = self.limits.saturate(0.0, u[1], m.speed, m.reel_rate, ts)[1]
            clean = given == wanted and reel == u[1]
            thrust = self._trimmed_thrust()
            self._thrust = given + (thrust - given) * math.exp(-ts / self.thrust_lag)
            u[0] = given
        else:
            applied = self.limits.saturate(u[0], u[1], m.speed, m.reel_rate, ts)
            clean = all(abs(a - b) <= 1e-12 + 1e-9 * abs(b)
                        for a, b in zip(applied, u, strict=True))
        # Anti-windup by conditional integration: the error is integrated only while the
        # command the loop will apply is the command the LQR asked for.
        if clean:
            self._integral += ts * (m.tip_below - self.reference(m.t))
        return u[0], u[1]


def mpc_design(case: Case, model: str, calibration: Calibration | None) -> Any:
    """The MPC of ``case.control`` on ``model`` (:func:`towcable.control.mpc.design_mpc`)."""
    from towcable.control.mpc import design_mpc

    return design_mpc(case, model, calibration)


def controller_for(case: Case, design_: Any) -> Any:
    """A fresh controller of ``case.control``'s task for an LQR :class:`Design` (with an
    observer for a reduced model's: :class:`~towcable.control.observer.ObservedDesign`),
    a :class:`~towcable.control.robust.RobustDesign` or an
    :class:`~towcable.control.mpc.MPCDesign`."""
    c = case.control
    if isinstance(design_, Design):
        if "thrust" in design_.linear.inputs and case.aircraft is not None:
            a = case.aircraft
            return TipHeightLQR(design_, c.tip_below_step, c.step_time, c.limits,
                                a.thrust, a.thrust_time_constant)
        return TipHeightLQR(design_, c.tip_below_step, c.step_time, c.limits)
    from towcable.control.observer import ObservedDesign, ObservedLQR
    from towcable.control.robust import RobustDesign, TipHeightRobust

    if isinstance(design_, RobustDesign):
        return TipHeightRobust(design_, c.tip_below_step, c.step_time, c.limits)
    if isinstance(design_, ObservedDesign):
        return ObservedLQR(design_.lqr, c.tip_below_step, c.step_time, c.limits,
                           observer=design_)
    from towcable.control.mpc import TipHeightMPC

    return TipHeightMPC(design_, c.tip_below_step, c.step_time, c.limits,
                        samples=round(c.duration / c.sample_time),
                        max_failed_fraction=c.mpc.max_failed_fraction,
                        offset_time=c.mpc.offset_time or None)


def design_controller(case: Case, calibration: Calibration | None = None) -> Any:
    """A fresh controller of ``case.control`` (its ``controller`` and ``design_model``;
    the calibrated model with ``calibration``): what ``simulate --controller`` flies."""
    name = case.control.design_model
    used = calibration if name == "improved" else None
    return controller_for(case, design_for(case, name, used))


def design_for(case: Case, model: str, calibration: Calibration | None = None) -> Any:
    """The design of ``case.control.controller`` (LQR, MPC or robust) on ``model`` (the
    calibrated model with ``calibration``)."""
    kind = case.control.controller
    if kind == "lqr":
        return design(case, model, calibration)
    if kind == "mpc":
        return mpc_design(case, model, calibration)
    from towcable.control.robust import design_robust

    case.require_plane("control design")
    return design_robust(case, linearize(case, model, calibration=calibration))
