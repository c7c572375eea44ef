"""The lumped-mass cable as the compiled integrators see it: its inputs in one polynomial
piece, its right-hand side, coloured finite-difference Jacobian and block-tridiagonal
Newton matrix, first step, sampled outputs and slack check.

The integrators on it: TR-BDF2 (:mod:`towcable.kernels.trbdf2`) and ESDIRK 4(3)
(:mod:`towcable.kernels.esdirk`), with the shared step control of
:mod:`towcable.kernels.step_control`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numba.extending import overload
from numpy.typing import NDArray

from towcable.kernels import block_tridiagonal as bt
from towcable.kernels.gust_field import node_gusts
from towcable.kernels.multi_link import element_tensions
from towcable.kernels.multi_link import rhs_in_gusts as cable_rhs
from towcable.kernels.multi_link_3d import element_tensions_3d
from towcable.kernels.multi_link_3d import rhs_3d_in_gusts as rhs_3d
from towcable.kernels.step_control import wrms_norm

FloatArray = NDArray[np.float64]

@njit(cache=True)
def horner(coef: FloatArray, x: float) -> float:
    """A polynomial piece ``coef`` (highest power first) at ``x``, by Horner's rule."""
    acc = 0.0
    for c in coef:
        acc = acc * x + c
    return acc


@njit(cache=True)
def horner_rate(coef: FloatArray, x: float) -> float:
    """Derivative of :func:`horner`'s polynomial at ``x``."""
    acc = 0.0
    m = coef.shape[0]
    for k in range(m - 1):
        acc = acc * x + (m - 1 - k) * coef[k]
    return acc


@njit(cache=True)
def spatial_inputs(t: float, inputs: FloatArray, lefts: FloatArray
                   ) -> tuple[float, float, float, float, float, float, float, float, float]:
    """The nine input rows of a 3-D run at ``t``: airspeed [m/s], its rate ``u1``
    [m/s^2], deployed length [m], reel speed [m/s], turn rate ``omega`` [rad/s] and its
    rate [rad/s^2], the air mass's acceleration along and across the heading [m/s^2]
    (east and north rotated by the heading, counter-clockwise from east) and the vertical
    wind [m/s].  Shared by the 3-D cable and the spherical pendulum."""
    heading = horner(inputs[5], t - lefts[5])
    we = horner(inputs[6], t - lefts[6])
    wn = horner(inputs[7], t - lefts[7])
    c, s = math.cos(heading), math.sin(heading)
    return (horner(inputs[0], t - lefts[0]), horner(inputs[1], t - lefts[1]),
            horner(inputs[2], t - lefts[2]), horner(inputs[3], t - lefts[3]),
            horner(inputs[4], t - lefts[4]), horner_rate(inputs[4], t - lefts[4]),
            c * we + s * wn, -s * we + c * wn, horner(inputs[8], t - lefts[8]))


#: Length of the plane cable's kernel arguments: the constants
#: (:meth:`towcable.case.constants.CableConstants.kernel_args`) and the gust field
#: (:mod:`towcable.kernels.gust_field`; no layers in still air).  A 3-D cable's carry one more,
#: :data:`SPATIAL` (:func:`spatial_args`): the right-hand side is chosen from the
#: arguments' type when a kernel is compiled, so that a plane run compiles only the plane
#: cable (about 4 s of a first run's compilation) and a 3-D run only the 3-D one.
CONSTANTS = 12
PLANE_ARGS = CONSTANTS + 1
SPATIAL = 1
#: The input row of the distance flown through the air mass [m] (plane, 3-D).
DISTANCE_ROW = 4
SPATIAL_DISTANCE_ROW = 9
#: The input rows of the aircraft's position in the air mass, east and north [m] (3-D;
#: a plane run's track runs east at the distance flown).
TRACK_EAST_ROW = 10
TRACK_NORTH_ROW = 11
#: The input row of the heading [rad from east, counter-clockwise] (3-D).
HEADING_ROW = 5


def spatial_args(args: tuple[Any, ...]) -> tuple[Any, ...]:
    """A 3-D cable's kernel arguments: the plane ones (constants and gust field) and the
    :data:`SPATIAL` marker."""
    if len(args) != PLANE_ARGS:
        raise ValueError(f"kernel arguments: {len(args)}, not the plane's {PLANE_ARGS}")
    return (*args, SPATIAL)


