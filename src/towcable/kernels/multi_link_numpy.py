"""A plain-numpy version of the lumped-mass right-hand side.

Written independently of :mod:`towcable.kernels.multi_link` (vectorised over elements
rather than looped), it serves three times: the tests check the compiled kernel against
it, the benchmarks use it with :func:`scipy.integrate.solve_ivp` as the plain baseline,
and the linearisation differentiates it by complex step.  So it is written to be
complex-safe: norms as ``sqrt(sum(x * x))`` (analytic, no conjugate) and every branch
(slack, zero tension) decided on real parts.  Same frame, state layout and physics; see
that module's docstring.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.kernels.drag import FULL_SPEED
from towcable.kernels.multi_link import NODES

FloatArray = NDArray[np.float64]


def _crossflow(v: FloatArray, t: FloatArray, length: FloatArray, rho: float, diameter: float,
               cn: float, ct: float, magnitude: int) -> FloatArray:
    """Drag on pieces with velocities ``v`` and tangents ``t`` (rows); ``magnitude``
    ``FULL_SPEED`` scales both components by ``|v|`` instead of their own sizes."""
    vt = np.sum(v * t, axis=1, keepdims=True) * t
    vn = v - vt
    q = 0.5 * rho * diameter * length[:, None]
    if magnitude == FULL_SPEED:
        return -q * _norm(v) * (cn * vn + ct * vt)
    return -q * (cn * _norm(vn) * vn + ct * _norm(vt) * vt)


def _norm(v: FloatArray) -> FloatArray:
    """Row norms, analytic in complex arguments (for complex-step derivatives)."""
    return np.sqrt(np.sum(v * v, axis=1, keepdims=True))


def _specific_forces(r: Any, v: Any, air: Any, unstrained: FloatArray, top_rate: Any,
                     payload_mass: float, mass_per_length: float, axial_stiffness: float,
                     damping: float, air_density: float, diameter: float, cn: float,
                     ct: float, payload_drag: float, evaluation: int, magnitude: int) -> Any:
    """Tension and drag per node mass, nodes 1..n: ``r``, ``v`` and the air velocities
    ``air`` are rows from the aircraft (row 0) down, in 2 or 3 dimensions."""
    force = _forces(r, v, air, unstrained, top_rate, axial_stiffness, damping, air_density,
                    diameter, cn, ct, payload_drag, evaluation, magnitude)
    mass = 0.5 * mass_per_length * (unstrained + np.append(unstrained[1:], 0.0))
    mass[-1] += payload_mass
    return force[1:] / mass[:, None]


def _forces(r: Any, v: Any, air: Any, unstrained: FloatArray, top_rate: Any,
            axial_stiffness: float, damping: float, air_density: float, diameter: float,
            cn: float, ct: float, payload_drag: float, evaluation: int, magnitude: int
            ) -> Any:
    """Tension and drag on every point, the aircraft (row 0, the share it holds) first."""
    n = unstrained.shape[0]
    d = np.diff(r, axis=0)
    length = _norm(d)[:, 0]
    t = d / length[:, None]
    rate = np.sum(t * np.diff(v, axis=0), axis=1)
    rate[0] = rate[0] - top_rate
    tension = axial_stiffness * (length - unstrained) / unstrained + damping * rate
    taut = (np.real(length) > np.real(unstrained)) & (np.real(tension) > 0.0)
    tension = np.where(taut, tension, 0.0)
    force = np.zeros((n + 1, r.shape[1]), dtype=np.result_type(r, v, air, unstrained))
    pull = tension[:, None] * t
    force[:-1] += pull
    force[1:] -= pull
    air_args = (air_density, diameter, cn, ct, magnitude)
    if evaluation == NODES:
        s = np.vstack([d[:-1] + d[1:], d[-1:]])  # tangent through neighbours
        tangent = s / _norm(s)
        half = 0.5 * np.append(unstrained[:-1] + unstrained[1:], unstrained[-1])
        force[1:] += _crossflow(air[1:], tangent, half, *air_args)
    else:
        drag = _crossflow(0.5 * (air[:-1] + air[1:]), t, length, *air_args)
        force[:-1] += 0.5 * drag
        force[1:] += 0.5 * drag
    tip = air[-1]
    force[-1] -= payload_drag * np.sqrt(np.sum(tip * tip)) * tip
    return force


def rhs(y: FloatArray, unstrained: FloatArray, top_rate: float, xdot: float, u1: float,
        payload_mass: float, mass_per_length: float, axial_stiffness: float, damping: float,
        air_density: float, diameter: float, cn: float, ct: float, payload_drag: float,
        gravity: float, evaluation: int, magnitude: int, gusts: Any = None) -> FloatArray:
    """``dy/dt`` for the state ``y`` (nodes 1..n, each ``x, z, vx, vz``); the arguments
    are those of :func:`towcable.kernels.multi_link.rhs_in_gusts`, ``gusts`` (n + 1, 2)
    the air's velocity (forward, up) [m/s] at the aircraft and nodes 1..n (None: still
    air; the air velocity relative to a node is ``xdot e_x + v - gust``)."""
    n = unstrained.shape[0]
    kind = np.result_type(y, unstrained, top_rate, xdot, u1,
                          *(() if gusts is None else (gusts,)))
    nodes = y.reshape(n, 4)
    r = np.vstack([np.zeros((1, 2), dtype=kind), nodes[:, :2]])  # aircraft first
    v = np.vstack([np.zeros((1, 2), dtype=kind), nodes[:, 2:]])
    air = v + np.array([xdot, 0.0 * xdot])
    if gusts is not None:
        air = air - gusts
    accel = _specific_forces(r, v, air, unstrained, top_rate, payload_mass, mass_per_length,
                             axial_stiffness, damping, air_density, diameter, cn, ct,
                             payload_drag, evaluation, magnitude) \
        - np.array([u1, gravity + 0.0 * u1])
    return np.hstack([nodes[:, 2:], accel]).ravel()


def aircraft_pull(y: FloatArray, unstrained: FloatArray, top_rate: float, xdot: float,
                  payload_mass: float, mass_per_length: float, axial_stiffness: float,
                  damping: float, air_density: float, diameter: float, cn: float, ct: float,
                  payload_drag: float, gravity: float, evaluation: int, magnitude: int
                  ) -> Any:
    """``(behind, down)`` [N]: the plane cable's pull on the aircraft at the state ``y``
    (the arguments of :func:`rhs`): the top element's tension along it, the share of its
    drag the aircraft holds (midpoint drag) and the weight of its upper half, which rides
    with the aircraft (docs/aircraft.md)."""
    n = unstrained.shape[0]
    kind = np.result_type(y, unstrained, top_rate, xdot)
    nodes = y.reshape(n, 4)
    r = np.vstack([np.zeros((1, 2), dtype=kind), nodes[:, :2]])
    v = np.vstack([np.zeros((1, 2), dtype=kind), nodes[:, 2:]])
    air = v + np.array([xdot, 0.0 * xdot])
    force = _forces(r, v, air, unstrained, top_rate, axial_stiffness, damping, air_density,
                    diameter, cn, ct, payload_drag, evaluation, magnitude)[0]
    riding = 0.5 * mass_per_length * unstrained[0] * gravity
    return np.array([-force[0], -force[1] + riding])


def rhs_3d(y: FloatArray, unstrained: FloatArray, top_rate: float, airspeed: float,
           u1: float, turn_rate: float, turn_acceleration: float, wind_ax: float,
           wind_ay: float, wind_up: float, payload_mass: float, mass_per_length: float,
           axial_stiffness: float, damping: float, air_density: float, diameter: float,
           cn: float, ct: float, payload_drag: float, gravity: float, evaluation: int,
           magnitude: int, gusts: Any = None) -> FloatArray:
    """``dy/dt`` of the 3-D cable in the heading frame (nodes 1..n, each
    ``x, y, z, vx, vy, vz``); the arguments and physics are those of
    :func:`towcable.kernels.multi_link_3d.rhs_3d_in_gusts`: node accelerations
    ``F / m - a_A - 2 Omega x v - Omegadot x r - Omega x (Omega x r) - g e_z`` and air
    velocities ``V e_x + v + Omega x r - W_up e_z - gust``, ``gusts`` (n + 1, 3) the
    air's velocity (forward, right, up) [m/s] at the aircraft and nodes 1..n (None: none).
    """
    n = unstrained.shape[0]
    kind = np.result_type(y, unstrained, top_rate, airspeed, u1, turn_rate,
                          *(() if gusts is None else (gusts,)))
    nodes = y.reshape(n, 6)
    r = np.vstack([np.zeros((1, 3), dtype=kind), nodes[:, :3]])  # aircraft first
    v = np.vstack([np.zeros((1, 3), dtype=kind), nodes[:, 3:]])
    spin = np.stack([-turn_rate * r[:, 1], turn_rate * r[:, 0], 0.0 * r[:, 0]], axis=1)
    air = v + spin + np.array([airspeed, 0.0 * airspeed, -wind_up + 0.0 * airspeed])
    if gusts is not None:  # the kernel's gust columns: forward, right, up
        air = air - gusts * np.array([1.0, -1.0, 1.0])
    rn, vn = nodes[:, :3], nodes[:, 3:]
    w = turn_rate
    frame = np.stack([
        u1 + wind_ax - 2.0 * w * vn[:, 1] - turn_acceleration * rn[:, 1] - w * w * rn[:, 0],
        airspeed * w + wind_ay + 2.0 * w * vn[:, 0] + turn_acceleration * rn[:, 0]
        - w * w * rn[:, 1],
        gravity + 0.0 * rn[:, 2]], axis=1)
    accel = _specific_forces(r, v, air, unstrained, top_rate, payload_mass, mass_per_length,
                             axial_stiffness, damping, air_density, diameter, cn, ct,
                             payload_drag, evaluation, magnitude) - frame
    return np.hstack([vn, accel]).ravel()


def top_tension(y: Any, unstrained: Any, top_rate: Any, axial_stiffness: float,
                damping: float, dims: int) -> Any:
    """Tension [N] of the element at the aircraft from the state ``y`` (nodes of ``dims``
    positions and ``dims`` velocities, aircraft frame): ``EA strain + c strain rate``,
    zero when slack (decided on real parts: complex-safe)."""
    r = y[:dims]
    v = y[dims:2 * dims]
    length = np.sqrt(np.sum(r * r))
    rate = np.sum(r * v) / length - top_rate
    tension = axial_stiffness * (length - unstrained[0]) / unstrained[0] + damping * rate
    taut = np.real(length) > np.real(unstrained[0]) and np.real(tension) > 0.0
    return tension if taut else 0.0 * tension
