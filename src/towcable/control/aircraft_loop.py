"""The tow aircraft flown as a plant under a sampled controller that commands its thrust
and the reel (``towcable plan`` with ``[plan.bounds] thrust``, docs/aircraft.md).

Every ``sample_time`` the controller gets the plant's
:class:`~towcable.control.closed_loop.Measurement` (the tip and its rates, the deployed
length and reel speed, the airspeed) and returns ``(thrust_command [N],
reel_acceleration [m/s^2])``.  The thrust command is clipped to ``thrust_bounds``, the
reel to :class:`~towcable.case.sections.Limits` over the hold, and both are held to the
next sample, while the plant
(:class:`~towcable.control.aircraft_tow.AircraftTow`) integrates its model, its speed and
its engine's lag with scipy.  The result's ``thrust_command`` is the command applied.  A
controller that raises or returns a non-finite command, an integrator that gives up and a
non-finite state end the run as a failed :class:`~towcable.simulation.result.Result`
naming the cause, as in :func:`~towcable.control.closed_loop.simulate_closed_loop`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from towcable.case.errors import RunError
from towcable.case.sections import Limits
from towcable.control.aircraft_tow import AircraftTow
from towcable.control.closed_loop import Measurement, check_timing
from towcable.simulation.result import Result, Status
from towcable.simulation.simulate import SimulationOptions, assemble_result

FloatArray = NDArray[np.float64]


#: The right-hand side evaluations one sample may take before the run is called failed.
SAMPLE_EVALUATIONS = 20000


class _OverBudget(RunError):
    """A sample took more evaluations than :data:`SAMPLE_EVALUATIONS`."""


class _Budget:
    """Counts right-hand side evaluations; raises past ``limit``."""

    def __init__(self, limit: int) -> None:
        self.left = limit

    def __call__(self, rates: FloatArray) -> FloatArray:
        self.left -= 1
        if self.left < 0:
            raise _OverBudget
        return rates


def plant_measurement(tow: AircraftTow, t: float, y: FloatArray,
                      reel_acceleration: float) -> Measurement:
    """The controller's :class:`Measurement` of the plant at ``y``."""
    m = tow.measure(t, y, reel_acceleration)
    return Measurement(t, m["tip_behind"], m["tip_below"], m["tip_behind_rate"],
                       m["tip_below_rate"], m["cable_length"], m["reel_rate"], m["speed"])


def fly_aircraft(tow: AircraftTow, controller: Callable[[Measurement], Any],
                 duration: float, sample_time: float, thrust_bounds: tuple[float, float],
                 limits: Limits | None = None,
                 options: SimulationOptions | None = None) -> Result:
    """Fly ``tow`` under ``controller`` for ``duration`` [s] (module docstring)."""
    check_timing(duration, sample_time)
    opts = options or SimulationOptions()
    lim = limits or Limits()
    started = time.perf_counter()
    y = tow.initial_state()
    samples: list[dict[str, float]] = []
    times: list[float] = []
    nfev = 0
    reel = 0.0

    def finish(status: Status, message: str) -> Result:
        if not times:
            return Result.failure(tow.name, status, message)
        columns = {key: np.array([s[key] for s in samples]) for key in samples[0]}
        return assemble_result(tow.name, [np.array(times)], [columns], [], status, message,
                               nfev, time.perf_counter() - started, y)

    steps = max(1, round(duration / sample_time))
    for k in range(steps):
        t0, t1 = k * sample_time, min((k + 1) * sample_time, duration)
        measured = plant_measurement(tow, t0, y, reel)
        try:
            command = controller(measured)
            thrust, reel = float(command[0]), float(command[1])
        except Exception as exc:  # a user's controller: report, never crash the run
            return finish(Status.CONTROLLER_FAILED,
                          f"the controller raised {type(exc).__name__} at t = {t0:.4g} s: "
                          f"{exc}".splitlines()[0])
        if not (math.isfinite(thrust) and math.isfinite(reel)):
            return finish(Status.CONTROLLER_FAILED, f"the controller returned ({thrust}, "
                          f"{reel}) at t = {t0:.4g} s; commands must be finite")
        thrust = min(max(thrust, thrust_bounds[0]), thrust_bounds[1])
        reel = lim.saturate(0.0, reel, measured.speed, measured.reel_rate, t1 - t0)[1]
        times.append(t0)
        samples.append(tow.sample(t0, y, thrust, reel))
        stall = _stalled(tow, t0, samples[-1])
        if stall:
            return finish(Status.OUT_OF_DOMAIN, stall)
        budget = _Budget(SAMPLE_EVALUATIONS)
        try:
            run = solve_ivp(lambda _t, z, held=(thrust, reel), count=budget:
                            count(tow.rates(z, *held)),
                            (t0, t1), y, method=opts.method or tow.default_method,
                            rtol=opts.rtol, atol=opts.atol)
        except _OverBudget:
            return finish(Status.INTEGRATOR_FAILED, f"the integrator needed more than "
                          f"{SAMPLE_EVALUATIONS} evaluations for the sample at t = "
                          f"{t0:.6g} s: the loop is probably unstable")
        except (ZeroDivisionError, FloatingPointError, ValueError) as exc:
            return finish(Status.NON_FINITE, f"the state left the model's domain before "
                          f"t = {t1:.6g} s ({type(exc).__name__}: {exc})")
        nfev += run.nfev
        if not run.success:
            return finish(Status.INTEGRATOR_FAILED,
                          f"integrator failed at t = {run.t[-1]:.6g} s: {run.message}")
        y = run.y[:, -1]
        if not np.all(np.isfinite(y)):
            return finish(Status.NON_FINITE,
                          f"the state became non-finite before t = {t1:.6g} s")
        problem = tow.domain_problem(y)
        if problem:
            return finish(Status.OUT_OF_DOMAIN, f"{problem} (at t = {t1:.6g} s)")
        speed = float(y[tow.dynamics.speed_index])
        if not speed < 10.0 * tow.case.tow.speed:
            return finish(Status.NON_FINITE, f"the aircraft's speed passed 10 x the tow's "
                          f"before t = {t1:.6g} s: {speed:.4g} m/s")
    times.append(min(steps * sample_time, duration))
    samples.append(tow.sample(times[-1], y, samples[-1]["thrust_command"], 0.0))
    stall = _stalled(tow, times[-1], samples[-1])
    if stall:
        return finish(Status.OUT_OF_DOMAIN, stall)
    return finish(Status.SUCCESS, "The closed-loop run reached its end.")


def _stalled(tow: AircraftTow, t: float, sample: dict[str, float]) -> str:
    """The plant's stall check (:meth:`AircraftTow.check`) on one recorded sample."""
    return tow.check(np.array([t]), {k: np.array([v]) for k, v in sample.items()})