def _cable_rate(t: float, y: FloatArray, inputs: FloatArray, lefts: FloatArray,
                lengths: FloatArray, sum_below: float, args: tuple[Any, ...],
                gusts: FloatArray) -> FloatArray:
    """Compiled only (see the overload below)."""
    raise NotImplementedError("the cable's right-hand side runs compiled, in evaluate")


def _state_gusts(t: float, y: FloatArray, inputs: FloatArray, lefts: FloatArray,
                 args: tuple[Any, ...]) -> FloatArray:
    """Compiled only: the gusts at the aircraft and every node of ``y`` at ``t``."""
    raise NotImplementedError("compiled only")


@overload(_state_gusts)
def _state_gusts_for(t: Any, y: Any, inputs: Any, lefts: Any, args: Any) -> Any:
    if len(args) == PLANE_ARGS:
        def plane(t: Any, y: Any, inputs: Any, lefts: Any, args: Any) -> Any:
            distance = horner(inputs[DISTANCE_ROW], t - lefts[DISTANCE_ROW])
            return node_gusts(args[CONSTANTS], distance, 0.0, 0.0, y, 2)
        return plane

    def spatial(t: Any, y: Any, inputs: Any, lefts: Any, args: Any) -> Any:
        return node_gusts(args[CONSTANTS],
                          horner(inputs[TRACK_EAST_ROW], t - lefts[TRACK_EAST_ROW]),
                          horner(inputs[TRACK_NORTH_ROW], t - lefts[TRACK_NORTH_ROW]),
                          horner(inputs[HEADING_ROW], t - lefts[HEADING_ROW]), y, 3)
    return spatial


@overload(_cable_rate)
def _cable_rate_for(t: Any, y: Any, inputs: Any, lefts: Any, lengths: Any, sum_below: Any,
                    args: Any, gusts: Any) -> Any:
    """The plane or the 3-D right-hand side, by the length of ``args`` (a type)."""
    if len(args) == PLANE_ARGS:
        # numba wants the typing function's signature, annotations included
        def plane(t: Any, y: Any, inputs: Any, lefts: Any, lengths: Any, sum_below: Any,
                  args: Any, gusts: Any) -> Any:
            speed = horner(inputs[0], t - lefts[0])
            u1 = horner(inputs[1], t - lefts[1])
            lengths[0] = horner(inputs[2], t - lefts[2]) - sum_below
            rate = horner(inputs[3], t - lefts[3])
            return cable_rhs(y, lengths, rate, speed, u1, gusts, *args[:CONSTANTS])
        return plane

    def spatial(t: Any, y: Any, inputs: Any, lefts: Any, lengths: Any, sum_below: Any,
                args: Any, gusts: Any) -> Any:
        speed, u1, length, rate, omega, omega_rate, wind_ax, wind_ay, wind_up = \
            spatial_inputs(t, inputs, lefts)
        lengths[0] = length - sum_below
        return rhs_3d(y, lengths, rate, speed, u1, omega, omega_rate, wind_ax, wind_ay,
                      wind_up, gusts, *args[:CONSTANTS])
    return spatial


def newton_factor(args: tuple[Any, ...], lower: FloatArray, diag: FloatArray,
                  upper: FloatArray, scale: float, inv: FloatArray, gain: FloatArray
                  ) -> bool:
    """:func:`towcable.kernels.block_tridiagonal.factor` with the block size (4 in the
    plane, 6 in 3-D) fixed when compiled, from ``args`` as in :func:`evaluate`, so that a
    plane run compiles only the 4 x 4 factorisation.  Compiled only."""
    raise NotImplementedError("compiled only")


def newton_solve(args: tuple[Any, ...], lower: FloatArray, scale: float, inv: FloatArray,
                 gain: FloatArray, rhs: FloatArray) -> None:
    """:func:`towcable.kernels.block_tridiagonal.solve`, the block size fixed as in
    :func:`newton_factor`.  Compiled only."""
    raise NotImplementedError("compiled only")


def _block_size(args: Any) -> int:
    """Newton block size for kernel arguments of this (numba) type: 4 plane, 6 in 3-D."""
    return 4 if len(args) == PLANE_ARGS else 6


