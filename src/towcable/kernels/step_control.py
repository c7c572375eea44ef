"""Step control shared by the compiled integrators (TR-BDF2, ESDIRK 4(3), DOPRI5):
status codes, the weighted RMS norm, step clamping and the next step's size."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

SUCCESS = 0
STEP_TOO_SMALL = -1
NON_FINITE = -2
SINGULAR = -3
#: a cable element went slack and the run asked to stop there
#: (:mod:`~towcable.kernels.slack_events`)
SLACK_STOP = -4


@njit(cache=True)
def wrms_norm(v: FloatArray, y0: FloatArray, y1: FloatArray, rtol: float, atol: float) -> float:
    """The weighted RMS norm of ``v`` with the scale ``atol + rtol max(|y0|, |y1|)``."""
    acc = 0.0
    for k in range(v.shape[0]):
        sc = atol + rtol * max(abs(y0[k]), abs(y1[k]))
        acc += (v[k] / sc) ** 2
    return math.sqrt(acc / v.shape[0])


@njit(cache=True)
def newton_blocks(nb: int, b: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray,
                                             FloatArray]:
    """Storage of the block-tridiagonal Jacobian and of its factor: ``(lower, diag,
    upper, inv, gain)``, each ``(nb, b, b)`` (see :mod:`towcable.kernels.block_tridiagonal`)."""
    return (np.zeros((nb, b, b)), np.zeros((nb, b, b)), np.zeros((nb, b, b)),
            np.zeros((nb, b, b)), np.zeros((nb, b, b)))


@njit(cache=True)
def samples_at_start(samples: FloatArray, t_out: FloatArray, t0: float, y: FloatArray
                     ) -> int:
    """Fill the samples at or before ``t0`` with the initial state; returns their count."""
    n_out = 0
    while n_out < t_out.shape[0] and t_out[n_out] <= t0:
        samples[n_out] = y
        n_out += 1
    return n_out


@njit(cache=True)
def clamp_step(t: float, h: float, t1: float) -> float:
    """``h`` shortened to land on ``t1`` (or stretched to it when within round-off)."""
    if t + h > t1 or t1 - (t + h) < 1e-12 * max(1.0, abs(t1)):
        return t1 - t
    return h


@njit(cache=True)
def step_too_small(t: float, h: float) -> bool:
    """Whether ``h`` [s] is below round-off at ``t``."""
    return h < 1e-12 * max(1.0, abs(t))


@njit(cache=True)
def next_step(h: float, factor: float, accepted: bool, max_step: float) -> float:
    """The next step from the controller's ``factor``, clipped to ``[0.2, 5]``; after an
    accepted step a change under 20 % is skipped, so the factorisation is reused."""
    factor = min(5.0, max(0.2, factor))
    if not accepted:
        return h * factor
    if 1.0 <= factor <= 1.2:
        factor = 1.0
    return min(h * factor, max_step)
