"""A compiled fourth-order L-stable integrator for the lumped-mass cable: ESDIRK 4(3).

Same problem as :mod:`towcable.kernels.multi_link_solver` (stiff axial modes, lightly
damped transverse modes near the imaginary axis), same block-tridiagonal Newton algebra,
one order more per stage.  An ESDIRK ("explicit first stage, singly diagonally implicit
Runge-Kutta") method with ``s`` stages advances ``y_n`` by

    z_1 = y_n,   k_1 = f(t_n, y_n)
    z_i = y_n + h sum_{j<i} a_ij k_j + gamma h f(t_n + c_i h, z_i),   i = 2..s
    y_(n+1) = z_s   (stiffly accurate: b_j = a_sj, so L-stable when A-stable)

and every implicit stage solves with the same Newton matrix ``I - gamma h J``.  The error
estimate is ``h sum_j e_j k_j``, the difference from an embedded solution one order lower.
Stage derivatives are taken from the stage equation, ``k_i = (z_i - base_i) / (gamma h)``,
rather than by one more right-hand side each; the first stage's ``k_1`` is the previous
step's last (FSAL), and the Jacobian is always differenced about a freshly evaluated
``f(t_n, y_n)``.  Stage guesses use the predictor coefficients ``alpha``:
``z_i ~ y_n + h sum_{j<i} alpha_ij k_j``.

Tableaux (``TABLEAUX``): Kvaerno's 4(3) method with 5 stages and ``gamma = 0.5728``
(A. Kvaerno, *BIT* 44, 489-502, 2004), stiffly accurate and L-stable, with an embedded
third-order solution, stage 4 at ``c = 1`` (A-stable, ``|R(-inf)| = 0.55``; the estimate
is therefore filtered through the Newton matrix, ``(I - gamma h J)^-1``, as Shampine
recommends).  ``tests/test_esdirk.py`` checks the order conditions and the stability.

Step control: the elementary controller ``0.9 err^(-1/4)`` capped by Gustafsson's
predictive one (as in Radau5), which keeps the step from growing into rejections while
the error rises after a breakpoint; the step is held when the change would be under 20 %
(the factorisation is then reused).  Newton stops on the contraction-rate estimate of the
error left (Hairer and Wanner), so a good guess converges in one iteration.  After a
breakpoint (``h0 <= 0``) the first step is estimated
(:func:`towcable.kernels.multi_link_solver.initial_step`) rather than carried over, which
removed most rejections.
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


def _kvaerno43() -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, float, int]:
    """Kvaerno's ESDIRK 4(3), 5 stages: ``(a, c, e, alpha, gamma, embedded order)``."""
    g = 0.5728160625

    def poly(*coef: float) -> float:
        return float(np.polyval(coef, g))

    a = np.zeros((5, 5))
    a[1, :2] = g, g
    a[2, :2] = (poly(144, -180, 81, -15, 1) * g / poly(12, -6, 1) ** 2,
                poly(-36, 39, -15, 2) * g / poly(12, -6, 1) ** 2)
    a[3, :3] = (poly(-144, 396, -330, 117, -18, 1) / (12 * g ** 2 * poly(12, -9, 2)),
                poly(72, -126, 69, -15, 1) / (12 * g ** 2 * poly(3, -1)),
                poly(-6, 6, -1) * poly(12, -6, 1) ** 2
                / (12 * g ** 2 * poly(12, -9, 2) * poly(3, -1)))
    a[4, :4] = (poly(288, -312, 120, -18, 1) / (48 * g ** 2 * poly(12, -9, 2)),
                poly(24, -12, 1) / (48 * g ** 2 * poly(3, -1)),
                -poly(12, -6, 1) ** 3
                / (48 * g ** 2 * poly(3, -1) * poly(12, -9, 2) * poly(6, -6, 1)),
                poly(-24, 36, -12, 1) / poly(24, -24, 4))
    for i in range(1, 5):
        a[i, i] = g
    c = a.sum(axis=1)
    e = a[4] - a[3]  # main (stage 5) minus embedded (stage 4) solution
    alpha = np.zeros((5, 5))
    alpha[1, 0] = 1.0
    theta1 = c[2] / c[1]
    alpha[2, :2] = 1.0 - theta1, theta1
    theta2 = (c[3] - c[1]) / (c[2] - c[1])
    alpha[3, 1:3] = 1.0 - theta2, theta2
    alpha[4, :4] = a[3, :4]
    alpha[4, 3] = g
    return a, c, e, alpha, g, 3


