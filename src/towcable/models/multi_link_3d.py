"""The lumped-mass cable in three dimensions, in the frame that turns with the aircraft.

Frame (the *heading frame*): origin at the aircraft, ``x`` along its heading (the
direction of flight through the air), ``y`` to its left, ``z`` up; it turns at the
aircraft's turn rate ``omega = dpsi/dt`` about ``z`` (positive counter-clockwise, a left
turn).  The aircraft flies at airspeed ``V`` along ``x`` relative to an air mass that
moves with the uniform wind ``W(t)``, so its inertial acceleration, in this frame, is
``a_A = (Vdot, V omega, 0) + Wdot_h`` (altitude held over the ground, so only the
horizontal wind's acceleration ``Wdot_h`` enters).  Node ``j`` at ``r`` (velocity ``v``
relative to the frame) obeys

    r'' = F / m - a_A - 2 Omega x v - Omegadot x r - Omega x (Omega x r) - g e_z,

``Omega = omega e_z``, and its velocity relative to the air is
``u = V e_x + v + Omega x r - W_up e_z`` (the horizontal wind cancels: the aircraft
holds its airspeed; a vertical wind ``W_up`` blows through the level flight path).  The
state stores node after node ``(x, y, z, vx, vy, vz)``, nodes ``1..n``, the payload last;
the Jacobian is block-tridiagonal in 6 x 6 blocks.

Everything else (elements, tension law, half lumping of the element masses, the payload,
the drag laws and where the drag is evaluated) is the plane model's
(:mod:`towcable.models.multi_link`) with a third component; the drag formulas are the same
kernels (:func:`towcable.models.drag.cable_drag`).  On a plane state (``y = vy = 0``) with
``omega = 0`` and no lateral wind this right-hand side equals the plane one bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from towcable.models.drag import body_drag_3d, cable_drag
from towcable.models.multi_link import MIDPOINT, NODES, node_masses, tension

FloatArray = NDArray[np.float64]

BLOCK = 6


@njit(cache=True)
def element_vector(y: FloatArray, k: int) -> tuple[float, float, float, float, float, float]:
    """Element ``k``: lower minus upper node, ``(dx, dy, dz, dvx, dvy, dvz)``."""
    i = 6 * k
    if k == 0:
        return y[0], y[1], y[2], y[3], y[4], y[5]
    return (y[i] - y[i - 6], y[i + 1] - y[i - 5], y[i + 2] - y[i - 4],
            y[i + 3] - y[i - 3], y[i + 4] - y[i - 2], y[i + 5] - y[i - 1])


@njit(cache=True)
def element_tensions_3d(
    y: FloatArray, unstrained: FloatArray, top_rate: float,
    axial_stiffness: float, damping: float,
) -> tuple[FloatArray, FloatArray]:
    """Tensions [N] and strains [-] of every element; element 0 is at the aircraft."""
    n = unstrained.shape[0]
    tens = np.empty(n)
    strain = np.empty(n)
    for k in range(n):
        dx, dy, dz, dvx, dvy, dvz = element_vector(y, k)
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        rate = (dx * dvx + dy * dvy + dz * dvz) / length
        ldot = top_rate if k == 0 else 0.0
        tens[k] = tension(length, rate, unstrained[k], ldot, axial_stiffness, damping)
        strain[k] = (length - unstrained[k]) / unstrained[k]
    return tens, strain


@njit(cache=True)
def rhs_3d(
    y: FloatArray,
    unstrained: FloatArray,
    top_rate: float,
    airspeed: float,
    u1: float,
    turn_rate: float,
    turn_acceleration: float,
    wind_ax: float,
    wind_ay: float,
    wind_up: float,
    payload_mass: float,
    mass_per_length: float,
    axial_stiffness: float,
    damping: float,
    air_density: float,
    diameter: float,
    cn: float,
    ct: float,
    payload_drag: float,
    gravity: float,
    evaluation: int,
    magnitude: int,
) -> FloatArray:
    """``dy/dt`` of the 3-D lumped-mass cable in the heading frame.

    Parameters
    ----------
    y : (6 n,) array
        Node states ``(x, y, z, vx, vy, vz)`` [m, m/s], aircraft-relative, heading frame.
    unstrained : (n,) array
        Unstrained element lengths [m]; element 0 is at the aircraft.
    top_rate : float
        Reel speed, the rate of element 0's unstrained length [m/s].
    airspeed, u1 : float
        Aircraft airspeed ``V`` [m/s] and its rate ``Vdot`` [m/s^2].
    turn_rate, turn_acceleration : float
        ``omega`` [rad/s] (positive left) and ``omegadot`` [rad/s^2].
    wind_ax, wind_ay : float
        Horizontal acceleration of the air mass in the heading frame [m/s^2].
    wind_up : float
        Vertical wind speed [m/s].
    payload_mass, ... , magnitude
        As :func:`towcable.models.multi_link.rhs`.
    """
    n = unstrained.shape[0]
    w = turn_rate
    fx = np.zeros(n + 1)  # index 0 is the aircraft node (discarded)
    fy = np.zeros(n + 1)
    fz = np.zeros(n + 1)
    tan = np.empty((n, 3))
    len_el = np.empty(n)
    for k in range(n):
        dx, dy, dz, dvx, dvy, dvz = element_vector(y, k)
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        tx = dx / length
        ty = dy / length
        tz = dz / length
        tan[k, 0] = tx
        tan[k, 1] = ty
        tan[k, 2] = tz
        len_el[k] = length
        rate = tx * dvx + ty * dvy + tz * dvz
        ldot = top_rate if k == 0 else 0.0
        t = tension(length, rate, unstrained[k], ldot, axial_stiffness, damping)
        fx[k] += t * tx
        fy[k] += t * ty
        fz[k] += t * tz
        fx[k + 1] -= t * tx
        fy[k + 1] -= t * ty
        fz[k + 1] -= t * tz
        if evaluation == MIDPOINT:
            # mean of the end nodes' air velocities (the aircraft's is V e_x)
            i = 6 * k
            px = 0.5 * y[i]
            py = 0.5 * y[i + 1]
            vx = airspeed + 0.5 * y[i + 3]
            vy = 0.5 * y[i + 4]
            vz = 0.5 * y[i + 5]
            if k > 0:
                px += 0.5 * y[i - 6]
                py += 0.5 * y[i - 5]
                vx += 0.5 * y[i - 3]
                vy += 0.5 * y[i - 2]
                vz += 0.5 * y[i - 1]
            ux = vx - w * py
            uy = vy + w * px
            dragx, dragy, dragz = cable_drag(ux, uy, vz - wind_up, tx, ty, tz, length, air_density,
                                             diameter, cn, ct, magnitude)
            fx[k] += 0.5 * dragx
            fy[k] += 0.5 * dragy
            fz[k] += 0.5 * dragz
            fx[k + 1] += 0.5 * dragx
            fy[k + 1] += 0.5 * dragy
            fz[k + 1] += 0.5 * dragz
    if evaluation == NODES:
        for j in range(1, n + 1):
            i = 6 * (j - 1)
            if j < n:
                sx = len_el[j - 1] * tan[j - 1, 0] + len_el[j] * tan[j, 0]
                sy = len_el[j - 1] * tan[j - 1, 1] + len_el[j] * tan[j, 1]
                sz = len_el[j - 1] * tan[j - 1, 2] + len_el[j] * tan[j, 2]
                norm = math.sqrt(sx * sx + sy * sy + sz * sz)
                tx, ty, tz = sx / norm, sy / norm, sz / norm
                length = 0.5 * (unstrained[j - 1] + unstrained[j])
            else:
                tx, ty, tz = tan[n - 1, 0], tan[n - 1, 1], tan[n - 1, 2]
                length = 0.5 * unstrained[n - 1]
            dragx, dragy, dragz = cable_drag(
                airspeed + y[i + 3] - w * y[i + 1], y[i + 4] + w * y[i], y[i + 5] - wind_up,
                tx, ty, tz, length, air_density, diameter, cn, ct, magnitude)
            fx[j] += dragx
            fy[j] += dragy
            fz[j] += dragz
    i = 6 * (n - 1)
    pdx, pdy, pdz = body_drag_3d(airspeed + y[i + 3] - w * y[i + 1], y[i + 4] + w * y[i],
                                 y[i + 5] - wind_up, payload_drag)
    fx[n] += pdx
    fy[n] += pdy
    fz[n] += pdz
    masses = node_masses(unstrained, mass_per_length, payload_mass)
    frame_x = u1 + wind_ax
    frame_y = airspeed * w + wind_ay
    w2 = w * w
    out = np.empty(6 * n)
    for j in range(1, n + 1):
        i = 6 * (j - 1)
        m = masses[j - 1]
        x, yy = y[i], y[i + 1]
        vx, vy = y[i + 3], y[i + 4]
        out[i] = vx
        out[i + 1] = vy
        out[i + 2] = y[i + 5]
        out[i + 3] = fx[j] / m - frame_x + 2.0 * w * vy + turn_acceleration * yy + w2 * x
        out[i + 4] = fy[j] / m - frame_y - 2.0 * w * vx - turn_acceleration * x + w2 * yy
        out[i + 5] = fz[j] / m - gravity
    return out
