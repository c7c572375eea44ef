"""The flexible multi-link (lumped-mass) cable, as numba kernels on plain arrays.

Frame: axes translating with the aircraft, ``x`` forward (flight direction), ``z`` up,
aircraft at the origin.  Node 0 is the aircraft (not a state); nodes ``1..n`` are free,
node ``n`` is the payload.  Element ``k`` (``0..n-1``) joins node ``k`` (upper, the
aircraft for ``k = 0``) to node ``k + 1``.  The state stores node after node,
``y[4 i : 4 i + 4] = (x, z, vx, vz)`` of node ``i + 1``, so the Jacobian is banded
(lower bandwidth 7, upper 5).

Per element, unstrained length ``L_k``, stiffness ``EA / L_k``, dashpot ``c``:
``T = EA (l - L) / L + c (ldot - Ldot)``, and ``T = 0`` when ``l < L`` (a cable carries no
compression); ``T`` is also floored at zero.  Each element's mass ``w L_k`` is split half
to each end node; the payload node also carries ``m_p`` and the payload drag.  The aircraft
acceleration ``u1`` enters as the frame's inertial force ``-m u1 e_x``; air velocity
relative to a node is ``xdot e_x + v``.

Drag evaluation (the law itself, cross-flow or full-speed, is in
:mod:`towcable.kernels.drag`):

* ``MIDPOINT`` (default): per element, with the mean of its end velocities and its own
  tangent, half to each end node (half of the top element's goes into the aircraft);
* ``NODES``: lumped at each node with the node's own velocity, the tangent through its
  neighbours and half the adjacent *unstrained* lengths (exactly MoorDyn's convention).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from towcable.kernels.drag import body_drag, crossflow_drag

FloatArray = NDArray[np.float64]

MIDPOINT = 0
NODES = 1


@njit(cache=True)
def node_mass(unstrained: FloatArray, j: int, mass_per_length: float, payload_mass: float
              ) -> float:
    """Lumped mass of node ``j`` [kg] (0: the top node below the aircraft): half of each
    adjacent element, plus m_p at the payload."""
    m = 0.5 * mass_per_length * unstrained[j]
    if j + 1 < unstrained.shape[0]:
        return m + 0.5 * mass_per_length * unstrained[j + 1]
    return m + payload_mass


@njit(cache=True)
def node_masses(unstrained: FloatArray, mass_per_length: float, payload_mass: float) -> FloatArray:
    """Lumped node masses [kg], every :func:`node_mass`."""
    n = unstrained.shape[0]
    m = np.empty(n)
    for j in range(n):
        m[j] = node_mass(unstrained, j, mass_per_length, payload_mass)
    return m


@njit(cache=True)
def element_geometry(y: FloatArray, k: int) -> tuple[float, float, float, float, float]:
    """Element ``k``: ``(dx, dz, length, relative vx, relative vz)`` of lower minus upper."""
    i = 4 * k
    if k == 0:
        dx, dz, dvx, dvz = y[0], y[1], y[2], y[3]
    else:
        dx = y[i] - y[i - 4]
        dz = y[i + 1] - y[i - 3]
        dvx = y[i + 2] - y[i - 2]
        dvz = y[i + 3] - y[i - 1]
    return dx, dz, math.sqrt(dx * dx + dz * dz), dvx, dvz


@njit(cache=True)
def tension(
    length: float, rate: float, unstrained: float, unstrained_rate: float,
    axial_stiffness: float, damping: float,
) -> float:
    """Viscoelastic element tension [N]; zero when slack, never compressive."""
    if length <= unstrained:
        return 0.0
    t = axial_stiffness * (length - unstrained) / unstrained + damping * (rate - unstrained_rate)
    return t if t > 0.0 else 0.0


@njit(cache=True)
def element_tensions(
    y: FloatArray, unstrained: FloatArray, top_rate: float,
    axial_stiffness: float, damping: float,
) -> tuple[FloatArray, FloatArray]:
    """Tensions [N] and strains [-] of every element; element 0 is at the aircraft."""
    n = unstrained.shape[0]
    tens = np.empty(n)
    strain = np.empty(n)
    for k in range(n):
        dx, dz, length, dvx, dvz = element_geometry(y, k)
        rate = (dx * dvx + dz * dvz) / length
        ldot = top_rate if k == 0 else 0.0
        tens[k] = tension(length, rate, unstrained[k], ldot, axial_stiffness, damping)
        strain[k] = (length - unstrained[k]) / unstrained[k]
    return tens, strain


@njit(cache=True)
def aircraft_pull(y: FloatArray, unstrained: FloatArray, top_rate: float, xdot: float,
                  payload_mass: float, mass_per_length: float, axial_stiffness: float,
                  damping: float, air_density: float, diameter: float, cn: float, ct: float,
                  payload_drag: float, gravity: float, evaluation: int, magnitude: int
                  ) -> tuple[float, float]:
    """``(behind, down)`` [N]: the plane cable's pull on the aircraft in still air, the
    arguments of :func:`rhs` (compiled; the complex-safe
    :func:`towcable.kernels.multi_link_numpy.aircraft_pull` on floats): the top element's
    tension along it, the half of its midpoint drag the aircraft holds (with
    ``MIDPOINT``) and the weight of its upper half, which rides with the aircraft."""
    dx, dz, length, dvx, dvz = element_geometry(y, 0)
    t = tension(length, (dx * dvx + dz * dvz) / length, unstrained[0], top_rate,
                axial_stiffness, damping)
    tx, tz = dx / length, dz / length
    fx, fz = t * tx, t * tz
    if evaluation == MIDPOINT:  # the midpoint's velocity through the air: half node 1's
        drag_x, drag_z = crossflow_drag(0.5 * y[2] + xdot, 0.5 * y[3], tx, tz, length,
                                        air_density, diameter, cn, ct, magnitude)
        fx += 0.5 * drag_x
        fz += 0.5 * drag_z
    return -fx, -fz + 0.5 * mass_per_length * unstrained[0] * gravity


#: The gusts of still air (no rows): :func:`rhs_in_gusts` adds nothing.
NO_GUSTS = np.zeros((0, 3))


@njit(cache=True)
def rhs(
    y: FloatArray,
    unstrained: FloatArray,
    top_rate: float,
    xdot: float,
    u1: float,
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
    """``dy/dt`` of the lumped-mass cable in still air (:func:`rhs_in_gusts`)."""
    return rhs_in_gusts(y, unstrained, top_rate, xdot, u1, NO_GUSTS, payload_mass,
                        mass_per_length, axial_stiffness, damping, air_density, diameter,
                        cn, ct, payload_drag, gravity, evaluation, magnitude)


@njit(cache=True)
def rhs_in_gusts(
    y: FloatArray,
    unstrained: FloatArray,
    top_rate: float,
    xdot: float,
    u1: float,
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
    """``dy/dt`` of the lumped-mass cable.

    Parameters
    ----------
    y : (4 n,) array
        Node states ``(x, z, vx, vz)`` [m, m/s], aircraft-relative.
    unstrained : (n,) array
        Unstrained element lengths [m]; element 0 is at the aircraft.
    top_rate : float
        Rate of change of element 0's unstrained length (reel speed) [m/s].
    xdot, u1 : float
        Aircraft speed [m/s] and acceleration [m/s^2].
    gusts : (n + 1, 3) or (0, 3) array
        Gust ``(u forward, v, w up)`` [m/s] at the aircraft (row 0) and at every node
        (:func:`towcable.kernels.gust_field.node_gusts`); no rows in still air.  The air
        velocity relative to a node is ``xdot e_x + v - gust``; ``v`` is not used here.
    payload_drag : float
        ``0.5 rho A C_d`` of the payload [kg/m].
    ct : float
        Tangential coefficient times its reference ratio (1 or pi).
    evaluation : int
        ``MIDPOINT`` or ``NODES``.
    magnitude : int
        Drag law, :data:`~towcable.kernels.drag.CROSSFLOW` or ``FULL_SPEED``.
    """
    n = unstrained.shape[0]
    gusty = gusts.shape[0] > 0
    # One pass over the elements, forces accumulated straight into the output's rate
    # slots (no temporaries); each node's terms are added in the same order as element
    # by element (tensions, then drag), so the sums are the textbook ones.
    out = np.empty(4 * n)
    for j in range(n):
        i = 4 * j
        out[i] = y[i + 2]
        out[i + 1] = y[i + 3]
        out[i + 2] = 0.0
        out[i + 3] = 0.0
    prev_tx = 0.0
    prev_tz = 0.0
    prev_len = 0.0
    for k in range(n):
        dx, dz, length, dvx, dvz = element_geometry(y, k)
        tx = dx / length
        tz = dz / length
        rate = tx * dvx + tz * dvz
        ldot = top_rate if k == 0 else 0.0
        t = tension(length, rate, unstrained[k], ldot, axial_stiffness, damping)
        i = 4 * k  # the lower node's slots; the upper node's are i - 4 (none: aircraft)
        if k > 0:
            out[i - 2] += t * tx
            out[i - 1] += t * tz
        out[i + 2] -= t * tx
        out[i + 3] -= t * tz
        if evaluation == MIDPOINT:
            vx = xdot + 0.5 * y[i + 2]
            vz = 0.5 * y[i + 3]
            if k > 0:
                vx += 0.5 * y[i - 2]
                vz += 0.5 * y[i - 1]
            if gusty:  # the mean of the end nodes' gusts (row k: the upper node)
                vx -= 0.5 * (gusts[k, 0] + gusts[k + 1, 0])
                vz -= 0.5 * (gusts[k, 2] + gusts[k + 1, 2])
            dragx, dragz = crossflow_drag(vx, vz, tx, tz, length, air_density, diameter, cn, ct,
                                          magnitude)
            if k > 0:
                out[i - 2] += 0.5 * dragx
                out[i - 1] += 0.5 * dragz
            out[i + 2] += 0.5 * dragx
            out[i + 3] += 0.5 * dragz
        elif k > 0:
            # NODES: the upper node of this element (node k) is now complete; its drag
            # uses the tangent through its neighbours
            sx = prev_len * prev_tx + length * tx
            sz = prev_len * prev_tz + length * tz
            norm = math.sqrt(sx * sx + sz * sz)
            gx = gusts[k, 0] if gusty else 0.0
            gz = gusts[k, 2] if gusty else 0.0
            dragx, dragz = crossflow_drag(
                xdot + y[i - 2] - gx, y[i - 1] - gz, sx / norm, sz / norm,
                0.5 * (unstrained[k - 1] + unstrained[k]), air_density, diameter, cn, ct,
                magnitude,
            )
            out[i - 2] += dragx
            out[i - 1] += dragz
        prev_tx = tx
        prev_tz = tz
        prev_len = length
    i = 4 * (n - 1)  # the payload node
    gx = gusts[n, 0] if gusty else 0.0
    gz = gusts[n, 2] if gusty else 0.0
    if evaluation == NODES:
        dragx, dragz = crossflow_drag(xdot + y[i + 2] - gx, y[i + 3] - gz, prev_tx, prev_tz,
                                      0.5 * unstrained[n - 1], air_density, diameter, cn, ct,
                                      magnitude)
        out[i + 2] += dragx
        out[i + 3] += dragz
    pdx, pdz = body_drag(xdot + y[i + 2] - gx, y[i + 3] - gz, payload_drag)
    out[i + 2] += pdx
    out[i + 3] += pdz
    for j in range(n):
        i = 4 * j
        m = node_mass(unstrained, j, mass_per_length, payload_mass)
        out[i + 2] = out[i + 2] / m - u1
        out[i + 3] = out[i + 3] / m - gravity
    return out