TABLEAUX = {"ESDIRK43": _kvaerno43()}

NEWTON_KAPPA = 0.3  # the iteration error left in a stage, in units of the tolerance
MAX_NEWTON = 7


@njit(cache=True)
def _stage_solve(t: float, z: FloatArray, base: FloatArray, scale: float, lu_scale: float,
                 weights: FloatArray, eta: float,
                 inputs: FloatArray, lefts: FloatArray, lengths: FloatArray, sum_below: float,
                 args: tuple, lower: FloatArray, inv: FloatArray, gain: FloatArray
                 ) -> tuple[bool, int, float]:
    """Simplified Newton, in place on the guess ``z``, for ``z = base + scale f(t, z)``
    with the matrix factored at ``lu_scale``.  Stops when the error left, estimated from
    the observed contraction ``theta`` as ``theta / (1 - theta) |dz|`` (Hairer and
    Wanner, *Solving ODEs II*, sec. IV.8), is below ``NEWTON_KAPPA``; ``eta`` carries the
    last contraction factor over to the first iteration; ``weights`` are the inverse
    error scales of the step, ``1 / (atol + rtol |y_n|)``.  Returns ``(converged,
    iterations, eta)``."""
    n = z.shape[0]
    delta = np.empty(n)
    previous = 0.0
    for it in range(MAX_NEWTON):
        fz = evaluate(t, z, inputs, lefts, lengths, sum_below, args)
        for m in range(n):
            delta[m] = base[m] + scale * fz[m] - z[m]
        newton_solve(args, lower, lu_scale, inv, gain, delta)
        acc = 0.0
        for m in range(n):
            z[m] += delta[m]
            acc += (delta[m] * weights[m]) ** 2
        norm = math.sqrt(acc / n)
        if not math.isfinite(norm):
            return False, it + 1, eta
        if it > 0:
            theta = norm / previous
            if theta >= 0.99:
                return False, it + 1, eta
            # the iterations still needed would not converge in time
            if theta ** (MAX_NEWTON - 1 - it) / (1.0 - theta) * norm > NEWTON_KAPPA:
                return False, it + 1, eta
            eta = theta / (1.0 - theta)
        if norm == 0.0 or eta * norm <= NEWTON_KAPPA:
            return True, it + 1, eta
        previous = norm
    return False, MAX_NEWTON, eta