@overload(newton_factor)
def _newton_factor_for(args: Any, lower: Any, diag: Any, upper: Any, scale: Any, inv: Any,
                       gain: Any) -> Any:
    b = _block_size(args)

    def factor(args: Any, lower: Any, diag: Any, upper: Any, scale: Any, inv: Any,
               gain: Any) -> Any:
        if diag.shape[1] != b:
            raise ValueError("Newton blocks of another size than the cable's")
        return bt.factor_blocks(lower, diag, upper, scale, inv, gain, b)
    return factor


@overload(newton_solve)
def _newton_solve_for(args: Any, lower: Any, scale: Any, inv: Any, gain: Any, rhs: Any
                      ) -> Any:
    b = _block_size(args)

    def solve(args: Any, lower: Any, scale: Any, inv: Any, gain: Any, rhs: Any) -> Any:
        if inv.shape[1] != b:
            raise ValueError("Newton blocks of another size than the cable's")
        bt.solve_blocks(lower, scale, inv, gain, rhs, b)
    return solve


@njit(cache=True)
def evaluate(t: float, y: FloatArray, inputs: FloatArray, lefts: FloatArray,
             lengths: FloatArray, sum_below: float, args: tuple) -> FloatArray:
    """The cable right-hand side at ``t`` with inputs from polynomial pieces.

    ``inputs`` rows: speed, aircraft acceleration, deployed length, reel speed, each the
    coefficients (highest power first) of a polynomial in ``t - lefts[row]``.  With
    :func:`spatial_args` (the 3-D cable, :func:`towcable.kernels.multi_link_3d.rhs_3d`)
    there are nine rows, the extra ones being turn rate [rad/s], heading [rad, from
    east, counter-clockwise], the air mass's acceleration east and north [m/s^2] and the
    vertical wind [m/s].
    """
    return _cable_rate(t, y, inputs, lefts, lengths, sum_below, args,
                       _state_gusts(t, y, inputs, lefts, args))


@njit(cache=True)
def fd_jacobian(t: float, y: FloatArray, f0: FloatArray, inputs: FloatArray,
                lefts: FloatArray, lengths: FloatArray, sum_below: float, args: tuple,
                lower: FloatArray, diag: FloatArray, upper: FloatArray) -> int:
    """Block-tridiagonal Jacobian by coloured forward differences; returns evaluations.

    The gusts are held at their values for ``y`` (their change with a node's position,
    sigma / L ~ 0.01 1/s, is far below the drag's): a Newton matrix needs no more, and the
    differences then cost no field lookups."""
    gusts = _state_gusts(t, y, inputs, lefts, args)
    nb = diag.shape[0]
    b = diag.shape[1]
    eps = math.sqrt(np.finfo(np.float64).eps)
    yp = y.copy()
    step = np.empty(nb)
    count = 0
    for colour in range(3):
        for comp in range(b):
            for i in range(colour, nb, 3):
                k = i * b + comp
                step[i] = eps * max(abs(y[k]), 1.0)
                yp[k] = y[k] + step[i]
            fp = _cable_rate(t, yp, inputs, lefts, lengths, sum_below, args, gusts)
            count += 1
            for i in range(colour, nb, 3):
                k = i * b + comp
                yp[k] = y[k]
                inv = 1.0 / step[i]
                for r in range(b):
                    diag[i, r, comp] = (fp[i * b + r] - f0[i * b + r]) * inv
                    if i > 0:
                        upper[i - 1, r, comp] = (fp[(i - 1) * b + r] - f0[(i - 1) * b + r]) * inv
                    if i < nb - 1:
                        lower[i + 1, r, comp] = (fp[(i + 1) * b + r] - f0[(i + 1) * b + r]) * inv
    return count


@njit(cache=True)
def refresh_newton_matrix(t: float, y: FloatArray, f0: FloatArray, need_jac: bool,
                          scale: float, lu_scale: float, inputs: FloatArray,
                          lefts: FloatArray, lengths: FloatArray, sum_below: float,
                          args: tuple, lower: FloatArray, diag: FloatArray,
                          upper: FloatArray, inv: FloatArray, gain: FloatArray
                          ) -> tuple[float, int, bool]:
    """Keep ``I - scale J`` factored: the Jacobian is recomputed when ``need_jac`` (Newton
    converged slowly, or a step failed), the factorisation when the step's ``scale`` is
    more than 20 % from the one it was made for (as Radau5 and ode15s do).  Returns
    ``(lu_scale, n_rhs, nonsingular)``."""
    count = 0
    if need_jac:
        count = fd_jacobian(t, y, f0, inputs, lefts, lengths, sum_below, args,
                            lower, diag, upper)
        lu_scale = -1.0
    if lu_scale <= 0.0 or abs(scale / lu_scale - 1.0) > 0.2:
        if not newton_factor(args, lower, diag, upper, scale, inv, gain):
            return lu_scale, count, False
        lu_scale = scale
    return lu_scale, count, True


