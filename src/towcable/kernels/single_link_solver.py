"""A compiled Dormand-Prince 5(4) integrator for the single-link model (eqs. 1-6).

The simple models differ only in how p1 and the cable length are given, and for a
prescribed maneuver both are known functions of time.  So every variant reaches this
kernel as piecewise polynomials in time (arrays ``x``, ``c`` laid out as in
:class:`towcable.case.piecewise.Piecewise`):

* ``p1(t, q) = p1_base(t) + gain_on * s(t) * l / (K1 + K2 / l) * thetadot`` (eq. 21
  when ``gain_on``, with the calibrated model's swing-damping schedule ``s(t)``, else 1;
  the exact replay's p1(t) or a constant otherwise);
* the length either follows the reel (``length_mode = 0``: ``lddot = (1 + p2) u2(t)``,
  a state), is imposed (``length_mode = 1``: ``l(t)`` with its derivatives), or is imposed
  and breathes in gusts (``length_mode = 2``: ``l = l_s(t) (1 + eta)``, where the states
  4 and 5 are ``eta`` and its rate, a critically damped second-order filter of the
  payload's gust, docs/calibration.md).

The payload's drag meets its gust times the admittances ``(a_u, a_w)`` (1 but for the
calibrated model's gust terms).

Dormand and Prince (1980) coefficients, as in scipy's RK45; error control on the embedded
4th-order solution; samples by cubic Hermite interpolation between steps (FSAL gives
both end slopes).  A lookup at the end of the integration interval takes the left
polynomial piece, so a maneuver breakpoint is approached from the side the step lives on.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from towcable.kernels.dense_output import hermite_fill
from towcable.kernels.gust_field import gust_at
from towcable.kernels.single_link import (
    matched_p1,
    theta_acceleration,
    theta_acceleration_in_gust,
)
from towcable.kernels.step_control import NON_FINITE, STEP_TOO_SMALL, SUCCESS

FloatArray = NDArray[np.float64]

C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
])
B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])


@njit(cache=True)
def ppoly(x: FloatArray, c: FloatArray, t: float, t_end: float, nu: int) -> float:
    """Value (``nu = 0``) or derivative of a piecewise polynomial at ``t``; the left piece
    at ``t_end``."""
    i = int(np.searchsorted(x, t, side="right")) - 1
    if i > 0 and t >= t_end and x[i] >= t_end:
        i -= 1
    i = min(max(i, 0), c.shape[1] - 1)
    s = t - x[i]
    k = c.shape[0]
    acc = 0.0
    for m in range(k):
        p = k - 1 - m
        if p < nu:
            continue
        coef = c[m, i]
        for j in range(nu):
            coef *= p - j
        acc += coef * s ** (p - nu)
    return acc


@njit(cache=True)
def link_length(t: float, q: FloatArray, t_end: float, polys: tuple, consts: tuple,
                eta_acceleration: float) -> tuple[float, float, float]:
    """``(l, ldot, lddot)`` of the link at ``t`` in the imposed modes (1, 2); in mode 2
    ``eta_acceleration`` is the breathing's ``eta''``."""
    lx, lc = polys[6], polys[7]
    length = ppoly(lx, lc, t, t_end, 0)
    rate = ppoly(lx, lc, t, t_end, 1)
    accel = ppoly(lx, lc, t, t_end, 2)
    if consts[7] != 2:
        return length, rate, accel
    eta, eta_rate = q[4], q[5]
    return (length * (1.0 + eta), rate * (1.0 + eta) + length * eta_rate,
            accel * (1.0 + eta) + 2.0 * rate * eta_rate + length * eta_acceleration)


@njit(cache=True)
def evaluate(t: float, q: FloatArray, t_end: float, polys: tuple, consts: tuple
             ) -> tuple[FloatArray, float]:
    """``(dq/dt, p1)`` at ``t``; ``polys`` and ``consts`` as :func:`integrate` packs them.

    ``polys[10]`` is the gust field (:mod:`towcable.kernels.gust_field`): the payload,
    where the model's drag acts, samples it at its own position (``x - l sin theta``
    along the track, ``l cos theta`` below the aircraft)."""
    u1x, u1c, u2x, u2c, p1x, p1c, _, _, gx, gc, field = polys
    (gravity, base_drag, payload_mass, lumped_mass_per_length, gain_on, k1, k2, length_mode,
     length_scale, admit_u, admit_w, breathe_u, breathe_w, breathe_omega) = consts
    u1 = ppoly(u1x, u1c, t, t_end, 0)
    y = q.copy()
    if length_mode == 0:
        u2 = length_scale * ppoly(u2x, u2c, t, t_end, 0)
    else:
        y[4], y[5], u2 = link_length(t, q, t_end, polys, consts, 0.0)
    p1 = ppoly(p1x, p1c, t, t_end, 0)
    if gain_on:
        p1 += ppoly(gx, gc, t, t_end, 0) * matched_p1(0.0, y[4], y[3], k1, k2)
    mass = payload_mass + lumped_mass_per_length * y[4]
    out = np.empty(6)
    out[0] = y[1]
    out[1] = u1
    out[2] = y[3]
    gu = 0.0
    gw = 0.0
    if field[1].shape[0] == 0:
        out[3] = theta_acceleration(y[1], y[2], y[3], y[4], y[5], u1, gravity,
                                    base_drag * (1.0 + p1), mass)
    else:
        # the track runs east: the payload is l sin(theta) behind, at north 0
        gu, _, gw = gust_at(field, y[0] - y[4] * math.sin(y[2]), 0.0,
                            field[0][6] - y[4] * math.cos(y[2]))
        out[3] = theta_acceleration_in_gust(y[1], y[2], y[3], y[4], y[5], u1, gravity,
                                            base_drag * (1.0 + p1), mass, admit_u * gu,
                                            admit_w * gw)
    if length_mode == 2:  # the breathing: eta'' = w^2 (b_u g_u + b_w g_w - eta) - 2 w eta'
        out[4] = q[5]
        out[5] = (breathe_omega**2 * (breathe_u * gu + breathe_w * gw - q[4])
                  - 2.0 * breathe_omega * q[5])
    else:
        out[4] = y[5]
        out[5] = u2
    return out, p1


