"""Dense output shared by the compiled integrators: cubic Hermite between two steps."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@njit(cache=True)
def hermite_fill(samples: FloatArray, n_out: int, t_out: FloatArray, t: float, h: float,
                 y0: FloatArray, f0: FloatArray, y1: FloatArray, f1: FloatArray,
                 until: float = math.inf) -> int:
    """Fill ``samples[n_out:]`` for every ``t_out`` in ``(t, min(t + h, until)]`` from the
    step's end values and slopes (third-order accurate); returns the new ``n_out``."""
    last = min(t + h + 1e-12, until)
    while n_out < t_out.shape[0] and t_out[n_out] <= last:
        s = (t_out[n_out] - t) / h
        h00 = (1 + 2 * s) * (1 - s) ** 2
        h10 = s * (1 - s) ** 2
        h01 = s * s * (3 - 2 * s)
        h11 = s * s * (s - 1)
        samples[n_out] = h00 * y0 + h10 * h * f0 + h01 * y1 + h11 * h * f1
        n_out += 1
    return n_out