@njit(cache=True)
def initial_step(t: float, y: FloatArray, f0: FloatArray, rtol: float, atol: float,
                 order: int, inputs: FloatArray, lefts: FloatArray, lengths: FloatArray,
                 sum_below: float, args: tuple) -> float:
    """First step after a jump in the inputs' derivatives (Hairer, Norsett and Wanner,
    *Solving ODEs I*, sec. II.4): from the norms of ``y``, ``f`` and a difference
    estimate of ``f'`` along an explicit Euler step, the ``h`` whose local error of
    ``order`` would be 1 % of the tolerance.  Costs one right-hand side."""
    d0 = wrms_norm(y, y, y, rtol, atol)
    d1 = wrms_norm(f0, y, y, rtol, atol)
    h = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    y1 = y + h * f0
    f1 = evaluate(t + h, y1, inputs, lefts, lengths, sum_below, args)
    d2 = wrms_norm(f1 - f0, y, y, rtol, atol) / h
    big = max(d1, d2)
    h1 = max(1e-6, 1e-3 * h) if big <= 1e-15 else (0.01 / big) ** (1.0 / (order + 1.0))
    return min(100.0 * h, h1)


@njit(cache=True)
def sample_outputs(t: FloatArray, samples: FloatArray, inputs: FloatArray, lefts: FloatArray,
                   lengths: FloatArray, sum_below: float, args: tuple,
                   axial_stiffness: float, damping: float) -> FloatArray:
    """Per sample (rows of ``samples``): the tip's acceleration (x, z in the plane; x, y,
    z in 3-D), the top tension and the smallest strain.

    Returns an array of shape ``(d + 2, n_samples)``, ``d`` = 2 or 3 dimensions.
    """
    b = samples.shape[1] // lengths.shape[0]
    d = b // 2
    k = samples.shape[1] - b
    out = np.empty((d + 2, t.shape[0]))
    for i in range(t.shape[0]):
        y = samples[i]
        dy = evaluate(t[i], y, inputs, lefts, lengths, sum_below, args)
        for c in range(d):
            out[c, i] = dy[k + d + c]
        rate = horner(inputs[3], t[i] - lefts[3])
        if d == 2:
            tens, strain = element_tensions(y, lengths, rate, axial_stiffness, damping)
        else:
            tens, strain = element_tensions_3d(y, lengths, rate, axial_stiffness, damping)
        out[d, i] = tens[0]
        out[d + 1, i] = strain.min()
    return out


@njit(cache=True)
def slack_and_peak(samples: FloatArray, below_top: FloatArray, top_lengths: FloatArray,
                   top_rates: FloatArray, axial_stiffness: float, damping: float
                   ) -> tuple[FloatArray, FloatArray]:
    """Per sample (rows of ``samples``, the plane's or the 3-D cable's states): how many
    elements are slack (shorter than unstrained) and the largest element tension [N];
    ``below_top`` are elements 1..n-1's unstrained lengths, ``top_lengths`` and
    ``top_rates`` element 0's at each sample."""
    n = below_top.shape[0] + 1
    d = samples.shape[1] // (2 * n)
    lengths = np.empty(n)
    lengths[1:] = below_top
    count = np.empty(samples.shape[0])
    peak = np.empty(samples.shape[0])
    for i in range(samples.shape[0]):
        lengths[0] = top_lengths[i]
        if d == 2:
            tens, strain = element_tensions(samples[i], lengths, top_rates[i],
                                            axial_stiffness, damping)
        else:
            tens, strain = element_tensions_3d(samples[i], lengths, top_rates[i],
                                               axial_stiffness, damping)
        count[i] = float(np.sum(strain < 0.0))
        peak[i] = tens.max()
    return count, peak