@njit(cache=True)
def integrate(y0: FloatArray, t0: float, t1: float, t_out: FloatArray, h0: float,
              rtol: float, atol: float, max_step: float, polys: tuple, consts: tuple
              ) -> tuple[FloatArray, FloatArray, float, int, int, float]:
    """Dormand-Prince 5(4) from ``t0`` to ``t1``, sampled at ``t_out``.

    Returns ``(y_end, samples (n_out, 6), h_next, status, n_rhs, t_reached)``.
    """
    samples = np.empty((t_out.shape[0], 6))
    n_out = 0
    while n_out < t_out.shape[0] and t_out[n_out] <= t0:
        samples[n_out] = y0
        n_out += 1
    y = y0.copy()
    t = t0
    k = np.empty((7, 6))
    f0, _ = evaluate(t, y, t1, polys, consts)
    nfev = 1
    h = min(h0, t1 - t0, max_step)
    while t < t1:
        if t + h > t1 or t1 - (t + h) < 1e-12 * max(1.0, abs(t1)):
            h = t1 - t
        if h < 1e-13 * max(1.0, abs(t)):
            return y, samples[:n_out], h, STEP_TOO_SMALL, nfev, t
        k[0] = f0
        for s in range(1, 7):
            ys = y.copy()
            for j in range(s):
                if A[s, j] != 0.0:
                    ys += h * A[s, j] * k[j]
            k[s], _ = evaluate(t + C[s] * h, ys, t1, polys, consts)
        nfev += 6
        y1 = y.copy()
        for s in range(7):
            if B[s] != 0.0:
                y1 += h * B[s] * k[s]
        acc = 0.0
        for i in range(6):
            e = 0.0
            for s in range(7):
                e += E[s] * k[s, i]
            sc = atol + rtol * max(abs(y[i]), abs(y1[i]))
            acc += (h * e / sc) ** 2
        err = math.sqrt(acc / 6.0)
        if not math.isfinite(err):
            return y, samples[:n_out], h, NON_FINITE, nfev, t
        if err <= 1.0:
            f1 = k[6]
            tn = t + h
            n_out = hermite_fill(samples, n_out, t_out, t, h, y, f0, y1, f1)
            t = tn
            y = y1
            f0 = f1.copy()
            factor = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** -0.2)
            h = min(h * factor, max_step)
        else:
            h *= max(0.2, 0.9 * err ** -0.2)
    return y, samples[:n_out], h, SUCCESS, nfev, t


#: Rows of :func:`sample_outputs`.
OUTPUT_ROWS = ("chord_length", "cable_rate", "theta_acceleration", "cable_acceleration", "p1",
               "aircraft_acceleration", "reel_acceleration", "tip_behind", "tip_below",
               "tip_behind_rate", "tip_below_rate", "tip_behind_acceleration",
               "tip_below_acceleration")


@njit(cache=True)
def sample_outputs(t: FloatArray, samples: FloatArray, t_end: float, polys: tuple,
                   consts: tuple) -> FloatArray:
    """Per sample, the rows named in :data:`OUTPUT_ROWS`: ``l, ldot, thetaddot, lddot,
    p1, u1, u2`` (``u2`` is the reel's own acceleration, before any ``1 + p2`` scaling)
    and the tip's position, velocity and acceleration behind and below the aircraft
    (eq. 8 and its exact time derivatives from the right-hand side)."""
    out = np.empty((13, t.shape[0]))
    for i in range(t.shape[0]):
        dq, p1 = evaluate(t[i], samples[i], t_end, polys, consts)
        y = samples[i]
        if consts[7] == 0:
            length, ldot, lddot = y[4], y[5], dq[5]
        else:
            length, ldot, lddot = link_length(t[i], y, t_end, polys, consts,
                                              dq[5] if consts[7] == 2 else 0.0)
        theta, thetadot, thetadd = y[2], y[3], dq[3]
        sn, cs = math.sin(theta), math.cos(theta)
        out[0, i] = length
        out[1, i] = ldot
        out[2, i] = thetadd
        out[3, i] = lddot
        out[4, i] = p1
        out[5, i] = dq[1]
        out[6, i] = ppoly(polys[2], polys[3], t[i], t_end, 0)
        out[7, i] = length * sn
        out[8, i] = length * cs
        out[9, i] = ldot * sn + length * thetadot * cs
        out[10, i] = ldot * cs - length * thetadot * sn
        out[11, i] = (lddot * sn + 2 * ldot * thetadot * cs
                      + length * (thetadd * cs - thetadot**2 * sn))
        out[12, i] = (lddot * cs - 2 * ldot * thetadot * sn
                      - length * (thetadd * sn + thetadot**2 * cs))
    return out


