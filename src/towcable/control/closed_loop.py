"""Any model flown under a sampled controller: zero-order hold, saturations, exact cuts.

A :class:`Controller` is anything callable with a :class:`Measurement` that returns
``(u1, u2)``, the aircraft and reel accelerations [m/s^2].  :func:`simulate_closed_loop`
calls it every ``sample_time`` seconds, applies :class:`Limits` as saturations, holds the
result until the next sample and integrates the model over the interval with its own
compiled integrator, cut at every sample (no step straddles one) and at every re-mesh of
the multi-link cable.  The inputs over an interval are exact polynomials (constant
accelerations), exactly as for a scheduled maneuver.

The measurement is what a real system offers: time, the tip behind and below the aircraft
and their rates, the deployed cable length and reel speed, the airspeed.  For a simple
model with ``p2`` (the improved model) the deployed length is ``l / (1 + p2)``.

A controller that raises or returns a non-finite command ends the run as a failed
:class:`~towcable.simulation.result.Result` naming the cause; so does the integrator giving up or a
slack cable.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError, RunError
from towcable.case.piecewise import Piecewise
from towcable.case.profile import InputProfile
from towcable.case.sections import Limits
from towcable.kernels.step_control import SLACK_STOP
from towcable.simulation.result import Result, Status
from towcable.simulation.simulate import (
    SimulationOptions,
    assemble_result,
    integrate_piece,
    slack_events,
    slack_message,
)

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Measurement:
    """What the controller sees at a sample [s, m, m/s]."""

    t: float
    tip_behind: float
    tip_below: float
    tip_behind_rate: float
    tip_below_rate: float
    cable_length: float
    reel_rate: float
    speed: float
    #: 3-D runs: the tip to the right of the flight path and its rate [m, m/s], the turn
    #: rate held over the last sample [rad/s] (positive left); 0 in the plane
    tip_lateral: float = 0.0
    tip_lateral_rate: float = 0.0
    turn_rate: float = 0.0


def chord_angle(m: Measurement) -> tuple[float, float]:
    """The chord's angle from the downward vertical and its rate, from the measured tip
    (eqs. 14, 16) [rad, rad/s]: the simple models' theta, seen on any model."""
    r2 = m.tip_behind**2 + m.tip_below**2
    theta = math.atan2(m.tip_behind, m.tip_below)
    return theta, (m.tip_behind_rate * m.tip_below - m.tip_behind * m.tip_below_rate) / r2


def chord_state(m: Measurement) -> FloatArray:
    """The pendulum's state (speed, theta, its rate, phi, its rate, deployed length,
    reel rate) from a measurement: the angles of the measured chord and their rates."""
    x, y, z = -m.tip_behind, -m.tip_lateral, -m.tip_below
    vx, vy, vz = -m.tip_behind_rate, -m.tip_lateral_rate, -m.tip_below_rate
    r = math.sqrt(x * x + y * y + z * z)
    theta = math.atan2(-x, -z)
    theta_rate = (vx * z - x * vz) / (x * x + z * z)
    phi = math.asin(max(-1.0, min(1.0, y / r)))
    r_rate = (x * vx + y * vy + z * vz) / r
    phi_rate = (vy * r - y * r_rate) / (r * r * math.cos(phi))
    return np.array([m.speed, theta, theta_rate, phi, phi_rate, m.cable_length,
                     m.reel_rate])


def plane_state(m: Measurement, lagged: float | None = None) -> FloatArray:
    """The plane simple model's state (speed, theta, its rate, deployed length, reel rate
    and, with a lag filter, its ``lagged`` speed U_f) from a measurement: the chord's
    angle and rate (:func:`chord_angle`)."""
    theta, rate = chord_angle(m)
    state = [m.speed, theta, rate, m.cable_length, m.reel_rate]
    if lagged is not None:
        state.append(lagged)
    return np.array(state)


class ControllerGaveUp(RunError):
    """Raised by a controller that cannot go on (an MPC over its failure budget): the run
    ends as a failed :class:`Result` with this ``status`` and message."""

    def __init__(self, status: Status, message: str) -> None:
        super().__init__(message)
        self.status = status


class Controller(Protocol):
    """A sampled controller: measurement in, ``(aircraft_acceleration, reel_acceleration)``
    out [m/s^2]; on a 3-D system it may add a third command, the turn rate [rad/s]
    (positive left; without it the aircraft flies the case's path: a circle's radius, or
    the scheduled turn rate)."""

    def __call__(self, measurement: Measurement, /) -> tuple[float, ...]: ...


