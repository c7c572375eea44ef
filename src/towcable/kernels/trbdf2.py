"""A compiled L-stable integrator for the lumped-mass cable: TR-BDF2 with error control.

Why not an off-the-shelf method: the cable has stiff, heavily damped axial modes
(eigenvalues to about -220 1/s for Table 1) *and* lightly damped transverse string modes
close to the imaginary axis (about -0.12 +- 5.5i).  BDF of order 3-5 (LSODA, BDF) is not
stable near the imaginary axis, so those codes keep cutting the step; explicit codes pay
for the axial modes.  TR-BDF2 (Bank et al. 1985; Hosea and Shampine, *Appl. Numer.
Math.* 20, 1996) is L-stable and second order, and both of its implicit stages use the
same Newton matrix ``I - (gamma / 2) h J``:

* stage 1, trapezoidal rule to ``t + gamma h``, ``gamma = 2 - sqrt(2)``;
* stage 2, BDF2 through ``t``, ``t + gamma h``, ``t + h``;
* error estimate: the stages' quadrature ``h (a f_n + b f_gamma + c f_{n+1})`` (exact for
  quadratics, so third order) minus the step, filtered through ``(I - (gamma/2) h J)^-1``
  as Shampine recommends for stiff problems.

The Jacobian is block-tridiagonal, computed by coloured finite differences (3 b right-hand
side evaluations whatever n, b = 4 in the plane and 6 in 3-D) and factored by block LU,
so a step costs O(n); it is kept
across steps while Newton converges in three iterations or fewer, and the factorisation
while the step size stays within 20 % of its own.  Within one
call the inputs (speed, aircraft acceleration, deployed length, reel speed) are single
polynomial pieces, evaluated in the kernel; everything runs without returning to Python.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from towcable.kernels.dense_output import hermite_fill
from towcable.kernels.multi_link_solver import (
    evaluate,
    initial_step,
    newton_solve,
    refresh_newton_matrix,
)
from towcable.kernels.slack_events import state_at, watch_step
from towcable.kernels.step_control import (
    NON_FINITE,
    SINGULAR,
    SLACK_STOP,
    STEP_TOO_SMALL,
    SUCCESS,
    clamp_step,
    newton_blocks,
    next_step,
    samples_at_start,
    step_too_small,
    wrms_norm,
)

FloatArray = NDArray[np.float64]

GAMMA = 2.0 - math.sqrt(2.0)
D = GAMMA / 2.0  # = (1 - gamma) / (2 - gamma)
W_B = 1.0 / (6.0 * GAMMA * (1.0 - GAMMA))
W_C = (2.0 - 3.0 * GAMMA) / (6.0 * (1.0 - GAMMA))
W_A = 1.0 - W_B - W_C
BDF_Z = 1.0 / (GAMMA * (2.0 - GAMMA))
BDF_Y = (1.0 - GAMMA) ** 2 / (GAMMA * (2.0 - GAMMA))

NEWTON_TOL = 0.03  # Newton increment, in units of the error tolerance


@njit(cache=True)
def _stage(t: float, guess: FloatArray, base: FloatArray, scale: float, lu_scale: float,
           y_ref: FloatArray, rtol: float, atol: float, inputs: FloatArray, lefts: FloatArray,
           lengths: FloatArray, sum_below: float, args: tuple, lower: FloatArray,
           inv: FloatArray, gain: FloatArray) -> tuple[FloatArray, bool, int]:
    """Simplified Newton for ``z = base + scale * f(t, z)`` with the matrix factored at
    ``lu_scale`` (possibly an earlier step's): ``(z, converged, n_rhs)``."""
    z = guess.copy()
    for it in range(8):
        fz = evaluate(t, z, inputs, lefts, lengths, sum_below, args)
        delta = base + scale * fz - z
        newton_solve(args, lower, lu_scale, inv, gain, delta)
        z += delta
        norm = wrms_norm(delta, y_ref, z, rtol, atol)
        if not math.isfinite(norm) or (it >= 5 and norm > NEWTON_TOL):
            return z, False, it + 1
        if norm <= NEWTON_TOL:
            return z, True, it + 1
    return z, False, 8


@njit(cache=True)
def integrate(
    y0: FloatArray, t0: float, t1: float, t_out: FloatArray, h0: float,
    rtol: float, atol: float, max_step: float,
    inputs: FloatArray, lefts: FloatArray, lengths: FloatArray, sum_below: float,
    args: tuple, monitor: FloatArray,
) -> tuple[FloatArray, FloatArray, float, int, int, int, int, float]:
    """Integrate the cable from ``t0`` to ``t1``; sample at ``t_out`` (cubic Hermite).
    ``monitor`` (:mod:`towcable.kernels.slack_events`) accounts slack at every accepted
    step, and may stop the run at the first slack instant (status ``SLACK_STOP``).

    Returns ``(y_end, samples, h_next, status, n_rhs, n_steps, n_rejected, t_reached)``.
    """
    n = y0.shape[0]
    nb = lengths.shape[0]
    lower, diag, upper, inv, gain = newton_blocks(nb, n // nb)  # 4 x 4 plane, 6 x 6 3-D
    samples = np.empty((t_out.shape[0], n))
    y = y0.copy()
    t = t0
    f0 = evaluate(t, y, inputs, lefts, lengths, sum_below, args)
    nfev = 1
    steps = 0
    rejected = 0
    if h0 <= 0.0:  # a restart at a breakpoint of the inputs: estimate the first step
        h0 = initial_step(t, y, f0, rtol, atol, 2, inputs, lefts, lengths, sum_below, args)
        nfev += 1
    h = min(h0, t1 - t0, max_step)
    n_out = samples_at_start(samples, t_out, t0, y)
    need_jac = True
    lu_scale = -1.0
    jacobian_at = -1  # accepted steps when the Jacobian was taken (its point: t, y)
    while t < t1:
        h = clamp_step(t, h, t1)
        if step_too_small(t, h):
            return y, samples[:n_out], h, STEP_TOO_SMALL, nfev, steps, rejected, t
        scale = D * h
        lu_scale, count, ok = refresh_newton_matrix(
            t, y, f0, need_jac, scale, lu_scale, inputs, lefts, lengths, sum_below, args,
            lower, diag, upper, inv, gain)
        nfev += count
        if need_jac:
            jacobian_at = steps
        need_jac = False
        if not ok:
            return y, samples[:n_out], h, SINGULAR, nfev, steps, rejected, t
        # Stage 1: trapezoidal rule to t + gamma h; stage 2: BDF2 through t, t + gamma h,
        # t + h.  Both solve z = base + scale * f(t_stage, z) with the same matrix.
        tg = t + GAMMA * h
        tn = t + h
        z, ok, count1 = _stage(tg, y + GAMMA * h * f0, y + scale * f0, scale, lu_scale, y,
                               rtol, atol, inputs, lefts, lengths, sum_below, args, lower, inv,
                               gain)
        nfev += count1
        y1 = z
        fz = f0
        count2 = 0
        if ok:
            fz = evaluate(tg, z, inputs, lefts, lengths, sum_below, args)
            nfev += 1
            y1, ok, count2 = _stage(tn, z + (1.0 - GAMMA) / GAMMA * (z - y),
                                    BDF_Z * z - BDF_Y * y, scale, lu_scale, y, rtol, atol,
                                    inputs, lefts, lengths, sum_below, args, lower, inv,
                                    gain)
            nfev += count2
        if not ok:
            # Newton failed: a smaller step, and a current Jacobian unless this one was
            # taken at this very point (recomputing it would give the same matrix).
            rejected += 1
            h *= 0.25
            need_jac = jacobian_at != steps
            continue
        if max(count1, count2) > 3:
            need_jac = True  # slow convergence: the Jacobian has aged
        f1 = evaluate(tn, y1, inputs, lefts, lengths, sum_below, args)
        nfev += 1
        est = h * (W_A * f0 + W_B * fz + W_C * f1) - (y1 - y)
        newton_solve(args, lower, lu_scale, inv, gain, est)
        err = wrms_norm(est, y, y1, rtol, atol)
        if not math.isfinite(err):
            return y, samples[:n_out], h, NON_FINITE, nfev, steps, rejected, t
        factor = 0.9 * err ** (-1.0 / 3.0) if err > 0 else 5.0
        if err <= 1.0:
            stop = watch_step(monitor, t, h, y, f0, y1, f1, inputs, lefts, lengths,
                              sum_below, args)
            if stop >= 0.0:  # the first slack instant, and the run stops there
                n_out = hermite_fill(samples, n_out, t_out, t, h, y, f0, y1, f1,
                                     until=stop)
                return (state_at(stop, t, h, y, f0, y1, f1), samples[:n_out], h,
                        SLACK_STOP, nfev, steps, rejected, stop)
            n_out = hermite_fill(samples, n_out, t_out, t, h, y, f0, y1, f1)
            t = tn
            y = y1
            f0 = f1
            steps += 1
        else:
            rejected += 1
        h = next_step(h, factor, err <= 1.0, max_step)
    return y, samples[:n_out], h, SUCCESS, nfev, steps, rejected, t