@njit(cache=True)
def integrate_grid(y0: FloatArray, edges: FloatArray, grid: FloatArray, h0: float,
                   rtol: float, atol: float, max_step: float, polys: tuple, consts: tuple
                   ) -> tuple[FloatArray, int, int]:
    """Every segment ``[edges[i], edges[i + 1]]`` in turn (no input breakpoint inside
    one), the step size handed on as :func:`towcable.simulation.simulate.simulate` does; samples
    on ``grid`` (``grid[0] = edges[0]``).  Returns ``(samples (n_t, 6), status, n_rhs)``."""
    samples = np.full((grid.shape[0], 6), np.nan)
    samples[0] = y0
    y = y0.copy()
    h = h0
    nfev = 0
    k = 1
    for i in range(edges.shape[0] - 1):
        a, b = edges[i], edges[i + 1]
        j = k
        while j < grid.shape[0] and grid[j] <= b:
            j += 1
        y, part, h, status, n, _ = integrate(y, a, b, grid[k:j], h, rtol, atol, max_step,
                                             polys, consts)
        nfev += n
        samples[k:k + part.shape[0]] = part
        if status != SUCCESS:
            return samples, status, nfev
        k = j
    return samples, SUCCESS, nfev


@njit(cache=True)
def integrate_grid_outputs(y0: FloatArray, edges: FloatArray, grid: FloatArray, h0: float,
                           rtol: float, atol: float, max_step: float, polys: tuple,
                           consts: tuple) -> tuple[FloatArray, FloatArray, int, int]:
    """:func:`integrate_grid` and :func:`sample_outputs` in one compiled call: a whole
    simple-model run with no Python between segments.  Each segment's samples are
    evaluated with its own end as ``t_end`` (a sample on a breakpoint sees the inputs of
    the segment it ends), as the segment-by-segment path does.  Returns ``(samples
    (n_t, 6), outputs (13, n_t), status, n_rhs)``; the outputs are valid on ``SUCCESS``."""
    samples, status, nfev = integrate_grid(y0, edges, grid, h0, rtol, atol, max_step,
                                           polys, consts)
    extra = np.empty((13, grid.shape[0]))
    if status != SUCCESS:
        return samples, extra, status, nfev
    extra[:, :1] = sample_outputs(grid[:1], samples[:1], grid[0], polys, consts)
    k = 1
    for i in range(edges.shape[0] - 1):
        b = edges[i + 1]
        j = k
        while j < grid.shape[0] and grid[j] <= b:
            j += 1
        if j > k:
            extra[:, k:j] = sample_outputs(grid[k:j], samples[k:j], grid[j - 1], polys,
                                           consts)
        k = j
    return samples, extra, status, nfev


@njit(cache=True)
def integrate_parameter_sets(y0: FloatArray, parameters: FloatArray, p1e: FloatArray,
                             gain_on: bool, edges: FloatArray, grid: FloatArray, h0: float,
                             rtol: float, atol: float, u1x: FloatArray,
                             u1c: FloatArray, u2x: FloatArray, u2c: FloatArray,
                             p1x: FloatArray, lx: FloatArray, lc: FloatArray,
                             gx: FloatArray, gc: FloatArray, field: tuple
                             ) -> tuple[FloatArray, NDArray[np.int64], NDArray[np.int64]]:
    """Many runs of one maneuver, one row of ``parameters`` each: gravity, base drag
    factor, payload mass, lumped mass per length, K1, K2, length scale ``1 + p2`` and the
    largest step; ``p1e`` the constant part of p1 per run.  Returns samples ``(runs, n_t, 6)``,
    statuses and RHS counts."""
    runs = y0.shape[0]
    out = np.empty((runs, grid.shape[0], 6))
    status = np.empty(runs, dtype=np.int64)
    nfev = np.empty(runs, dtype=np.int64)
    for r in range(runs):
        p1c = np.full((1, 1), p1e[r])
        polys = (u1x, u1c, u2x, u2c, p1x, p1c, lx, lc, gx, gc, field)
        q = parameters[r]
        consts = (q[0], q[1], q[2], q[3], gain_on, q[4], q[5], 0, q[6], 1.0, 1.0, 0.0, 0.0,
                  0.0)
        out[r], status[r], nfev[r] = integrate_grid(y0[r], edges, grid, h0, rtol, atol,
                                                    q[7], polys, consts)
    return out, status, nfev
