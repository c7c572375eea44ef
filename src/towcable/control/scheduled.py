"""The linearisation's pieces of the speed-scheduled (calibrated) improved model.

States speed, theta, theta_rate, deployed length ``L``, its rate, with a lag the lagged
airspeed ``U_f`` and, with gust terms, the breathing ``eta`` and its rate; the link
``l = L (1 + p2(U_f, L)) (1 + eta)`` is algebraic and p1 comes from eq. 21 about the
schedule's ``p1E(U_f, L)`` with the swing-damping schedule on its gain.  Complex-safe:
the schedule's splines enter through their analytic partial derivatives, so
:func:`~towcable.control.linearize.assemble` differentiates it by complex step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from towcable.case.case import Case
from towcable.control.linear_model import OperatingPoint, complex_step_jacobian
from towcable.kernels import single_link as sl
from towcable.systems.single import GustTerms

if TYPE_CHECKING:
    from towcable.control.linearize import ModelPieces
    from towcable.matching.calibration import Calibration


def spline_value(fn: Callable[..., Any], speed: Any, length: Any, du: int = 0,
                 dl: int = 0) -> Any:
    """A schedule spline at possibly complex arguments: value plus the complex-step term
    from its analytic partial derivatives."""
    su, sl_ = float(np.real(speed)), float(np.real(length))
    value = float(fn(su, sl_, du, dl))
    iu, il = float(np.imag(speed)), float(np.imag(length))
    if iu == 0.0 and il == 0.0:
        return value
    grad = (_partial(fn, su, sl_, du, dl, 0) * iu if iu else 0.0) \
        + (_partial(fn, su, sl_, du, dl, 1) * il if il else 0.0)
    return value + 1j * grad


#: fitpack's cubic splines give derivatives up to the second; the third (the complex
#: step of a second derivative) is the central difference of the second, exact within a
#: spline piece (the second derivative is linear there).
SPLINE_ORDER = 2


def _partial(fn: Callable[..., Any], speed: float, length: float, du: int, dl: int,
             axis: int) -> float:
    """The partial derivative of order ``(du, dl)`` differentiated once more along
    ``axis`` (0: speed, 1: length)."""
    up = (du + 1, dl) if axis == 0 else (du, dl + 1)
    if max(up) <= SPLINE_ORDER:
        return float(fn(speed, length, *up))
    h = 1e-6 * max(1.0, abs(speed if axis == 0 else length))
    shift = (h, 0.0) if axis == 0 else (0.0, h)
    return (float(fn(speed + shift[0], length + shift[1], du, dl))
            - float(fn(speed - shift[0], length - shift[1], du, dl))) / (2.0 * h)


def scheduled_pieces(case: Case, speed: float, calibration: Calibration,
                     breathing: bool = False) -> ModelPieces:
    """The calibrated model's vector field, outputs, gust entry and tension at ``speed``;
    with ``breathing`` and the calibration's gust terms, also the breathing's two states
    (excited by gusts alone: a control design leaves them out)."""
    from towcable.case.errors import CalibrationError
    from towcable.control.linearize import ModelPieces, payload_drag_factor

    sched = calibration.schedule
    problem = sched.covers((speed, speed), (case.cable.length, case.cable.length))
    if problem:
        raise CalibrationError(f"linearize: {problem}")
    calibration.check(case.updated({"maneuver": {"aircraft_acceleration": [],
                                                  "reel_acceleration": []},
                                     "tow": {"speed": speed}}))
    g, mp, mu = case.environment.gravity, case.payload.mass, case.lumped_mass_per_length
    drag, k1, k2, lag = payload_drag_factor(case), calibration.k1, calibration.k2, \
        calibration.lag
    damping, terms = calibration.damping, calibration.gust
    # the admittances hold in every linearisation; the breathing's states on request
    breathing = breathing and terms is not None
    eta_at = 6 if lag > 0 else 5  # the breathing's states follow the lagged speed
    a_u, a_w, b_u, b_w, w_b = (terms if terms is not None else GustTerms()).constants()

    def p2(uf: Any, big_l: Any, du: int = 0, dl: int = 0) -> Any:
        return spline_value(sched.p2_at, uf, big_l, du, dl)

    def gust_at(gust: Any) -> tuple[Any, Any]:
        return (0.0, 0.0) if gust is None else (gust[-1, 0], gust[-1, 2])

    def link(x: Any, v: Any, gust: Any = None) -> tuple[Any, Any, Any, Any, Any, Any]:
        """``(l, ldot, lddot, U_f, U_f rate, eta'')``; ``lddot`` at held inputs."""
        speed_, big_l, big_ld = x[0], x[3], x[4]
        uf = x[5] if lag > 0 else speed_
        uf_rate = (speed_ - uf) / lag if lag > 0 else v[0]
        uf_acc = (v[0] - uf_rate) / lag if lag > 0 else 0.0 * v[0]
        scale = 1.0 + p2(uf, big_l)
        pu, pl = p2(uf, big_l, 1, 0), p2(uf, big_l, 0, 1)
        p2_rate = pu * uf_rate + pl * big_ld
        ldot = big_ld * scale + big_l * p2_rate
        p2_acc = (p2(uf, big_l, 2, 0) * uf_rate**2 + 2.0 * p2(uf, big_l, 1, 1) * uf_rate
                  * big_ld + p2(uf, big_l, 0, 2) * big_ld**2 + pu * uf_acc + pl * v[1])
        lddot = v[1] * scale + 2.0 * big_ld * p2_rate + big_l * p2_acc
        length = big_l * scale
        if not breathing:
            return length, ldot, lddot, uf, uf_rate, 0.0
        # the breathing (kernel mode 2): l = l_s (1 + eta), eta driven by the payload's gust
        eta, eta_rate = x[eta_at], x[eta_at + 1]
        g_u, g_w = gust_at(gust)
        eta_acc = w_b**2 * (b_u * g_u + b_w * g_w - eta) - 2.0 * w_b * eta_rate
        return (length * (1.0 + eta), ldot * (1.0 + eta) + length * eta_rate,
                lddot * (1.0 + eta) + 2.0 * ldot * eta_rate + length * eta_acc, uf, uf_rate,
                eta_acc)

    def drag_gust(gust: Any) -> tuple[Any, Any]:
        g_u, g_w = gust_at(gust)
        return a_u * g_u, a_w * g_w

    def p1_of(uf: Any, big_l: Any, length: Any, rate: Any) -> Any:
        return spline_value(sched.p1e_at, uf, big_l) + damping(uf) * sl.matched_p1(
            0.0, length, rate, k1, k2)

    def f(x: Any, v: Any, gust: Any = None) -> Any:
        speed_, theta, rate, big_l, big_ld = x[:5]
        length, ldot, _, uf, uf_rate, eta_acc = link(x, v, gust)
        p1 = p1_of(uf, big_l, length, rate)
        acc = sl.theta_acceleration_in_gust_any(speed_, theta, rate, length, ldot, v[0], g,
                                                drag * (1.0 + p1), mp + mu * length,
                                                *drag_gust(gust))
        out = [v[0], rate, acc, big_ld, v[1]]
        if lag > 0:
            out.append(uf_rate)
        if breathing:
            out += [x[eta_at + 1], eta_acc]
        return np.array(out)

    def tension(x: Any, v: Any, gust: Any) -> Any:
        length, ldot, lddot, uf, _, _ = link(x, v, gust)
        p1 = p1_of(uf, x[3], length, x[2])
        return sl.link_tension_any(x[0], x[1], x[2], length, ldot, lddot, v[0], g,
                                   drag * (1.0 + p1), mp + mu * length, *drag_gust(gust))

    def y(x: Any) -> Any:
        uf = x[5] if lag > 0 else x[0]
        length = x[3] * (1.0 + p2(uf, x[3])) * (1.0 + x[eta_at] if breathing else 1.0)
        return np.array([length * np.sin(x[1]), length * np.cos(x[1]), x[3]])

    big_l = case.cable.length
    length = big_l * (1.0 + float(sched.p2_at(speed, big_l)))
    theta = sl.equilibrium_angle(speed, length, g,
                                 drag * (1.0 + float(sched.p1e_at(speed, big_l))), mp, mu)
    x0 = np.array([speed, theta, 0.0, big_l, 0.0] + ([speed] if lag > 0 else [])
                  + ([0.0, 0.0] if breathing else []))
    names = ("speed", "theta", "theta_rate", "cable_length", "reel_rate",
             *(("lagged_speed",) if lag > 0 else ()),
             *(("breathing", "breathing_rate") if breathing else ()))
    point = OperatingPoint(speed, big_l, x0, theta, length * math.sin(theta),
                           length * math.cos(theta))
    w = case.cable.mass_per_length

    def pull(x: Any, v: Any) -> Any:
        # the payload's own tension (its drag alone); the rest of the cable's pull is the
        # matched pull (towcable.matching.pull)
        length, ldot, lddot, _, _, _ = link(x, v)
        t = sl.link_tension_any(x[0], x[1], x[2], length, ldot, lddot, v[0], g, drag,
                                mp + mu * length)
        return np.array([t * np.sin(x[1]), t * np.cos(x[1])])

    return ModelPieces(f, y, lambda x, gust: f(x, np.zeros(2, dtype=x.dtype), gust),
                       tension, x0, point, names, np.array([-point.tip_behind]),
                       np.array([-point.tip_below]), complex_step_jacobian, pull,
                       w * big_l - mu * length)