def interval_profile(t0: float, t1: float, speed: float, length: float, reel_rate: float,
                     u1: float, u2: float, distance: float = 0.0) -> InputProfile:
    """Constant accelerations held over ``[t0, t1]``, with their exact integrals;
    ``distance`` flown through the air mass at ``t0`` [m]."""
    if not t1 >= t0:
        raise InputError(f"interval [{t0}, {t1}]: must not end before it starts")
    x = np.array([float(t0), float(t1)])
    line = Piecewise.unchecked  # exact pieces in layout, built at every sample
    return InputProfile(
        duration=t1,
        aircraft_acceleration=line(np.array([[float(u1)]]), x),
        speed=line(np.array([[float(u1)], [float(speed)]]), x),
        reel_acceleration=line(np.array([[float(u2)]]), x),
        reel_rate=line(np.array([[float(u2)], [float(reel_rate)]]), x),
        length=line(np.array([[0.5 * u2], [float(reel_rate)], [float(length)]]), x),
        distance_start=float(distance),
    )


def _measure(t: float, outputs: dict[str, FloatArray], speed: float, length: float,
             reel_rate: float, turn_rate: float) -> Measurement:
    def last(name: str) -> float:
        return float(outputs[name][-1]) if name in outputs else 0.0

    return Measurement(t, last("tip_behind"), last("tip_below"), last("tip_behind_rate"),
                       last("tip_below_rate"), length, reel_rate, speed,
                       last("tip_lateral"), last("tip_lateral_rate"), turn_rate)


def _record(outputs: dict[str, FloatArray], u1: float, u2: float, reel_rate: float
            ) -> dict[str, float]:
    """One sample's outputs and the commands applied from it, as floats (stacked once at
    the end: an array per sample and output would cost more than the physics)."""
    sample = {key: float(values[-1]) for key, values in outputs.items()}
    sample["aircraft_acceleration"] = u1
    sample["reel_acceleration"] = u2
    sample["reel_rate"] = reel_rate
    return sample


def check_timing(duration: float, sample_time: float) -> None:
    """One line if a closed loop's ``duration`` or ``sample_time`` [s] is not a finite
    number > 0."""
    if not (sample_time > 0 and math.isfinite(sample_time)):
        raise InputError(f"sample_time = {sample_time}: must be a finite number > 0 [s]")
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration = {duration}: must be a finite number > 0 [s]")


