"""A whole multi-link run in one compiled call: every input segment, its samples and their
outputs, with no Python in between (the plane cable without re-meshing).

Step for step the segment-by-segment run of :func:`towcable.simulation.simulate.simulate`: each
segment ``[edges[i], edges[i + 1]]`` has single polynomial inputs (``coefs[i]``,
``lefts[i]``, padded to a common degree); the first starts with ``h0``, every later one at
a breakpoint, where the kernel estimates its first step; a sample on a breakpoint belongs
to the segment it ends.
"""

from __future__ import annotations

import numpy as np
from numba import literally, njit
from numpy.typing import NDArray

from towcable.kernels.esdirk import integrate_esdirk
from towcable.kernels.multi_link_solver import horner, horner_rate, sample_outputs
from towcable.kernels.step_control import SUCCESS
from towcable.kernels.trbdf2 import integrate

FloatArray = NDArray[np.float64]

TRBDF2 = 0
ESDIRK = 1

#: Rows of the runs' outputs.
OUTPUT_ROWS = ("tip_x_acceleration", "tip_z_acceleration", "top_tension", "min_strain",
               "speed", "aircraft_acceleration", "cable_length", "reel_acceleration")


@njit(cache=True)
def _integrate_run(
    y0: FloatArray, edges: FloatArray, grid: FloatArray, h0: float, rtol: float, atol: float,
    max_step: float, coefs: FloatArray, lefts: FloatArray, lengths: FloatArray,
    sum_below: float, args: tuple, axial_stiffness: float, damping: float, method: int,
    a: FloatArray, c: FloatArray, e: FloatArray, alpha: FloatArray, gamma: float,
    embedded_order: int, monitor: FloatArray,
) -> tuple[FloatArray, FloatArray, int, int]:
    """Integrate over every segment and sample on ``grid`` (``grid[0] = edges[0]``);
    ``monitor`` (:mod:`towcable.kernels.slack_events`) accounts slack over the run.

    Returns ``(samples (n_t, n_state), outputs (8, n_t), status, n_rhs)``; outputs
    (:data:`OUTPUT_ROWS`) are valid on ``SUCCESS``.  ``method`` (``TRBDF2`` or
    ``ESDIRK``) is compiled as a constant (the two entry points below pass it), so a run
    compiles only its own integrator; called from Python, a literal argument would be
    re-typed at every call.
    """
    literally(method)
    n_t = grid.shape[0]
    samples = np.empty((n_t, y0.shape[0]))
    out = np.empty((8, n_t))
    samples[0] = y0
    y = y0.copy()
    h = h0
    nfev = 0
    status = SUCCESS
    k = 1
    for i in range(edges.shape[0] - 1):
        t0 = edges[i]
        t1 = edges[i + 1]
        j = k
        while j < n_t and grid[j] <= t1:
            j += 1
        t_out = grid[k:j]
        coef = coefs[i]
        left = lefts[i]
        if method == TRBDF2:
            y, part, h, status, count, _, _, _ = integrate(
                y, t0, t1, t_out, h, rtol, atol, max_step, coef, left, lengths, sum_below,
                args, monitor)
        else:
            y, part, h, status, count, _, _, _ = integrate_esdirk(
                y, t0, t1, t_out, h, rtol, atol, max_step, coef, left, lengths, sum_below,
                args, a, c, e, alpha, gamma, embedded_order, monitor)
        nfev += count
        if status != SUCCESS:
            return samples, out, status, nfev
        samples[k:j] = part
        lo = 0 if i == 0 else k  # the first segment also reports the initial sample
        kernel = sample_outputs(grid[lo:j], samples[lo:j], coef, left, lengths, sum_below,
                                args, axial_stiffness, damping)
        out[:4, lo:j] = kernel
        for m in range(lo, j):
            t = grid[m]
            out[4, m] = horner(coef[0], t - left[0])
            out[5, m] = horner(coef[1], t - left[1])
            out[6, m] = horner(coef[2], t - left[2])
            out[7, m] = horner_rate(coef[3], t - left[3])
        k = j
        h = -1.0  # the next segment starts at a breakpoint: estimate its first step
    return samples, out, status, nfev


@njit(cache=True)
def run_esdirk(y0: FloatArray, edges: FloatArray, grid: FloatArray, h0: float, rtol: float,
               atol: float, max_step: float, coefs: FloatArray, lefts: FloatArray,
               lengths: FloatArray, sum_below: float, args: tuple, axial_stiffness: float,
               damping: float, a: FloatArray, c: FloatArray, e: FloatArray,
               alpha: FloatArray, gamma: float, embedded_order: int, monitor: FloatArray
               ) -> tuple[FloatArray, FloatArray, int, int]:
    """:func:`_integrate_run` with an ESDIRK tableau."""
    return _integrate_run(y0, edges, grid, h0, rtol, atol, max_step, coefs, lefts, lengths,
                          sum_below, args, axial_stiffness, damping, ESDIRK, a, c, e, alpha,
                          gamma, embedded_order, monitor)


@njit(cache=True)
def run_trbdf2(y0: FloatArray, edges: FloatArray, grid: FloatArray, h0: float, rtol: float,
               atol: float, max_step: float, coefs: FloatArray, lefts: FloatArray,
               lengths: FloatArray, sum_below: float, args: tuple, axial_stiffness: float,
               damping: float, monitor: FloatArray) -> tuple[FloatArray, FloatArray, int, int]:
    """:func:`_integrate_run` with TR-BDF2."""
    unused = np.zeros((1, 1))
    return _integrate_run(y0, edges, grid, h0, rtol, atol, max_step, coefs, lefts, lengths,
                          sum_below, args, axial_stiffness, damping, TRBDF2, unused,
                          unused[0], unused[0], unused, 0.0, 0, monitor)
