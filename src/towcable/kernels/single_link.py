"""The simple single-link model, eqs. 1-8 of the paper, as pure kernels.

A rigid straight cable of length ``l`` from the aircraft to a point payload of mass
``M(l) = m_p + mu l``, where ``mu`` (``lumped_mass_per_length``) is half the cable's mass
per length as printed (the paper's ``(8 m_p + pi rho_c l d_c^2) / 8 = m_p + w l / 2``; the
other half rides with the aircraft) or, as an option, all of it.  State
``q = (x, xdot, theta, thetadot, l, ldot)``; inputs aircraft acceleration ``u1`` and reel
acceleration ``u2``.  ``theta`` is measured from the downward vertical, positive with the
payload behind the aircraft.

Eq. 4 is used with the printed typos fixed (docs/equations.md derives it by Lagrange):
``-2 ldot thetadot`` for the Coriolis term and ``ldot`` in the air speed.  ``drag_factor``
is ``0.5 rho A C_d (1 + p1)`` [kg/m].
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numba.extending import register_jitable
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@register_jitable
def eq21_gain(length: Any, k1: Any, k2: Any) -> Any:
    """Eq. 21's gain ``l / (K1 + K2 / l)`` [s] (plain arithmetic: compiled, complex-step
    and CasADi callers share it)."""
    return length / (k1 + k2 / length)


@register_jitable
def matched_p1(p1e: Any, length: Any, theta_rate: Any, k1: Any, k2: Any) -> Any:
    """Eq. 21: ``p1 = p1E + l / (K1 + K2 / l) * thetadot``, the improved model's drag
    adjustment from its own swing rate [rad/s] and length [m]."""
    return p1e + eq21_gain(length, k1, k2) * theta_rate


@register_jitable
def theta_acceleration_in_gust_any(
    xdot: Any,
    theta: Any,
    thetadot: Any,
    length: Any,
    ldot: Any,
    u1: Any,
    gravity: Any,
    drag_factor: Any,
    mass: Any,
    gust_u: Any,
    gust_w: Any,
) -> Any:
    """Angular acceleration thetaddot of eq. 4 [rad/s^2] with the payload in a gust
    ``(gust_u forward, gust_w up)`` [m/s]; ``mass`` is M [kg].

    The drag acts on the payload's velocity relative to the moving air, ``v - gust``,
    so its moment about the aircraft gains ``gust_u cos theta - gust_w sin theta`` in
    the bracket (docs/turbulence.md).  Compiled inside the kernels; plain Python outside
    them, on floats, arrays, complex numbers (complex-step derivatives) or CasADi
    symbols (the planner), hence numpy's functions.
    """
    s = np.sin(theta)
    c = np.cos(theta)
    vx = xdot - ldot * s - length * thetadot * c - gust_u
    vy = -ldot * c + length * thetadot * s - gust_w
    air_speed = np.sqrt(vx * vx + vy * vy)
    return (-2.0 * ldot * thetadot + u1 * c - gravity * s) / length - drag_factor / (
        length * mass
    ) * (length * thetadot - xdot * c + gust_u * c - gust_w * s) * air_speed


@register_jitable
def theta_acceleration_any(xdot: Any, theta: Any, thetadot: Any, length: Any, ldot: Any,
                           u1: Any, gravity: Any, drag_factor: Any, mass: Any) -> Any:
    """Eq. 4 in still air: :func:`theta_acceleration_in_gust_any` with no gust."""
    return theta_acceleration_in_gust_any(xdot, theta, thetadot, length, ldot, u1, gravity,
                                          drag_factor, mass, 0.0, 0.0)


@register_jitable
def link_tension_any(xdot: Any, theta: Any, thetadot: Any, length: Any, ldot: Any,
                     lddot: Any, u1: Any, gravity: Any, drag_factor: Any, mass: Any,
                     gust_u: Any = 0.0, gust_w: Any = 0.0) -> Any:
    """Tension [N] of the link, its pull on the aircraft: the payload's radial equation
    ``T = e . F + M (g cos theta + u1 sin theta - lddot + l thetadot^2)`` with ``e`` the
    unit vector from the aircraft to the payload and ``F`` the drag on the payload in the
    gust (forward, up) [m/s]; ``lddot`` [m/s^2] is the link's length acceleration.  At a
    steady tow it is ``sqrt((k V^2)^2 + (M g)^2)``."""
    s = np.sin(theta)
    c = np.cos(theta)
    vx = xdot - ldot * s - length * thetadot * c - gust_u
    vy = -ldot * c + length * thetadot * s - gust_w
    air_speed = np.sqrt(vx * vx + vy * vy)
    return drag_factor * air_speed * (s * vx + c * vy) + mass * (
        gravity * c + u1 * s - lddot + length * thetadot * thetadot)


#: Eq. 4, compiled, for callers from Python on floats (the kernels inline the above).
theta_acceleration = njit(cache=True)(theta_acceleration_any)
theta_acceleration_in_gust = njit(cache=True)(theta_acceleration_in_gust_any)


@njit(cache=True)
def rhs(
    q: FloatArray,
    u1: float,
    u2: float,
    gravity: float,
    drag_factor: float,
    payload_mass: float,
    lumped_mass_per_length: float,
) -> FloatArray:
    """Right-hand side of eqs. 1-6, ``dq/dt``; the mass is ``m_p + mu l`` [kg]."""
    mass = payload_mass + lumped_mass_per_length * q[4]
    out = np.empty(6)
    out[0] = q[1]
    out[1] = u1
    out[2] = q[3]
    out[3] = theta_acceleration(q[1], q[2], q[3], q[4], q[5], u1, gravity, drag_factor, mass)
    out[4] = q[5]
    out[5] = u2
    return out


def equilibrium_angle(
    speed: float, length: float, gravity: float, drag_factor: float,
    payload_mass: float, lumped_mass_per_length: float,
) -> float:
    """Eq. 7: ``tan theta_e = 0.5 rho A C_d U^2 / (M g)``, ``M = m_p + mu l`` [rad]."""
    weight = (payload_mass + lumped_mass_per_length * length) * gravity
    return math.atan2(drag_factor * speed**2, weight)


def drag_factor_for_angle(
    theta: float, speed: float, length: float, gravity: float,
    payload_mass: float, lumped_mass_per_length: float,
) -> float:
    """Inverse of eq. 7: the ``0.5 rho A C_d (1 + p1)`` that holds ``theta`` at ``speed``."""
    weight = (payload_mass + lumped_mass_per_length * length) * gravity
    return math.tan(theta) * weight / speed**2


def tip_position(theta: FloatArray, length: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Tip behind and below the aircraft, ``(l sin theta, l cos theta)`` [m] (eq. 8)."""
    return length * np.sin(theta), length * np.cos(theta)

