"""A frozen gust field sampled at points of the air mass, as numba kernels on plain arrays.

The field (built by :mod:`towcable.case.turbulence`) is a tuple ``(meta, unit, sigma, corr)``:

* ``meta = (x0, dx, y0, dy, lowest height, plane spacing, aircraft altitude)`` [m];
* ``unit[k, j, i, c]``: the B-spline coefficients of plane ``k``'s
  unit-variance field of component ``c`` (0: east, 1: north, 2: up) at
  ``(x0 + i dx, y0 + j dy)`` in the air mass, periodic in ``i`` and ``j``; a single row
  ``j`` (``ny = 1``) is a field that does not vary north (the vertical plane through a
  straight track, which runs east);
* ``sigma[k, c]``: the plane's intensity [m/s];
* ``corr[k, c]``: the correlation of planes ``k`` and ``k + 1``'s unit fields.

Horizontally the field is a uniform bicubic B-spline on the samples (C2, so that an
adaptive integrator sees no jump in the forcing's first two derivatives wherever a point
moves; the generator pre-filters the samples so that the spline passes through the
field).  Between planes the two unit fields are mixed linearly, the mix rescaled to unit
variance with ``corr`` and scaled by the intensity interpolated to the height; above the
top plane and below the lowest the edge plane holds.  A field with no planes is still air.

Positions are in the air mass (inertial less the mean wind's drift): east and north from
where the aircraft started, and height above ground.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def still_air() -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The field of no turbulence (no planes): every kernel returns zero gusts."""
    return (np.zeros(7), np.zeros((0, 1, 4, 3)), np.zeros((0, 3)),
            np.zeros((0, 3)))


@njit(cache=True, inline="always")
def _weights(p: float, n: int) -> tuple[int, int, int, int, float, float, float, float]:
    """The four periodic sample indices and cubic B-spline weights at position ``p``
    (in samples)."""
    base = math.floor(p)
    s = p - base
    i1 = int(base)
    if i1 < 1 or i1 >= n - 2:  # periodic: wrap only near the seam (a modulo is slow)
        i1 %= n
    i0 = i1 - 1 if i1 > 0 else n - 1
    i2 = i1 + 1 if i1 + 1 < n else 0
    i3 = i2 + 1 if i2 + 1 < n else 0
    r = 1.0 - s
    s2 = s * s
    return (i0, i1, i2, i3, r * r * r / 6.0, (3.0 * s2 * s - 6.0 * s2 + 4.0) / 6.0,
            (3.0 * (s + s2 - s2 * s) + 1.0) / 6.0, s2 * s / 6.0)


