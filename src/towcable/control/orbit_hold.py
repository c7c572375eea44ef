"""Holding the payload on its orbit: an LQR designed in the turning frame on the simple
model, flown on any 3-D model.

The design model (the turn-matched pendulum by default) is linearised about its steady
orbit (:mod:`towcable.control.turning`).  Two outputs are held: the payload's distance
from the orbit's axis, ``rho = |p - c|`` with the centre ``c = (0, R, 0)`` of the
heading frame and ``R = V / omega`` (so it moves with the speed state and the turn-rate
input), and its depth below the aircraft.  The LQR (python-control ``dlqr`` on the model
discretised at the sample time, zero-order hold) has integral action on both errors and
uses the three inputs: turn rate, aircraft acceleration and reel acceleration.  Weights
are Bryson's: ``error_scale`` [m] on each output, ``integral_scale`` [m s] on each
integral, the limits on the inputs, a couple of m/s on the speed.

The controller sees only a :class:`~towcable.control.closed_loop.Measurement`: the
pendulum's angles and rates come from the measured tip (its chord), its length from the
deployed length, so the same controller flies the pendulum (the prediction) and the 3-D
cable (the truth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.sections import Limits
from towcable.control.closed_loop import Measurement, chord_state
from towcable.control.linear_model import LinearModel
from towcable.control.lqr import integral_lqr
from towcable.control.turning import linearize_orbit

FloatArray = NDArray[np.float64]
#: Bryson scales of the design [m, m s, m/s, deg/s].
ERROR_SCALE = 5.0
INTEGRAL_SCALE = 50.0
SPEED_SCALE = 2.0
TURN_RATE_SCALE = 0.5


@dataclass(frozen=True)
class OrbitHoldDesign:
    """A discrete LQR holding the payload's orbit radius and depth."""

    model: str
    linear: LinearModel
    gain: FloatArray  # (3, n + 2): turn rate, u1, u2 on [state deviation, integrals]
    euler: FloatArray  # E of the turning-frame states z = x - E domega
    sample_time: float
    turn_rate: float  # of the design orbit [rad/s]
    payload_radius: float  # held [m]
    payload_depth: float  # held [m]
    closed_loop_poles: NDArray[np.complex128]


def _orbit_outputs(lm: LinearModel, turn_rate: float) -> tuple[FloatArray, FloatArray]:
    """``C`` (2, n) and ``D`` (2, 3) of (rho, depth): rho from the tip's x and y (the
    C rows of tip_behind and tip_lateral), and through ``R = V / omega`` from the speed
    state and the turn-rate input."""
    p = lm.orbit.payload
    radius = lm.orbit.turn_radius
    rho = math.hypot(float(p[0]), radius - float(p[1]))
    behind, below, _, lateral = (lm.C[k] for k in range(4))
    # p_x = -tip_behind, p_y = -tip_lateral
    d_rho_px, d_rho_py = float(p[0]) / rho, (float(p[1]) - radius) / rho
    d_rho_r = (radius - float(p[1])) / rho
    c = np.vstack([-d_rho_px * behind - d_rho_py * lateral, below])
    speed = lm.states.index("speed")
    c[0, speed] += d_rho_r / turn_rate  # dR/dV
    d = np.zeros((2, 3))
    d[0, 2] = -d_rho_r * lm.orbit.speed / turn_rate**2  # dR/domega
    return c, d


def design_orbit_hold(case: Case, model: str = "improved", sample_time: float = 0.5,
                      limits: Limits | None = None, calibration: Any = None
                      ) -> OrbitHoldDesign:
    """The orbit-holding LQR of the case's circle on ``model`` (see the module
    docstring); with a turn ``calibration``
    (:class:`~towcable.matching.turn_calibration.TurnCalibration`) on its scheduled
    pendulum, ``calibrated``."""
    lim = limits or case.control.limits
    if calibration is not None:
        from towcable.case.errors import CalibrationError
        from towcable.matching.turn_calibration import TurnCalibration

        if not isinstance(calibration, TurnCalibration):
            raise CalibrationError("a plane calibration; on a circle the LQR designs on a "
                                   "turn calibration's model (towcable calibrate "
                                   "circle.toml)")
        calibration.check(case)
        model = "calibrated"
        lm = linearize_orbit(case, model, parameters=calibration.parameters,
                              hold="turn_rate")
    else:
        lm = linearize_orbit(case, model, hold="turn_rate")
    omega = lm.orbit.turn_rate
    c_y, d_y = _orbit_outputs(lm, omega)
    weights = np.zeros(lm.A.shape[0])
    for i, name in enumerate(lm.states):
        if name == "speed":
            weights[i] += 1.0 / SPEED_SCALE**2
        if name == "reel_rate":
            weights[i] += 1.0 / lim.reel_rate**2
    # inputs in the linear model's order: aircraft, reel, turn rate (which moves rho at once)
    gain, poles = integral_lqr(
        lm.A, lm.B, c_y, d_y, sample_time, weights, ERROR_SCALE, INTEGRAL_SCALE,
        np.array([1.0 / lim.aircraft_acceleration**2, 1.0 / lim.reel_acceleration**2,
                  1.0 / math.radians(TURN_RATE_SCALE) ** 2]),
        f"the orbit-holding LQR on {model}")
    euler = np.asarray(lm.turn_shift)
    p = lm.orbit.payload
    rho = math.hypot(float(p[0]), lm.orbit.turn_radius - float(p[1]))
    return OrbitHoldDesign(model, lm, gain, euler, sample_time, omega, rho,
                           lm.orbit.payload_depth, poles)


@dataclass
class OrbitHoldLQR:
    """The controller of an :class:`OrbitHoldDesign`."""

    design: OrbitHoldDesign
    limits: Limits = field(default_factory=Limits)
    _integral: FloatArray = field(default_factory=lambda: np.zeros(2), init=False)
    _x0: FloatArray | None = field(default=None, init=False)

    def orbit(self, m: Measurement) -> tuple[float, float]:
        """The payload's distance from the orbit's axis and its depth [m], measured."""
        omega = m.turn_rate or self.design.turn_rate
        radius = m.speed / omega
        return math.hypot(m.tip_behind, radius + m.tip_lateral), m.tip_below

    def estimate(self, m: Measurement) -> FloatArray:
        """The design model's state from a measurement (:func:`chord_state`)."""
        return chord_state(m)

    def __call__(self, m: Measurement) -> tuple[float, float, float]:
        d = self.design
        x = self.estimate(m)
        omega = m.turn_rate or d.turn_rate
        if self._x0 is None:  # the deviations are from the orbit it starts on
            self._x0 = x - d.euler * (omega - d.turn_rate)
        dz = x - self._x0 - d.euler * (omega - d.turn_rate)
        command = -d.gain @ np.concatenate([dz, self._integral])
        u1, u2, dw = (float(v) for v in command)
        rho, depth = self.orbit(m)
        self._integral += d.sample_time * np.array([rho - d.payload_radius,
                                                    depth - d.payload_depth])
        return u1, u2, d.turn_rate + dw


def summary(design: OrbitHoldDesign) -> dict[str, Any]:
    """The design's figures for ``summary.json``."""
    return {"model": design.model, "turn_radius_m": design.linear.turn_radius,
            "payload_radius_m": design.payload_radius,
            "payload_depth_m": design.payload_depth,
            "closed_loop_poles_abs_max": float(np.abs(design.closed_loop_poles).max())}
