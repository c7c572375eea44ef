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
(:mod:`towcable.kernels.multi_link`) with a third component; the drag formulas are the same
kernels (:func:`towcable.kernels.drag.cable_drag`).  On a plane state (``y = vy = 0``) with
``omega = 0`` and no lateral wind this right-hand side equals the plane one bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from towcable.kernels.drag import body_drag_3d, cable_drag
from towcable.kernels.multi_link import MIDPOINT, NODES, node_mass, tension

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


#: The gusts of still air (no rows): :func:`rhs_3d_in_gusts` adds nothing.
NO_GUSTS = np.zeros((0, 3))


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
    """``dy/dt`` of the 3-D cable with no gusts (:func:`rhs_3d_in_gusts`)."""
    return rhs_3d_in_gusts(y, unstrained, top_rate, airspeed, u1, turn_rate,
                           turn_acceleration, wind_ax, wind_ay, wind_up, NO_GUSTS,
                           payload_mass, mass_per_length, axial_stiffness, damping,
                           air_density, diameter, cn, ct, payload_drag, gravity, evaluation,
                           magnitude)


@njit(cache=True)
def rhs_3d_in_gusts(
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
    gusts: FloatArray,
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
    gusts : (n + 1, 3) or (0, 3) array
        Turbulence ``(u forward, v right, w up)`` [m/s] at the aircraft (row 0) and every
        node; in the heading frame ``(u, -v, w)``, subtracted from each air velocity.
    payload_mass, ... , magnitude
        As :func:`towcable.kernels.multi_link.rhs`.
    """
    n = unstrained.shape[0]
    w = turn_rate
    gusty = gusts.shape[0] > 0
    # One pass over the elements, forces accumulated straight into the output's rate
    # slots (no temporaries), each node's terms in the same order as element by element
    # (tensions, then drag), as the plane rhs does: the sums are the textbook ones.
    out = np.empty(6 * n)
    for j in range(n):
        i = 6 * j
        out[i] = y[i + 3]
        out[i + 1] = y[i + 4]
        out[i + 2] = y[i + 5]
        out[i + 3] = 0.0
        out[i + 4] = 0.0
        out[i + 5] = 0.0
    prev_tx = 0.0
    prev_ty = 0.0
    prev_tz = 0.0
    prev_len = 0.0
    for k in range(n):
        dx, dy, dz, dvx, dvy, dvz = element_vector(y, k)
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        tx = dx / length
        ty = dy / length
        tz = dz / length
        rate = tx * dvx + ty * dvy + tz * dvz
        ldot = top_rate if k == 0 else 0.0
        t = tension(length, rate, unstrained[k], ldot, axial_stiffness, damping)
        i = 6 * k  # the lower node's slots; the upper node's are i - 6 (none: aircraft)
        if k > 0:
            out[i - 3] += t * tx
            out[i - 2] += t * ty
            out[i - 1] += t * tz
        out[i + 3] -= t * tx
        out[i + 4] -= t * ty
        out[i + 5] -= t * tz
        if evaluation == MIDPOINT:
            # mean of the end nodes' air velocities (the aircraft's is V e_x)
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
            uz = vz - wind_up
            if gusty:  # the mean of the end nodes' gusts (row k: the upper node)
                ux -= 0.5 * (gusts[k, 0] + gusts[k + 1, 0])
                uy += 0.5 * (gusts[k, 1] + gusts[k + 1, 1])
                uz -= 0.5 * (gusts[k, 2] + gusts[k + 1, 2])
            dragx, dragy, dragz = cable_drag(ux, uy, uz, tx, ty, tz, length, air_density,
                                             diameter, cn, ct, magnitude)
            if k > 0:
                out[i - 3] += 0.5 * dragx
                out[i - 2] += 0.5 * dragy
                out[i - 1] += 0.5 * dragz
            out[i + 3] += 0.5 * dragx
            out[i + 4] += 0.5 * dragy
            out[i + 5] += 0.5 * dragz
        elif k > 0:
            # NODES: the upper node of this element (slots i - 6) is now complete; its
            # drag uses the tangent through its neighbours
            sx = prev_len * prev_tx + length * tx
            sy = prev_len * prev_ty + length * ty
            sz = prev_len * prev_tz + length * tz
            norm = math.sqrt(sx * sx + sy * sy + sz * sz)
            u = i - 6
            gx, gy, gz = (gusts[k, 0], gusts[k, 1], gusts[k, 2]) if gusty else (0.0, 0.0, 0.0)
            dragx, dragy, dragz = cable_drag(
                airspeed + y[u + 3] - w * y[u + 1] - gx, y[u + 4] + w * y[u] + gy,
                y[u + 5] - wind_up - gz,
                sx / norm, sy / norm, sz / norm, 0.5 * (unstrained[k - 1] + unstrained[k]),
                air_density, diameter, cn, ct, magnitude)
            out[i - 3] += dragx
            out[i - 2] += dragy
            out[i - 1] += dragz
        prev_tx = tx
        prev_ty = ty
        prev_tz = tz
        prev_len = length
    i = 6 * (n - 1)  # the payload node
    gx, gy, gz = (gusts[n, 0], gusts[n, 1], gusts[n, 2]) if gusty else (0.0, 0.0, 0.0)
    if evaluation == NODES:
        dragx, dragy, dragz = cable_drag(
            airspeed + y[i + 3] - w * y[i + 1] - gx, y[i + 4] + w * y[i] + gy,
            y[i + 5] - wind_up - gz,
            prev_tx, prev_ty, prev_tz, 0.5 * unstrained[n - 1], air_density, diameter, cn,
            ct, magnitude)
        out[i + 3] += dragx
        out[i + 4] += dragy
        out[i + 5] += dragz
    pdx, pdy, pdz = body_drag_3d(airspeed + y[i + 3] - w * y[i + 1] - gx,
                                 y[i + 4] + w * y[i] + gy, y[i + 5] - wind_up - gz,
                                 payload_drag)
    out[i + 3] += pdx
    out[i + 4] += pdy
    out[i + 5] += pdz
    frame_x = u1 + wind_ax
    frame_y = airspeed * w + wind_ay
    w2 = w * w
    for j in range(n):
        i = 6 * j
        m = node_mass(unstrained, j, mass_per_length, payload_mass)
        x, yy = y[i], y[i + 1]
        vx, vy = y[i + 3], y[i + 4]
        out[i + 3] = out[i + 3] / m - frame_x + 2.0 * w * vy + turn_acceleration * yy + w2 * x
        out[i + 4] = out[i + 4] / m - frame_y - 2.0 * w * vx - turn_acceleration * x + w2 * yy
        out[i + 5] = out[i + 5] / m - gravity
    return out


@njit(cache=True)
def aircraft_pull_3d(
    y: FloatArray,
    unstrained: FloatArray,
    top_rate: float,
    airspeed: float,
    turn_rate: float,
    mass_per_length: float,
    axial_stiffness: float,
    damping: float,
    air_density: float,
    diameter: float,
    cn: float,
    ct: float,
    gravity: float,
    evaluation: int,
    magnitude: int,
) -> tuple[float, float, float]:
    """``(behind, right, down)`` [N]: the 3-D cable's pull on the aircraft in still air,
    in the heading frame, at the state and inputs of :func:`rhs_3d`: the top element's
    tension along it, the half of its midpoint drag the aircraft holds (with
    ``MIDPOINT``) and the weight of its upper half, which rides with the aircraft (its
    inertia is the aircraft's: not in the pull)."""
    dx, dy, dz, dvx, dvy, dvz = element_vector(y, 0)
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    tx, ty, tz = dx / length, dy / length, dz / length
    t = tension(length, tx * dvx + ty * dvy + tz * dvz, unstrained[0], top_rate,
                axial_stiffness, damping)
    fx, fy, fz = t * tx, t * ty, t * tz
    if evaluation == MIDPOINT:  # the midpoint's air velocity: the kernel's, half node 1's
        px, py = 0.5 * y[0], 0.5 * y[1]
        dragx, dragy, dragz = cable_drag(airspeed + 0.5 * y[3] - turn_rate * py,
                                         0.5 * y[4] + turn_rate * px, 0.5 * y[5], tx, ty, tz,
                                         length, air_density, diameter, cn, ct, magnitude)
        fx += 0.5 * dragx
        fy += 0.5 * dragy
        fz += 0.5 * dragz
    return -fx, -fy, -fz + 0.5 * mass_per_length * unstrained[0] * gravity
