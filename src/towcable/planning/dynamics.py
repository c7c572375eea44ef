"""The simple models as CasADi functions, for the optimiser.

State ``x = (U, theta, theta_rate, L, L_rate)`` (airspeed, cable angle and rate, deployed
length and reel speed; the calibrated model adds the lagged airspeed ``U_f``), input
``u = (u1, u2)`` (aircraft and reel acceleration).  The model's own length is
``l = L (1 + p2)``, so bounds on the deployed length and reel speed apply to states.

Eq. 4 is :func:`towcable.models.single_link.theta_acceleration_any`, the compiled
kernel's own Python function, evaluated on CasADi symbols: the equations are written
once.  For the calibrated model the schedule's FITPACK splines are rebuilt as CasADi
B-splines from their knots and coefficients, so they are the same splines.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from towcable import matching
from towcable.case import Case
from towcable.models.single_link import theta_acceleration_any

if TYPE_CHECKING:
    from towcable.calibration import Calibration

try:  # casadi-aware numpy functions on symbols (no legacy warning)
    ca.GlobalOptions.setNumpyMode(1)
except AttributeError:  # pragma: no cover - older casadi
    pass

STATES = ("speed", "theta", "theta_rate", "cable_length", "reel_rate")
INPUTS = ("aircraft_acceleration", "reel_acceleration")


@dataclass(frozen=True)
class PlanModel:
    """A simple model for the optimiser: ``f(x, u)``, the tip ``(behind, below)`` and
    the model's length scale, all CasADi functions."""

    name: str
    f: Any  # ca.Function (x, u) -> dx/dt
    tip: Any  # ca.Function x -> (behind, below)
    states: tuple[str, ...]
    lag: float  # schedule lag [s]; 0 without a lagged speed state

    @property
    def nx(self) -> int:
        return len(self.states)

    def steady_state(self, speed: float, length: float) -> np.ndarray:
        """The state at rest in the steady tow of ``speed`` and deployed ``length``."""
        x = np.array([speed, 0.0, 0.0, length, 0.0] + ([speed] if self.lag > 0 else []))
        theta = 0.3
        for _ in range(60):  # Newton on theta_dot' = 0 (eq. 7 holds; p1E, p2 may vary)
            x[1] = theta
            g = float(self.f(x, [0.0, 0.0])[2])
            x[1] = theta + 1e-7
            dg = (float(self.f(x, [0.0, 0.0])[2]) - g) / 1e-7
            step = g / dg
            theta -= step
            if abs(step) < 1e-15:
                break
        x[1] = theta
        return x


def _bspline_2d(spline: Any) -> Any:
    """A scipy ``RectBivariateSpline`` as a CasADi function of ``(u, l)``: same knots,
    coefficients and degrees, hence the same spline."""
    fx, fy = spline.get_knots()  # full knot vectors, boundary repeats included
    kx, ky = spline.degrees
    coeffs = spline.get_coeffs().reshape(fx.size - kx - 1, fy.size - ky - 1)
    x = ca.MX.sym("x", 2)
    value = ca.bspline(x, ca.DM(coeffs.ravel(order="F")), [list(fx), list(fy)], [kx, ky], 1,
                       {})
    return ca.Function("spline", [x], [value])


def plan_model(case: Case, design_model: str = "improved",
               calibration: Calibration | None = None) -> PlanModel:
    """The design model of the plan (``improved``, ``single``, or the calibrated model)."""
    g, mp, mu = case.environment.gravity, case.payload.mass, case.lumped_mass_per_length
    drag = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient
    # The B-spline node of the schedule exists for MX only; SX is faster otherwise.
    # (CasADi symbols are typed Any: its stubs do not mix SX and MX.)
    sym: Any = ca.SX if calibration is None else ca.MX
    x: Any = sym.sym("x", 5 if calibration is None or calibration.lag <= 0 else 6)
    u: Any = sym.sym("u", 2)
    speed, theta, rate, big_l, big_ld = (x[i] for i in range(5))
    if calibration is not None:
        sched = calibration.schedule
        if len(sched.lengths) < 4:
            raise ValueError("planning on a calibration needs a schedule over lengths")
        p1e_fn, p2_fn = (_bspline_2d(s) for s in sched._splines)
        lag = calibration.lag
        uf = x[5] if lag > 0 else speed
        uf_rate = (speed - uf) / lag if lag > 0 else u[0]
        at: Any = ca.MX.sym("at", 2)
        p2_grad = ca.Function("p2_grad", [at], [ca.jacobian(p2_fn(at), at)])
        p2 = p2_fn(ca.vertcat(uf, big_l))
        p2_dot = p2_grad(ca.vertcat(uf, big_l)) @ ca.vertcat(uf_rate, big_ld)
        length = big_l * (1 + p2)
        ldot = big_ld * (1 + p2) + big_l * p2_dot
        p1 = p1e_fn(ca.vertcat(uf, big_l)) + length / (calibration.k1 + calibration.k2
                                                        / length) * rate
        extra = [uf_rate] if lag > 0 else []
        name, states = "calibrated", STATES + (("lagged_speed",) if lag > 0 else ())
    else:
        lag = 0.0
        if design_model == "improved":
            point = matching.match_equilibrium(case)
            p1e, scale, k1, k2, gain = (point.p1e, 1 + point.p2, case.matching.k1,
                                        case.matching.k2, 1.0)
        elif design_model == "single":
            p1e, scale, k1, k2, gain = 0.0, 1.0, 0.0, 1.0, 0.0
        else:
            raise ValueError(f"design_model = {design_model!r}: must be improved or single")
        length, ldot = scale * big_l, scale * big_ld
        p1 = p1e + gain * length / (k1 + k2 / length) * rate
        extra, name, states = [], design_model, STATES
    acc = theta_acceleration_any(speed, theta, rate, length, ldot, u[0], g,
                                 drag * (1 + p1), mp + mu * length)
    f = ca.Function("f", [x, u], [ca.vertcat(u[0], rate, acc, big_ld, u[1], *extra)])
    tip = ca.Function("tip", [x], [ca.vertcat(length * ca.sin(theta),
                                              length * ca.cos(theta))])
    return PlanModel(name, f, tip, states, lag)