def simulate_closed_loop(system: Any, controller: Controller | Callable[..., Any],
                         duration: float, sample_time: float = 0.1,
                         limits: Limits | None = None,
                         options: SimulationOptions | None = None) -> Result:
    """Fly ``system`` (a single-link or multi-link system, plane or 3-D) under
    ``controller``.

    Starts from the system's equilibrium; every ``sample_time`` [s] the controller gets a
    :class:`Measurement` and its saturated command is held until the next sample.  The
    result's samples are the sample instants; ``aircraft_acceleration`` and
    ``reel_acceleration`` are the commands applied.  A 3-D system also turns: at the
    commanded turn rate (within ``limits.turn_rate``) or along the case's path, with the
    velocities relative to the heading frame stepped where the turn rate changes.
    """
    check_timing(duration, sample_time)
    opts = options or SimulationOptions()
    lim = limits or Limits()
    started = time.perf_counter()
    y = system.initial_state()
    base = system.profile
    speed, length, reel_rate = float(base.speed(0.0)), float(base.length(0.0)), 0.0
    distance = 0.0
    spatial = system.turns  # a 3-D system (TurningSystem): it also turns
    turn = system.path_turn_rate(0.0, speed) if spatial else 0.0
    heading = east = north = 0.0

    def held(t0: float, t1: float, u1: float, u2: float, omega: float) -> Any:
        if spatial:
            return system.hold(t0, t1, speed, length, reel_rate, u1, u2, omega, heading,
                               distance, east, north)
        return interval_profile(t0, t1, speed, length, reel_rate, u1, u2, distance)

    current = system.driven(held(0.0, sample_time, 0.0, 0.0, turn))
    times: list[float] = []
    chunks: list[dict[str, float]] = []
    counters = {"nfev": 0}
    h_next = 1e-2
    steps = max(1, round(duration / sample_time))
    max_step = opts.max_step if opts.max_step is not None else system.max_step()
    method = opts.method or system.default_method
    monitor = system.slack_monitor()  # slack located in time, as in an open-loop run

    def finish(status: Status, message: str) -> Result:
        if not times:
            return Result.failure(system.name, status, message)
        keys = [key for key in chunks[0] if all(key in c for c in chunks)]
        columns = {key: np.array([c[key] for c in chunks]) for key in keys}
        return assemble_result(system.name, [np.array(times)], [columns], [], status, message,
                               counters["nfev"], time.perf_counter() - started, y,
                               slack_events(monitor))

    outputs = current.outputs(np.array([0.0]), y[:, None])
    for k in range(steps):
        t0, t1 = k * sample_time, min((k + 1) * sample_time, duration)
        measurement = _measure(t0, outputs, speed, length, reel_rate, turn)
        try:
            command = controller(measurement)
            u1, u2 = (float(command[0]), float(command[1]))
            commanded = float(command[2]) if spatial and len(command) > 2 else None
        except ControllerGaveUp as exc:
            return finish(exc.status, f"{exc} (at t = {t0:.4g} s)")
        except Exception as exc:  # a user's controller: report, never crash the run
            return finish(Status.CONTROLLER_FAILED,
                          f"the controller raised {type(exc).__name__} at t = {t0:.4g} s: "
                          f"{exc}".splitlines()[0])
        if not (math.isfinite(u1) and math.isfinite(u2)):
            return finish(Status.CONTROLLER_FAILED,
                          f"the controller returned ({u1}, {u2}) at t = {t0:.4g} s; "
                          "commands must be finite")
        u1, u2 = lim.saturate(u1, u2, speed, reel_rate, t1 - t0)
        omega = turn
        if spatial:
            if commanded is not None and not math.isfinite(commanded):
                return finish(Status.CONTROLLER_FAILED, f"the controller returned turn "
                              f"rate {commanded} at t = {t0:.4g} s; it must be finite")
            omega = (commanded if commanded is not None
                     else system.path_turn_rate(t0, speed))
            top = math.radians(lim.turn_rate)
            omega = min(max(omega, -top), top)
            if omega != turn:  # the heading frame's rotation changes at once
                y = current.turn_jump(y, omega - turn)
        times.append(t0)
        chunks.append(_record(outputs, u1, u2, reel_rate))
        profile = held(t0, t1, u1, u2, omega)
        current = current.driven(profile)
        t = t0
        # a 3-D hold is also cut where the wind's pieces meet (a gust table's knots)
        knots = profile.breakpoints() if spatial else np.empty(0)
        knots = knots[(knots > t0) & (knots < t1)]
        while t < t1 - 1e-12:
            due = current.next_rebuild(t)
            later = knots[knots > t + 1e-12]
            cut = min(t1, due, float(later[0]) if later.size else math.inf)
            piece = integrate_piece(current, t, cut, y, np.array([cut]), opts.rtol,
                                    opts.atol, max_step, h_next, method, monitor)
            counters["nfev"] += piece.nfev
            h_next = piece.h_next
            if piece.status == SLACK_STOP:  # multilink.slack = "fail": at the instant
                y = piece.y_end
                return finish(Status.SLACK, slack_message(piece.t_reached))
            if not piece.success:
                return finish(Status.INTEGRATOR_FAILED, f"integrator failed at t = "
                              f"{piece.t_reached:.6g} s: {piece.message}")
            y = piece.y_end
            if not np.all(np.isfinite(y)):
                return finish(Status.NON_FINITE, f"the state became non-finite before "
                              f"t = {cut:.6g} s")
            t = cut
            if due <= t1 + 1e-12:  # a re-mesh falls here (possibly on the sample itself)
                current, y = current.rebuild(cut, y)
        # The hold's exact polynomials at its end, by Horner's rule as Piecewise does.
        hold = t1 - t0
        distance = float(profile.distance(t1))
        if spatial:
            track_east, track_north = profile.air_track(np.array([t1]))
            east, north = float(track_east[0]), float(track_north[0])
            heading = omega * hold + heading
            turn = omega
        speed = u1 * hold + speed
        length = (0.5 * u2 * hold + reel_rate) * hold + length
        reel_rate = u2 * hold + reel_rate
        outputs = current.outputs(np.array([t1]), y[:, None])
        problem = current.check(np.array([t1]), outputs)
        if problem:
            return finish(Status[current.check_status], problem)
    times.append(min(steps * sample_time, duration))
    chunks.append(_record(outputs, 0.0, 0.0, reel_rate))
    return finish(Status.SUCCESS, "The closed-loop run reached its end.")
