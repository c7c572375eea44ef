"""The tow aircraft in a simple model's CasADi expressions (``towcable plan`` with
``[plan.bounds] thrust``, docs/aircraft.md).

The aircraft is the point mass of :mod:`towcable.kernels.aircraft` with the engine's
lag: the state gains the thrust ``T`` [N] (last), the first input becomes the thrust
command ``T_c`` [N], and

``(m + m_r) dV/dt = T - D(V, P_down) - P_behind``,  ``dT/dt = (T_c - T) / tau``.

The cable pulls the aircraft with the payload's own tension ``S`` along the link plus the
matched pull ``dP(V, L)`` (:mod:`towcable.matching.pull`): ``P_behind = S sin(theta) +
dP_behind`` and ``P_down = S cos(theta) + dP_down``; the cable mass the link does not
carry rides with the aircraft (``m_r = w L - mu l``).  The tension is affine in the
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
from towcable.kernels.aircraft import polar_drag, pulled_acceleration
from towcable.matching.pull import PullCorrection

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

#: The aircraft's parameters in a model's values (and an FMU's), with units.
AIRCRAFT_PARAMETERS: dict[str, tuple[str, str]] = {
    "aircraft_mass": ("kg", "tow aircraft mass m"),
    "wing_area": ("m2", "tow aircraft wing area S"),
    "zero_lift_drag_coefficient": ("1", "tow aircraft zero-lift drag coefficient C_D0"),
    "induced_drag_factor": ("1", "tow aircraft induced drag factor k (C_D = C_D0 + k C_L^2)"),
    "thrust_time_constant": ("s", "the engine's lag tau (dT/dt = (T_c - T) / tau)"),
    "cable_mass_per_length": ("kg/m", "cable mass per length w (what the link does not "
                              "carry, w L - mu l, rides with the aircraft)"),
}


def aircraft_values(case: Case) -> dict[str, float]:
    """The case's values of :data:`AIRCRAFT_PARAMETERS`, SI."""
    a = case.aircraft
    if a is None:
        from towcable.case.errors import InputError

        raise InputError("a model with the aircraft needs an [aircraft] section")
    return {"aircraft_mass": a.mass, "wing_area": a.wing_area,
            "zero_lift_drag_coefficient": a.zero_lift_drag_coefficient,
            "induced_drag_factor": a.induced_drag_factor,
            "thrust_time_constant": a.thrust_time_constant,
            "cable_mass_per_length": case.cable.mass_per_length}


def _pull(x: Any, u1_free: Any, values: dict[str, Any], design_model: str,
          calibration: Calibration | None, matched: PullCorrection
          ) -> tuple[Any, Any, Any, Any, Any]:
    """``(a, b, e, d, riding)``: ``P_down = a + b dV/dt``, ``P_behind = e + d dV/dt`` and
    the riding mass [N, kg, kg] at ``x`` with the reel acceleration ``u1_free[1]``."""
    from towcable.symbolic.plane import model_expressions

    v = values
    still = model_expressions(x, u1_free, v, design_model, calibration)
    lumped = v["payload_mass"] + v["lumped_mass_per_length"] * still.length
    riding = v["cable_mass_per_length"] * x[3] - v["lumped_mass_per_length"] * still.length
    s, c = ca.sin(x[1]), ca.cos(x[1])
    extra_behind, extra_down = matched(x[0], x[3])
    return (still.payload_tension * c + extra_down, lumped * s * c,
            still.payload_tension * s + extra_behind, lumped * s * s, riding)


def flown_acceleration(x: Any, u: Any, values: dict[str, Any], design_model: str,
                       calibration: Calibration | None, matched: PullCorrection) -> Any:
    """``dV/dt`` [m/s^2] of the aircraft with thrust ``x[-1]`` [N] on the simple model's
    link at state ``x`` (module docstring), the reel acceleration ``u[1]``; ``values``
    holds the model's parameters and :data:`AIRCRAFT_PARAMETERS`, ``matched`` the
    model's matched pull."""
    v = values
    a_, b_, e_, d_, riding = _pull(x, ca.vertcat(0.0 * u[1], u[1]), v, design_model,
                                   calibration, matched)
    return pulled_acceleration(v["aircraft_mass"] + riding,
                               v["aircraft_mass"] * v["gravity"], v["air_density"],
                               v["wing_area"], v["zero_lift_drag_coefficient"],
                               v["induced_drag_factor"], x[0], x[x.numel() - 1], a_, b_, e_,
                               d_)


def trim_thrust(x: Any, values: dict[str, Any], design_model: str,
                calibration: Calibration | None, matched: PullCorrection) -> Any:
    """The thrust [N] that holds the speed of state ``x`` (at rest: ``dV/dt = 0``)."""
    v = values
    a_, _, e_, _, _ = _pull(x, ca.DM.zeros(2), v, design_model, calibration, matched)
    return polar_drag(v["air_density"], v["wing_area"], v["zero_lift_drag_coefficient"],
                      v["induced_drag_factor"], x[0], v["aircraft_mass"] * v["gravity"]
                      + a_) + e_


def aircraft_rates(x: Any, u: Any, values: dict[str, Any], design_model: str,
                   calibration: Calibration | None, matched: PullCorrection) -> list[Any]:
    """The state rates of the simple model with the aircraft: the model's, driven by
    :func:`flown_acceleration`, then the engine's ``(T_c - T) / tau``."""
    from towcable.symbolic.plane import model_expressions

    u1 = flown_acceleration(x, u, values, design_model, calibration, matched)
    e = model_expressions(x, ca.vertcat(u1, u[1]), values, design_model, calibration)
    return [*e.rates, (u[0] - x[x.numel() - 1]) / values["thrust_time_constant"]]
