"""The simple model in three dimensions: a spherical pendulum of prescribed length.

The paper's single link (eqs. 1-6) with the link free to swing sideways.  In the heading
frame of :mod:`towcable.kernels.multi_link_3d` (x forward, y left, z up, turning at
``omega``) the tip sits at ``p = l u(theta, phi)``,

    u = (-sin(theta) cos(phi), sin(phi), -cos(theta) cos(phi)),

``theta`` the in-plane angle from the downward vertical (positive behind, as eq. 4) and
``phi`` the lateral angle (positive to the left).  With ``A`` the tip's specific force
in the turning frame (drag ``F / M``, gravity, frame terms
``-a_A - 2 Omega x pdot - Omegadot x p - Omega x (Omega x p)``), projecting Newton's law on
the sphere's tangents gives

    thetaddot = u_theta . A / (l cos^2 phi) - 2 ldot thetadot / l + 2 tan(phi) thetadot phidot
    phiddot   = u_phi . A / l - 2 ldot phidot / l - sin(phi) cos(phi) thetadot^2

which for ``phi = 0``, ``omega = 0`` is eq. 4 term by term.  The drag is
``-D (1 + p1) |w| w`` with the tip's air velocity ``w = V e_x + s_v pdot + s Omega x p -
W_up e_z``; ``s = s_v = 1`` is the rigid link's physics and the turn matching may adjust
``s`` (:mod:`towcable.matching.orbit`), because the drag the simple model lumps at its
tip is mostly the cable's, spread along a chord whose turn-induced air velocity grows from
zero at the aircraft.  The swing's velocity relative to the frame grows along the chord
in the same way, so a turn calibration fits the swing-drag fraction ``s_v``
(:mod:`towcable.matching.turn_calibration`); it leaves every steady state alone
(``pdot = 0`` there).  ``M = m_p + mu l`` as in eq. 4; ``p1 = p1E + gain * thetadot``
(eq. 21 with ``gain = l_E / (K1 + K2 / l_E)``, zero for the unadjusted model).

Inputs come as the cable kernel's polynomial rows (``multi_link_solver.evaluate``):
airspeed, its rate, deployed length ``L``, reel speed, turn rate, heading, wind
acceleration east and north, vertical wind; the link is ``l = (1 + p2) L``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numba.extending import register_jitable
from numpy.typing import NDArray

from towcable.kernels.drag import body_drag_3d_any
from towcable.kernels.gust_field import heading_gust_at
from towcable.kernels.multi_link_solver import (
    HEADING_ROW,
    TRACK_EAST_ROW,
    TRACK_NORTH_ROW,
    horner,
    spatial_inputs,
)

FloatArray = NDArray[np.float64]


# direction, specific_force and angular_acceleration are compiled inside pendulum_rhs and
# plain Python outside it, on floats or on CasADi symbols (the planner writes the model
# once): hence numpy's functions, which CasADi's numpy mode maps onto its own.


@register_jitable
def direction(theta: Any, phi: Any) -> tuple[Any, Any, Any]:
    """Unit vector from the aircraft to the tip, heading frame."""
    return (-np.sin(theta) * np.cos(phi), np.sin(phi), -np.cos(theta) * np.cos(phi))


@register_jitable
def specific_force(q: Any, length: Any, length_rate: Any, airspeed: Any,
                   u1: Any, omega: Any, omega_rate: Any, wind_ax: Any,
                   wind_ay: Any, wind_up: Any, mass: Any, drag: Any,
                   turn_drag_fraction: Any, gravity: Any, gust_x: Any = 0.0,
                   gust_y: Any = 0.0, gust_z: Any = 0.0, swing_drag_fraction: Any = 1.0
                   ) -> tuple[Any, Any, Any, Any, Any, Any]:
    """``A`` of the module docstring and the tip velocity ``pdot`` relative to the frame;
    ``gust_*``: the turbulence at the tip in the heading frame (forward, left, up) [m/s];
    the drag sees ``swing_drag_fraction`` of ``pdot`` (module docstring)."""
    th, thd, ph, phd = q[0], q[1], q[2], q[3]
    ux, uy, uz = direction(th, ph)
    st, ct, sp, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
    # pdot = ldot u + l (u_theta thetadot + u_phi phidot)
    vx = length_rate * ux + length * (-ct * cp * thd + st * sp * phd)
    vy = length_rate * uy + length * (cp * phd)
    vz = length_rate * uz + length * (st * cp * thd + ct * sp * phd)
    px, py, _pz = length * ux, length * uy, length * uz
    s, sv = turn_drag_fraction, swing_drag_fraction
    fx, fy, fz = body_drag_3d_any(airspeed + sv * vx - s * omega * py - gust_x,
                                  sv * vy + s * omega * px - gust_y,
                                  sv * vz - wind_up - gust_z, drag)
    ax = fx / mass - (u1 + wind_ax) + 2.0 * omega * vy + omega_rate * py + omega * omega * px
    ay = fy / mass - (airspeed * omega + wind_ay) - 2.0 * omega * vx - omega_rate * px \
        + omega * omega * py
    az = fz / mass - gravity
    return ax, ay, az, vx, vy, vz


@register_jitable
def tensor_polynomial(c: Any, x: Any, y: Any, z: Any) -> tuple[Any, Any, Any, Any]:
    """``sum c[a, b, k] x^a y^b z^k`` and its three partial derivatives (nested Horner;
    floats, arrays or CasADi symbols)."""
    p = px = py = pz = 0.0 * x
    for a in range(c.shape[0] - 1, -1, -1):
        q = qy = qz = 0.0 * x
        for b in range(c.shape[1] - 1, -1, -1):
            r = rz = 0.0 * x
            for k in range(c.shape[2] - 1, -1, -1):
                rz = rz * z + r
                r = r * z + c[a, b, k]
            qy = qy * y + q
            q = q * y + r
            qz = qz * y + rz
        px = px * x + p
        p = p * x + q
        py = py * x + qy
        pz = pz * x + qz
    return p, px, py, pz


@register_jitable
def link(schedule: Any, reference: Any, p1: Any, p1_gain: Any, p2: Any,
         turn_drag_fraction: Any, airspeed: Any, u1: Any, deployed: Any, reel_rate: Any,
         omega: Any, omega_rate: Any) -> tuple[Any, Any, Any, Any, Any]:
    """``(p1, p1_gain, s, l, ldot)`` at the inputs: the constants, or a turn calibration's
    ``schedule`` ``(4, na, nb, nc)`` (rows p1, p1_gain, p2, s) of tensor polynomials in
    ``x = V / V_ref - 1``, ``y = L / L_ref - 1`` and ``z = mu^2``, ``mu = L omega / V``
    (``reference = (V_ref, L_ref)``); then ``l = (1 + p2) L`` and ``ldot`` is its exact
    rate (the tangential equations need no ``lddot``: it acts along the link)."""
    if schedule.shape[1] == 0:
        return (p1, p1_gain, turn_drag_fraction, (1.0 + p2) * deployed,
                (1.0 + p2) * reel_rate)
    x = airspeed / reference[0] - 1.0
    y = deployed / reference[1] - 1.0
    mu = deployed * omega / airspeed
    p1_now, _, _, _ = tensor_polynomial(schedule[0], x, y, mu * mu)
    gain_now, _, _, _ = tensor_polynomial(schedule[1], x, y, mu * mu)
    p2_now, p2x, p2y, p2z = tensor_polynomial(schedule[2], x, y, mu * mu)
    s_now, _, _, _ = tensor_polynomial(schedule[3], x, y, mu * mu)
    mu_rate = (reel_rate * omega + deployed * omega_rate) / airspeed \
        - deployed * omega * u1 / (airspeed * airspeed)
    p2_rate = p2x * u1 / reference[0] + p2y * reel_rate / reference[1] \
        + p2z * 2.0 * mu * mu_rate
    return (p1_now, gain_now, s_now, (1.0 + p2_now) * deployed,
            (1.0 + p2_now) * reel_rate + deployed * p2_rate)


@register_jitable
def tip_accelerations(q: Any, airspeed: Any, u1: Any, deployed: Any, reel_rate: Any,
                      omega: Any, omega_rate: Any, wind_ax: Any, wind_ay: Any,
                      wind_up: Any, payload_mass: Any, lumped_mass_per_length: Any,
                      drag_factor: Any, gravity: Any, p1: Any, p1_gain: Any, p2: Any,
                      turn_drag_fraction: Any, swing_drag_fraction: Any, schedule: Any,
                      reference: Any, gust_x: Any = 0.0, gust_y: Any = 0.0,
                      gust_z: Any = 0.0) -> tuple[Any, Any, Any, Any, Any, Any]:
    """``(thetaddot, phiddot, A_x, A_y, A_z, l)``: the pendulum's equations from the
    inputs (those of :func:`pendulum_rhs`) and its constants, written once for the kernel,
    the steady states, the linearisation and the CasADi model."""
    p1_now, gain, s, length, length_rate = link(
        schedule, reference, p1, p1_gain, p2, turn_drag_fraction, airspeed, u1, deployed,
        reel_rate, omega, omega_rate)
    mass = payload_mass + lumped_mass_per_length * length
    drag = drag_factor * (1.0 + p1_now + gain * q[1])
    ax, ay, az, _, _, _ = specific_force(q, length, length_rate, airspeed, u1, omega,
                                         omega_rate, wind_ax, wind_ay, wind_up, mass, drag,
                                         s, gravity, gust_x, gust_y, gust_z,
                                         swing_drag_fraction)
    thdd, phdd = angular_acceleration(q, length, length_rate, ax, ay, az)
    return thdd, phdd, ax, ay, az, length


@register_jitable
def angular_acceleration(q: Any, length: Any, length_rate: Any, ax: Any,
                         ay: Any, az: Any) -> tuple[Any, Any]:
    """``(thetaddot, phiddot)`` from the specific force ``A`` (module docstring)."""
    th, thd, ph, phd = q[0], q[1], q[2], q[3]
    st, ct, sp, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
    a_theta = -ct * cp * ax + st * cp * az
    a_phi = st * sp * ax + cp * ay + ct * sp * az
    thdd = a_theta / (length * cp * cp) - 2.0 * length_rate * thd / length \
        + 2.0 * (sp / cp) * thd * phd
    phdd = a_phi / length - 2.0 * length_rate * phd / length - sp * cp * thd * thd
    return thdd, phdd


@njit(cache=True)
def pendulum_rhs(t: float, q: FloatArray, inputs: FloatArray, lefts: FloatArray,
                 payload_mass: float, lumped_mass_per_length: float, drag_factor: float,
                 gravity: float, p1: float, p1_gain: float, p2: float,
                 turn_drag_fraction: float, swing_drag_fraction: float, schedule: FloatArray,
                 reference: FloatArray, field: tuple) -> FloatArray:
    """``dq/dt`` of ``q = (theta, thetadot, phi, phidot)``.

    ``field`` is the turbulence (:mod:`towcable.kernels.gust_field`, no layers in still
    air), sampled at the tip, where the model's drag acts, at its place in the air mass
    (``inputs`` rows 10 and 11: the aircraft's position there; row 5 its heading).

    ``drag_factor`` is the unadjusted ``D = 0.5 rho A C_d`` [kg/m]; the model uses
    ``D (1 + p1 + p1_gain thetadot)`` and the link ``l = (1 + p2) L``, or a turn
    calibration's ``schedule`` of them (:func:`link`,
    :mod:`towcable.matching.turn_calibration`).
    """
    airspeed, u1, deployed, reel_rate, omega, omega_rate, wind_ax, wind_ay, wind_up = \
        spatial_inputs(t, inputs, lefts)
    gx = gy = gz = 0.0
    if field[1].shape[0] > 0:
        _, _, _, length, _ = link(schedule, reference, p1, p1_gain, p2, turn_drag_fraction,
                                  airspeed, u1, deployed, reel_rate, omega, omega_rate)
        ux, uy, uz = direction(q[0], q[2])
        gu, gv, gz = heading_gust_at(
            field, horner(inputs[TRACK_EAST_ROW], t - lefts[TRACK_EAST_ROW]),
            horner(inputs[TRACK_NORTH_ROW], t - lefts[TRACK_NORTH_ROW]),
            horner(inputs[HEADING_ROW], t - lefts[HEADING_ROW]), length * ux, length * uy,
            length * uz)
        gx, gy = gu, -gv  # heading frame: y is to the left
    thdd, phdd, _, _, _, _ = tip_accelerations(
        q, airspeed, u1, deployed, reel_rate, omega, omega_rate, wind_ax, wind_ay, wind_up,
        payload_mass, lumped_mass_per_length, drag_factor, gravity, p1, p1_gain, p2,
        turn_drag_fraction, swing_drag_fraction, schedule, reference, gx, gy, gz)
    out = np.empty(4)
    out[0] = q[1]
    out[1] = thdd
    out[2] = q[3]
    out[3] = phdd
    return out
