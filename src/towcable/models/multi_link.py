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
:mod:`towcable.models.drag`):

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

from towcable.models.drag import body_drag, crossflow_drag

FloatArray = NDArray[np.float64]

MIDPOINT = 0
NODES = 1


@njit(cache=True)
def node_masses(unstrained: FloatArray, mass_per_length: float, payload_mass: float) -> FloatArray:
    """Lumped node masses [kg]: half of each adjacent element, plus m_p at the payload."""
    n = unstrained.shape[0]
    m = np.empty(n)
    for i in range(n):
        m[i] = 0.5 * mass_per_length * unstrained[i]
        if i + 1 < n:
            m[i] += 0.5 * mass_per_length * unstrained[i + 1]
    m[n - 1] += payload_mass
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
    payload_drag : float
        ``0.5 rho A C_d`` of the payload [kg/m].
    ct : float
        Tangential coefficient times its reference ratio (1 or pi).
    evaluation : int
        ``MIDPOINT`` or ``NODES``.
    magnitude : int
        Drag law, :data:`~towcable.models.drag.CROSSFLOW` or ``FULL_SPEED``.
    """
    n = unstrained.shape[0]
    fx = np.zeros(n + 1)  # index 0 is the aircraft node (discarded)
    fz = np.zeros(n + 1)
    tx_el = np.empty(n)
    tz_el = np.empty(n)
    len_el = np.empty(n)
    for k in range(n):
        dx, dz, length, dvx, dvz = element_geometry(y, k)
        tx = dx / length
        tz = dz / length
        tx_el[k] = tx
        tz_el[k] = tz
        len_el[k] = length
        rate = tx * dvx + tz * dvz
        ldot = top_rate if k == 0 else 0.0
        t = tension(length, rate, unstrained[k], ldot, axial_stiffness, damping)
        fx[k] += t * tx
        fz[k] += t * tz
        fx[k + 1] -= t * tx
        fz[k + 1] -= t * tz
        if evaluation == MIDPOINT:
            i = 4 * k
            vx = xdot + 0.5 * y[i + 2]
            vz = 0.5 * y[i + 3]
            if k > 0:
                vx += 0.5 * y[i - 2]
                vz += 0.5 * y[i - 1]
            dragx, dragz = crossflow_drag(vx, vz, tx, tz, length, air_density, diameter, cn, ct,
                                          magnitude)
            fx[k] += 0.5 * dragx
            fz[k] += 0.5 * dragz
            fx[k + 1] += 0.5 * dragx
            fz[k + 1] += 0.5 * dragz
    if evaluation == NODES:
        for j in range(1, n + 1):
            i = 4 * (j - 1)
            if j < n:
                sx = len_el[j - 1] * tx_el[j - 1] + len_el[j] * tx_el[j]
                sz = len_el[j - 1] * tz_el[j - 1] + len_el[j] * tz_el[j]
                norm = math.sqrt(sx * sx + sz * sz)
                tx, tz = sx / norm, sz / norm
                length = 0.5 * (unstrained[j - 1] + unstrained[j])
            else:
                tx, tz = tx_el[n - 1], tz_el[n - 1]
                length = 0.5 * unstrained[n - 1]
            dragx, dragz = crossflow_drag(
                xdot + y[i + 2], y[i + 3], tx, tz, length, air_density, diameter, cn, ct,
                magnitude,
            )
            fx[j] += dragx
            fz[j] += dragz
    pdx, pdz = body_drag(xdot + y[4 * n - 2], y[4 * n - 1], payload_drag)
    fx[n] += pdx
    fz[n] += pdz
    masses = node_masses(unstrained, mass_per_length, payload_mass)
    out = np.empty(4 * n)
    for j in range(1, n + 1):
        i = 4 * (j - 1)
        m = masses[j - 1]
        out[i] = y[i + 2]
        out[i + 1] = y[i + 3]
        out[i + 2] = fx[j] / m - u1
        out[i + 3] = fz[j] / m - gravity
    return out
