"""A frozen gust field sampled at points, as numba kernels on plain arrays.

The field (built by :mod:`towcable.case.turbulence`) is a tuple ``(meta, unit, sigma, corr)``:

* ``meta = (start, spacing, lowest height, layer spacing, aircraft altitude)`` [m];
* ``unit[k, i, c]``: the B-spline coefficients of layer ``k``'s unit-variance field of
  component ``c`` (0: along track ``u``, forward; 1: lateral ``v``, to the right; 2:
  vertical ``w``, up) at along-track coordinate ``start + i * spacing``, periodic in ``i``;
* ``sigma[k, c]``: the layer's intensity [m/s];
* ``corr[k, c]``: the expected correlation of layers ``k`` and ``k + 1``'s unit fields.

Along the track the field is a uniform cubic B-spline on the samples (C2, so that an
adaptive integrator sees no jump in the forcing's first two derivatives; the generator
pre-filters the samples so that the spline passes through the field it means).  Between
layers the two unit fields are mixed linearly, the mix rescaled to unit variance with
``corr`` and scaled by the intensity interpolated to the height; above the top layer and
below the lowest the edge layer holds.  A field with no layers is still air.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def still_air() -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The field of no turbulence (no layers): every kernel returns zero gusts."""
    return (np.zeros(5), np.zeros((0, 4, 3)), np.zeros((0, 3)), np.zeros((0, 3)))


@njit(cache=True)
def gust_at(field: tuple, xi: float, height: float) -> tuple[float, float, float]:
    """The gust ``(u forward, v right, w up)`` [m/s] at along-track coordinate ``xi`` [m]
    in the air mass and ``height`` [m] above ground."""
    meta, unit, sigma, corr = field
    layers = unit.shape[0]
    if layers == 0:
        return 0.0, 0.0, 0.0
    n = unit.shape[1]
    p = (xi - meta[0]) / meta[1]
    base = math.floor(p)
    s = p - base
    i1 = int(base)
    if i1 < 1 or i1 >= n - 2:  # periodic: wrap only near the seam
        i1 %= n
    i0 = i1 - 1 if i1 > 0 else n - 1
    i2 = i1 + 1 if i1 + 1 < n else 0
    i3 = i2 + 1 if i2 + 1 < n else 0
    # the uniform cubic B-spline's weights at fraction s (C2 along the track)
    r = 1.0 - s
    s2 = s * s
    w0 = r * r * r / 6.0
    w1 = (3.0 * s2 * s - 6.0 * s2 + 4.0) / 6.0
    w2 = (3.0 * (s + s2 - s2 * s) + 1.0) / 6.0
    w3 = s2 * s / 6.0
    q = (height - meta[2]) / meta[3]
    if q <= 0.0:
        k, f = 0, 0.0
    elif q >= layers - 1:
        k, f = layers - 1, 0.0
    else:
        k = int(q)
        f = q - k
    lo = unit[k]
    u = w0 * lo[i0, 0] + w1 * lo[i1, 0] + w2 * lo[i2, 0] + w3 * lo[i3, 0]
    v = w0 * lo[i0, 1] + w1 * lo[i1, 1] + w2 * lo[i2, 1] + w3 * lo[i3, 1]
    w = w0 * lo[i0, 2] + w1 * lo[i1, 2] + w2 * lo[i2, 2] + w3 * lo[i3, 2]
    if f == 0.0:
        return sigma[k, 0] * u, sigma[k, 1] * v, sigma[k, 2] * w
    up = unit[k + 1]
    a = 1.0 - f
    u = a * u + f * (w0 * up[i0, 0] + w1 * up[i1, 0] + w2 * up[i2, 0] + w3 * up[i3, 0])
    v = a * v + f * (w0 * up[i0, 1] + w1 * up[i1, 1] + w2 * up[i2, 1] + w3 * up[i3, 1])
    w = a * w + f * (w0 * up[i0, 2] + w1 * up[i1, 2] + w2 * up[i2, 2] + w3 * up[i3, 2])
    # the mix of two correlated unit fields, rescaled to unit variance
    af2 = 2.0 * a * f
    aa = a * a + f * f
    return ((a * sigma[k, 0] + f * sigma[k + 1, 0]) * u / math.sqrt(aa + af2 * corr[k, 0]),
            (a * sigma[k, 1] + f * sigma[k + 1, 1]) * v / math.sqrt(aa + af2 * corr[k, 1]),
            (a * sigma[k, 2] + f * sigma[k + 1, 2]) * w / math.sqrt(aa + af2 * corr[k, 2]))


@njit(cache=True)
def gusts_at(field: tuple, xi: FloatArray, height: FloatArray) -> FloatArray:
    """:func:`gust_at` at many points: ``(n, 3)`` [m/s]."""
    out = np.zeros((xi.shape[0], 3))
    for j in range(xi.shape[0]):
        out[j, 0], out[j, 1], out[j, 2] = gust_at(field, xi[j], height[j])
    return out


@njit(cache=True)
def node_gusts(field: tuple, distance: float, y: FloatArray, dims: int) -> FloatArray:
    """The gust at the aircraft (row 0) and at every node of a cable state ``y`` (rows
    ``1..n``), ``(n + 1, 3)`` [m/s]; no rows in still air.

    ``distance`` [m] is how far the aircraft has flown through the (mean) air mass; a
    node ``x`` ahead of the aircraft along its heading is at ``distance + x`` (Taylor's
    frozen field, sampled along the flight path) and at height ``altitude + z``.
    """
    meta, unit = field[0], field[1]
    if unit.shape[0] == 0:
        return np.zeros((0, 3))
    n = y.shape[0] // (2 * dims)
    out = np.empty((n + 1, 3))
    altitude = meta[4]
    out[0, 0], out[0, 1], out[0, 2] = gust_at(field, distance, altitude)
    for j in range(n):
        i = 2 * dims * j
        out[j + 1, 0], out[j + 1, 1], out[j + 1, 2] = gust_at(
            field, distance + y[i], altitude + y[i + dims - 1])
    return out