@njit(cache=True, inline="always")
def _row(unit: FloatArray, k: int, j: int, ix: tuple[int, int, int, int],
         wx: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """The cubic along row ``j`` of plane ``k``'s unit field (scalar reads: a view per
    sample would cost more than the arithmetic)."""
    i0, i1, i2, i3 = ix
    w0, w1, w2, w3 = wx
    return (w0 * unit[k, j, i0, 0] + w1 * unit[k, j, i1, 0] + w2 * unit[k, j, i2, 0]
            + w3 * unit[k, j, i3, 0],
            w0 * unit[k, j, i0, 1] + w1 * unit[k, j, i1, 1] + w2 * unit[k, j, i2, 1]
            + w3 * unit[k, j, i3, 1],
            w0 * unit[k, j, i0, 2] + w1 * unit[k, j, i1, 2] + w2 * unit[k, j, i2, 2]
            + w3 * unit[k, j, i3, 2])


@njit(cache=True, inline="always")
def _plane(unit: FloatArray, k: int, ix: tuple[int, int, int, int],
           wx: tuple[float, float, float, float], iy: tuple[int, int, int, int],
           wy: tuple[float, float, float, float], rows: int) -> tuple[float, float, float]:
    """The unit field of plane ``k`` at the spline position (``rows`` rows of y)."""
    if rows == 1:
        return _row(unit, k, 0, ix, wx)
    u = v = w = 0.0
    for b in range(4):
        ru, rv, rw = _row(unit, k, iy[b], ix, wx)
        u += wy[b] * ru
        v += wy[b] * rv
        w += wy[b] * rw
    return u, v, w


@njit(cache=True, inline="always")
def gust_at(field: tuple, east: float, north: float, height: float
            ) -> tuple[float, float, float]:
    """The gust ``(east, north, up)`` [m/s] at a point of the air mass (east, north [m])
    and ``height`` [m] above ground."""
    meta, unit, sigma, corr = field
    layers = unit.shape[0]
    if layers == 0:
        return 0.0, 0.0, 0.0
    ny, nx = unit.shape[1], unit.shape[2]
    x0, x1, x2, x3, a0, a1, a2, a3 = _weights((east - meta[0]) / meta[1], nx)
    ix = (x0, x1, x2, x3)
    wx = (a0, a1, a2, a3)
    if ny > 1:
        y0, y1, y2, y3, b0, b1, b2, b3 = _weights((north - meta[2]) / meta[3], ny)
        iy = (y0, y1, y2, y3)
        wy = (b0, b1, b2, b3)
        rows = 4
    else:
        iy = (0, 0, 0, 0)
        wy = (1.0, 0.0, 0.0, 0.0)
        rows = 1
    q = (height - meta[4]) / meta[5]
    if q <= 0.0:
        k, f = 0, 0.0
    elif q >= layers - 1:
        k, f = layers - 1, 0.0
    else:
        k = int(q)
        f = q - k
    u, v, w = _plane(unit, k, ix, wx, iy, wy, rows)
    if f == 0.0:
        return sigma[k, 0] * u, sigma[k, 1] * v, sigma[k, 2] * w
    uu, vu, wu = _plane(unit, k + 1, ix, wx, iy, wy, rows)
    a = 1.0 - f
    # the mix of two correlated unit fields, rescaled to unit variance
    af2 = 2.0 * a * f
    aa = a * a + f * f
    return ((a * sigma[k, 0] + f * sigma[k + 1, 0]) * (a * u + f * uu)
            / math.sqrt(aa + af2 * corr[k, 0]),
            (a * sigma[k, 1] + f * sigma[k + 1, 1]) * (a * v + f * vu)
            / math.sqrt(aa + af2 * corr[k, 1]),
            (a * sigma[k, 2] + f * sigma[k + 1, 2]) * (a * w + f * wu)
            / math.sqrt(aa + af2 * corr[k, 2]))


@njit(cache=True, error_model="numpy")
def gusts_at(field: tuple, east: FloatArray, north: FloatArray, height: FloatArray
             ) -> FloatArray:
    """:func:`gust_at` at many points: ``(n, 3)`` [m/s], east, north, up."""
    out = np.zeros((east.shape[0], 3))
    for j in range(east.shape[0]):
        out[j, 0], out[j, 1], out[j, 2] = gust_at(field, east[j], north[j], height[j])
    return out


@njit(cache=True, error_model="numpy")
def heading_gusts_at(field: tuple, east: FloatArray, north: FloatArray,
                     heading: FloatArray, forward: FloatArray, left: FloatArray,
                     up: FloatArray) -> FloatArray:
    """:func:`heading_gust_at` at many points: ``(n, 3)`` [m/s], forward, right, up."""
    out = np.zeros((east.shape[0], 3))
    for j in range(east.shape[0]):
        out[j, 0], out[j, 1], out[j, 2] = heading_gust_at(
            field, east[j], north[j], heading[j], forward[j], left[j], up[j])
    return out


@njit(cache=True)
def heading_gust_at(field: tuple, east: float, north: float, heading: float,
                    forward: float, left: float, up: float) -> tuple[float, float, float]:
    """The gust ``(forward, right, up)`` [m/s] in the heading frame at the point
    ``(forward, left, up)`` [m] from an aircraft at ``(east, north)`` in the air mass
    flying ``heading`` [rad from east, counter-clockwise] at the field's altitude."""
    return _turned(field, east, north, math.cos(heading), math.sin(heading), forward,
                   left, up)


@njit(cache=True, inline="always")
def _turned(field: tuple, east: float, north: float, c: float, s: float, forward: float,
            left: float, up: float) -> tuple[float, float, float]:
    """:func:`heading_gust_at` with the heading's cosine and sine."""
    ge, gn, gu = gust_at(field, east + c * forward - s * left,
                         north + s * forward + c * left, field[0][6] + up)
    return c * ge + s * gn, s * ge - c * gn, gu


@njit(cache=True, error_model="numpy")
def node_gusts(field: tuple, east: float, north: float, heading: float, y: FloatArray,
               dims: int) -> FloatArray:
    """The gust ``(forward, right, up)`` [m/s] in the heading frame at the aircraft
    (row 0) and at every node of a cable state ``y`` (rows ``1..n``), ``(n + 1, 3)``;
    no rows in still air.

    The aircraft is at ``(east, north)`` in the air mass, flying ``heading``; a node's
    position in the state is forward and up from it (plane, ``dims = 2``) or forward,
    left and up (3-D): each node samples the field at its own place in the air mass.
    """
    if field[1].shape[0] == 0:
        return np.zeros((0, 3))
    n = y.shape[0] // (2 * dims)
    out = np.empty((n + 1, 3))
    c, s = math.cos(heading), math.sin(heading)
    out[0, 0], out[0, 1], out[0, 2] = _turned(field, east, north, c, s, 0.0, 0.0, 0.0)
    for j in range(n):
        i = 2 * dims * j
        left = y[i + 1] if dims == 3 else 0.0
        out[j + 1, 0], out[j + 1, 1], out[j + 1, 2] = _turned(
            field, east, north, c, s, y[i], left, y[i + dims - 1])
    return out