@njit(cache=True)
def integrate_esdirk(
    y0: FloatArray, t0: float, t1: float, t_out: FloatArray, h0: float,
    rtol: float, atol: float, max_step: float,
    inputs: FloatArray, lefts: FloatArray, lengths: FloatArray, sum_below: float,
    args: tuple, a: FloatArray, c: FloatArray, e: FloatArray, alpha: FloatArray,
    gamma: float, embedded_order: int, monitor: FloatArray,
) -> tuple[FloatArray, FloatArray, float, int, int, int, int, float]:
    """Integrate the cable from ``t0`` to ``t1`` with an ESDIRK tableau; sample at
    ``t_out`` (cubic Hermite).  Arguments and returns as
    :func:`towcable.kernels.trbdf2.integrate`, plus the tableau."""
    n = y0.shape[0]
    nb = lengths.shape[0]
    s = c.shape[0]
    lower, diag, upper, inv, gain = newton_blocks(nb, n // nb)
    samples = np.empty((t_out.shape[0], n))
    k = np.empty((s, n))
    base = np.empty(n)
    guess = np.empty(n)
    est = np.empty(n)
    weights = np.empty(n)
    y_prev = np.empty(n)
    f_prev = np.empty(n)
    h_prev = -1.0
    y = y0.copy()
    t = t0
    f0 = evaluate(t, y, inputs, lefts, lengths, sum_below, args)
    f0_exact = True
    nfev = 1
    steps = 0
    rejected = 0
    if h0 <= 0.0:  # a restart at a breakpoint of the inputs: estimate the first step
        h0 = initial_step(t, y, f0, rtol, atol, embedded_order + 1, inputs, lefts, lengths,
                          sum_below, args)
        nfev += 1
    h = min(h0, t1 - t0, max_step)
    n_out = samples_at_start(samples, t_out, t0, y)
    eta = 1.0
    err_prev = 1.0
    need_jac = True
    lu_scale = -1.0
    jacobian_at = -1  # accepted steps when the Jacobian was taken (its point: t, y)
    power = -1.0 / (embedded_order + 1.0)
    while t < t1:
        h = clamp_step(t, h, t1)
        if step_too_small(t, h):
            return y, samples[:n_out], h, STEP_TOO_SMALL, nfev, steps, rejected, t
        scale = gamma * h
        if need_jac and not f0_exact:
            f0 = evaluate(t, y, inputs, lefts, lengths, sum_below, args)
            nfev += 1
            f0_exact = True
        lu_scale, count, ok = refresh_newton_matrix(
            t, y, f0, need_jac, scale, lu_scale, inputs, lefts, lengths, sum_below, args,
            lower, diag, upper, inv, gain)
        nfev += count
        if need_jac:
            jacobian_at = steps
        need_jac = False
        if not ok:
            return y, samples[:n_out], h, SINGULAR, nfev, steps, rejected, t
        k[0] = f0
        for m in range(n):
            weights[m] = 1.0 / (atol + rtol * abs(y[m]))
        slowest = 0
        z = y
        use_prev = h_prev > 0.0  # else the tableau's predictor (a piece's first step)
        for i in range(1, s):
            if use_prev:
                # cubic Hermite through the previous step, extrapolated to the stage time
                u = (t + c[i] * h - (t - h_prev)) / h_prev
                w00 = (1 + 2 * u) * (1 - u) ** 2
                w10 = u * (1 - u) ** 2 * h_prev
                w01 = u * u * (3 - 2 * u)
                w11 = u * u * (u - 1) * h_prev
            for m in range(n):
                acc = 0.0
                for j in range(i):
                    acc += a[i, j] * k[j, m]
                base[m] = y[m] + h * acc
                if use_prev:
                    guess[m] = w00 * y_prev[m] + w10 * f_prev[m] + w01 * y[m] + w11 * k[0, m]
                else:
                    acc = 0.0
                    for j in range(i):
                        acc += alpha[i, j] * k[j, m]
                    guess[m] = y[m] + h * acc
            z = guess.copy()
            ok, count, eta = _stage_solve(t + c[i] * h, z, base, scale, lu_scale, weights,
                                          max(eta, 1e-16) ** 0.8, inputs, lefts, lengths,
                                          sum_below, args, lower, inv, gain)
            nfev += count
            slowest = max(slowest, count)
            if not ok:
                break
            inv_scale = 1.0 / scale
            for m in range(n):
                k[i, m] = (z[m] - base[m]) * inv_scale
        if not ok:
            # Newton failed: a smaller step, and a current Jacobian unless this one was
            # taken at this very point (recomputing it would give the same matrix).
            rejected += 1
            h *= 0.25
            need_jac = jacobian_at != steps
            continue
        if slowest > 3:
            need_jac = True  # slow convergence: the Jacobian has aged
        for m in range(n):
            acc = 0.0
            for j in range(s):
                acc += e[j] * k[j, m]
            est[m] = h * acc
        # filtered through the Newton matrix (Shampine): stiff components of the
        # estimate are damped as the method damps them
        newton_solve(args, lower, lu_scale, inv, gain, est)
        err = wrms_norm(est, y, z, rtol, atol)
        if not math.isfinite(err):
            return y, samples[:n_out], h, NON_FINITE, nfev, steps, rejected, t
        factor = 0.9 * err ** power if err > 0 else 5.0
        if err <= 1.0 and h_prev > 0.0:
            # predictive control (Gustafsson 1994, as in Radau5): do not grow the step as
            # fast when the error grows from step to step (after a breakpoint's kink)
            predicted = 0.9 * (h / h_prev) * (err_prev / max(err, 1e-10)) ** (-power) \
                * err ** power
            factor = min(factor, predicted)
        if err <= 1.0:
            stop = watch_step(monitor, t, h, y, f0, z, k[s - 1], inputs, lefts, lengths,
                              sum_below, args)
            if stop >= 0.0:  # the first slack instant, and the run stops there
                n_out = hermite_fill(samples, n_out, t_out, t, h, y, f0, z, k[s - 1],
                                     until=stop)
                return (state_at(stop, t, h, y, f0, z, k[s - 1]), samples[:n_out], h,
                        SLACK_STOP, nfev, steps, rejected, stop)
            err_prev = max(err, 1e-2)
            n_out = hermite_fill(samples, n_out, t_out, t, h, y, f0, z, k[s - 1])
            y_prev[:] = y
            f_prev[:] = f0
            h_prev = h
            t = t + h
            y = z
            f0 = k[s - 1].copy()
            f0_exact = False
            steps += 1
        else:
            rejected += 1
        h = next_step(h, factor, err <= 1.0, max_step)
    return y, samples[:n_out], h, SUCCESS, nfev, steps, rejected, t
