"""The tow aircraft in a simple model's CasADi expressions (``towcable plan`` with
``[plan.bounds] thrust``, docs/aircraft.md).

The aircraft is the point mass of :mod:`towcable.kernels.aircraft` with the engine's
lag: the state gains the thrust ``T`` [N] (last), the first input becomes the thrust
command ``T_c`` [N], and

``(m + m_r) dV/dt = T - D(V, P_down) - P_behind``,  ``dT/dt = (T_c - T) / tau``.

The link pulls the aircraft with its tension ``S`` along the link, ``P_behind = S
sin(theta)`` and ``P_down = S cos(theta) + (w L - mu l) g``: the cable the link does not
carry rides with the aircraft (``m_r = w L - mu l``).  The link's tension is affine in the
aircraft's acceleration, ``S = S_0 + M sin(theta) dV/dt`` (the payload's radial equation,
:func:`~towcable.symbolic.plane.model_expressions`, ``M = m_p + mu l``), and the induced
drag makes ``D`` quadratic in ``P_down``, so the momentum balance is a quadratic in
``dV/dt``, solved in closed form (its root near the linear one; the model's splines are
evaluated once).  These are the equations of the plant
(:mod:`towcable.control.aircraft_plant`), which the tests hold them to.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import casadi as ca

from towcable.case.case import Case
from towcable.kernels.aircraft import polar_drag

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

def flown_acceleration(case: Case, x: Any, u: Any, values: dict[str, Any],
                       design_model: str, calibration: Calibration | None) -> Any:
    """``dV/dt`` [m/s^2] of the aircraft with thrust ``x[-1]`` [N] on the simple model's
    link at state ``x`` (module docstring), the reel acceleration ``u[1]``."""
    from towcable.symbolic.plane import model_expressions

    a = case.aircraft
    assert a is not None
    env = case.environment
    still = model_expressions(x, ca.vertcat(0.0 * u[1], u[1]), values, design_model,
                              calibration)
    theta, big_l, thrust = x[1], x[3], x[x.numel() - 1]
    lumped = values["payload_mass"] + values["lumped_mass_per_length"] * still.length
    riding = case.cable.mass_per_length * big_l - values["lumped_mass_per_length"] \
        * still.length
    s, c = ca.sin(theta), ca.cos(theta)
    # P_down = a + b dV/dt, P_behind = e + d dV/dt; the momentum balance is then the
    # quadratic A u^2 + B u + C = 0 (the induced drag), solved in its stable form.
    a_, b_ = still.tension * c + riding * env.gravity, lumped * s * c
    e_, d_ = still.tension * s, lumped * s * s
    qs = 0.5 * env.air_density * x[0] ** 2 * a.wing_area
    k, lift = a.induced_drag_factor, a.mass * env.gravity + a_
    big_a = k * b_ * b_ / qs
    big_b = a.mass + riding + d_ + 2.0 * k * b_ * lift / qs
    big_c = qs * a.zero_lift_drag_coefficient + k * lift * lift / qs + e_ - thrust
    u1 = -2.0 * big_c / (big_b + ca.sqrt(big_b * big_b - 4.0 * big_a * big_c))
    return u1


def trim_thrust(case: Case, x: Any, values: dict[str, Any], design_model: str,
                calibration: Calibration | None) -> Any:
    """The thrust [N] that holds the speed of state ``x`` (at rest: ``dV/dt = 0``)."""
    from towcable.symbolic.plane import model_expressions

    a = case.aircraft
    assert a is not None
    env = case.environment
    still = model_expressions(x, ca.DM.zeros(2), values, design_model, calibration)
    riding = case.cable.mass_per_length * x[3] - values["lumped_mass_per_length"] \
        * still.length
    down = still.tension * ca.cos(x[1]) + riding * env.gravity
    return polar_drag(env.air_density, a.wing_area, a.zero_lift_drag_coefficient,
                      a.induced_drag_factor, x[0], a.mass * env.gravity + down) \
        + still.tension * ca.sin(x[1])
