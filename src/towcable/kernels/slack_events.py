"""Slack located in time: an event on the cable's smallest strain, watched at every
accepted step of the cable's compiled integrators (TR-BDF2, ESDIRK).

A *monitor* is a float array of :data:`MONITOR_SIZE` that lives for a whole run (across
pieces, breakpoints and re-meshes):

* ``[MODE]``: :data:`OFF`, :data:`WATCH` or :data:`STOP` (stop at the first slack
  instant, ``multilink.slack = "fail"``);
* ``[FIRST]``: the first instant any element went slack [s] (NaN: never);
* ``[SLACK_TIME]``: how long any element was slack [s];
* ``[PEAK]``, ``[PEAK_TIME]``: the largest element tension after the first slack [N]
  and when [s] (the snap);
* ``[LAST]``: the smallest strain at the last accepted step's end (NaN: not yet known).

Within a step the state is the integrator's cubic Hermite (third order); a change of
sign of the smallest strain across a step is located on it by the Illinois method to
1e-9 of the step, and the tension is checked at the step's end and middle.  The figures
therefore follow the integrator's steps, not the output samples.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numba.extending import overload
from numpy.typing import NDArray

from towcable.kernels.multi_link import element_tensions
from towcable.kernels.multi_link_3d import element_tensions_3d
from towcable.kernels.multi_link_solver import PLANE_ARGS, horner

FloatArray = NDArray[np.float64]

MONITOR_SIZE = 6
MODE, FIRST, SLACK_TIME, PEAK, PEAK_TIME, LAST = range(MONITOR_SIZE)
OFF, WATCH, STOP = 0.0, 1.0, 2.0
#: Indices of the axial stiffness and damping in the cable's kernel arguments
#: (:meth:`towcable.case.constants.CableConstants.kernel_args`).
STIFFNESS_ARG, DAMPING_ARG = 2, 3


def new_monitor(stop: bool) -> FloatArray:
    """A monitor for a run (``stop``: stop at the first slack instant)."""
    out = np.zeros(MONITOR_SIZE)
    out[MODE] = STOP if stop else WATCH
    out[FIRST] = out[LAST] = out[PEAK_TIME] = math.nan
    return out


def off() -> FloatArray:
    """A monitor that watches nothing."""
    out = new_monitor(False)
    out[MODE] = OFF
    return out


def strain_and_tension(t: float, y: FloatArray, inputs: FloatArray, lefts: FloatArray,
                       lengths: FloatArray, sum_below: float, args: tuple
                       ) -> tuple[float, float]:
    """The smallest strain [-] and the largest tension [N] of the cable state ``y`` at
    ``t`` (plane or 3-D, from the arguments' length).  Compiled only."""
    raise NotImplementedError("compiled only")


@overload(strain_and_tension)
def _strain_and_tension(t: Any, y: Any, inputs: Any, lefts: Any, lengths: Any,
                        sum_below: Any, args: Any) -> Any:
    tensions = element_tensions if len(args) == PLANE_ARGS else element_tensions_3d

    def impl(t: Any, y: Any, inputs: Any, lefts: Any, lengths: Any, sum_below: Any,
             args: Any) -> Any:
        lengths[0] = horner(inputs[2], t - lefts[2]) - sum_below
        rate = horner(inputs[3], t - lefts[3])
        tens, strain = tensions(y, lengths, rate, args[STIFFNESS_ARG], args[DAMPING_ARG])
        return strain.min(), tens.max()
    return impl


@njit(cache=True)
def _hermite(s: float, h: float, y0: FloatArray, f0: FloatArray, y1: FloatArray,
             f1: FloatArray, out: FloatArray) -> FloatArray:
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    for m in range(out.shape[0]):
        out[m] = h00 * y0[m] + h10 * h * f0[m] + h01 * y1[m] + h11 * h * f1[m]
    return out


@njit(cache=True)
def _crossing(t: float, h: float, e0: float, e1: float, y0: FloatArray, f0: FloatArray,
              y1: FloatArray, f1: FloatArray, inputs: FloatArray, lefts: FloatArray,
              lengths: FloatArray, sum_below: float, args: tuple) -> float:
    """The fraction of the step where the smallest strain crosses zero (Illinois)."""
    work = np.empty(y0.shape[0])
    a, b, fa, fb = 0.0, 1.0, e0, e1
    side = 0
    s = 0.5
    for _ in range(60):
        s = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        fs, _ = strain_and_tension(t + s * h, _hermite(s, h, y0, f0, y1, f1, work),
                                   inputs, lefts, lengths, sum_below, args)
        if (fs < 0.0) == (fb < 0.0):
            b, fb = s, fs
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = s, fs
            if side == 1:
                fb *= 0.5
            side = 1
        if b - a < 1e-9:
            break
    return s


@njit(cache=True)
def watch_step(monitor: FloatArray, t: float, h: float, y0: FloatArray, f0: FloatArray,
               y1: FloatArray, f1: FloatArray, inputs: FloatArray, lefts: FloatArray,
               lengths: FloatArray, sum_below: float, args: tuple) -> float:
    """Account an accepted step ``[t, t + h]`` (states and slopes at its ends); returns
    the instant to stop at (the first slack, with :data:`STOP`), else -1."""
    if monitor[MODE] == OFF:
        return -1.0
    if math.isnan(monitor[LAST]):
        monitor[LAST], _ = strain_and_tension(t, y0, inputs, lefts, lengths, sum_below,
                                              args)
    e0 = monitor[LAST]
    e1, top = strain_and_tension(t + h, y1, inputs, lefts, lengths, sum_below, args)
    monitor[LAST] = e1
    stop = -1.0
    if e0 < 0.0 and e1 < 0.0:
        monitor[SLACK_TIME] += h
    elif (e0 < 0.0) != (e1 < 0.0):
        s = _crossing(t, h, e0, e1, y0, f0, y1, f1, inputs, lefts, lengths, sum_below,
                      args)
        if e1 < 0.0:  # went slack at t + s h
            monitor[SLACK_TIME] += (1.0 - s) * h
            if math.isnan(monitor[FIRST]):
                monitor[FIRST] = t + s * h
                monitor[PEAK] = 0.0
                if monitor[MODE] == STOP:
                    stop = t + s * h
        else:
            monitor[SLACK_TIME] += s * h
    if not math.isnan(monitor[FIRST]) and stop < 0.0:
        work = np.empty(y0.shape[0])
        _, middle = strain_and_tension(t + 0.5 * h, _hermite(0.5, h, y0, f0, y1, f1, work),
                                       inputs, lefts, lengths, sum_below, args)
        for when, value in ((t + 0.5 * h, middle), (t + h, top)):
            if value > monitor[PEAK]:
                monitor[PEAK] = value
                monitor[PEAK_TIME] = when
    return stop


@njit(cache=True)
def state_at(stop: float, t: float, h: float, y0: FloatArray, f0: FloatArray,
             y1: FloatArray, f1: FloatArray) -> FloatArray:
    """The step's cubic Hermite state at the instant ``stop`` inside it."""
    return _hermite((stop - t) / h, h, y0, f0, y1, f1, np.empty(y0.shape[0]))
