"""The simple models as CasADi functions, for the optimiser.

State ``x = (U, theta, theta_rate, L, L_rate)`` (airspeed, cable angle and rate, deployed
length and reel speed; the calibrated model adds the lagged airspeed ``U_f``), input
``u = (u1, u2)`` (aircraft and reel acceleration).  The model's own length is
``l = L (1 + p2)``, so bounds on the deployed length and reel speed apply to states.

Eq. 4 is :func:`towcable.kernels.single_link.theta_acceleration_any`, the compiled
kernel's own Python function, evaluated on CasADi symbols: the equations are written
once.  For the calibrated model the schedule's FITPACK splines are rebuilt as CasADi
B-splines from their knots and coefficients, so they are the same splines.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.kernels.single_link import matched_p1, theta_acceleration_any
from towcable.matching import plane as matching
from towcable.symbolic.rest import rest_state

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

try:  # casadi-aware numpy functions on symbols (no legacy warning)
    ca.GlobalOptions.setNumpyMode(1)
except AttributeError:  # pragma: no cover - older casadi
    pass

STATES = ("speed", "theta", "theta_rate", "cable_length", "reel_rate")
INPUTS = ("aircraft_acceleration", "reel_acceleration")
#: With the aircraft (:mod:`towcable.symbolic.aircraft`): the thrust command [N] first.
AIRCRAFT_INPUTS = ("thrust_command", "reel_acceleration")


@dataclass(frozen=True)
class PlanModel:
    """A simple model for the optimiser: ``f(x, u)``, the tip ``(behind, below)`` and
    the model's length scale, all CasADi functions."""

    name: str
    f: Any  # ca.Function (x, u) -> dx/dt
    tip: Any  # ca.Function x -> (behind, below)
    states: tuple[str, ...]
    lag: float  # schedule lag [s]; 0 without a lagged speed state
    inputs: tuple[str, ...] = INPUTS
    #: with the aircraft (:mod:`towcable.symbolic.aircraft`): the engine's lag [s] and
    #: the trimmed thrust as a function of the state; 0 and None without it
    thrust_lag: float = 0.0
    trim: Any = None

    @property
    def nx(self) -> int:
        """The number of states."""
        return len(self.states)

    @property
    def flies_aircraft(self) -> bool:
        """True if the first input is the thrust command and the last state the thrust."""
        return self.trim is not None

    def steady_state(self, speed: float, length: float) -> np.ndarray:
        """The state at rest in the steady tow of ``speed`` and deployed ``length`` (with
        the aircraft, its thrust trimmed: the rest input is ``(thrust, 0)``)."""
        x = np.array([speed, 0.3, 0.0, length, 0.0] + ([speed] if self.lag > 0 else []))
        # theta_dot' = 0 (eq. 7 holds; p1E, p2 may vary with speed and length)
        if not self.flies_aircraft:
            return rest_state(self.f, x, unknowns=[1], equations=[2], inputs=np.zeros(2),
                              tolerance=0.0)
        # theta_dot' = 0 and dV/dt = 0: the thrust the trim needs
        x = np.append(x, float(self.trim(np.append(x, 0.0))))
        return rest_state(self.f, x, unknowns=[1, x.size - 1], equations=[2, 0],
                          inputs=np.zeros(2), tolerance=0.0)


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


#: The physical and matching parameters of the simple models, in the order the FMU
#: export lists them, with units and descriptions (each model uses a subset:
#: :func:`parameter_names`).
PARAMETERS: dict[str, tuple[str, str]] = {
    "gravity": ("m/s2", "gravitational acceleration g"),
    "air_density": ("kg/m3", "air density rho_air"),
    "payload_mass": ("kg", "payload mass m_p"),
    "payload_drag_area": ("m2", "payload reference area A = pi d_p^2 / 4"),
    "payload_drag_coefficient": ("1", "payload drag coefficient C_d"),
    "lumped_mass_per_length": ("kg/m", "cable mass per length lumped at the payload "
                               "(w / 2: eq. 4's M = m_p + w l / 2)"),
    "p1E": ("1", "drag correction at the matched equilibrium (eq. 19)"),
    "p2": ("1", "length correction l = L (1 + p2) (eq. 11)"),
    "K1": ("1", "eq. 21 gain K1"),
    "K2": ("m", "eq. 21 gain K2"),
}


def parameter_names(design_model: str, calibrated: bool = False) -> tuple[str, ...]:
    """The parameters a simple model depends on (a calibrated model's p1E and p2 are its
    schedule's, not parameters)."""
    physical = tuple(list(PARAMETERS)[:6])
    if calibrated:
        return (*physical, "K1", "K2")
    if design_model == "improved":
        return (*physical, "p1E", "p2", "K1", "K2")
    if design_model == "single":
        return physical
    raise InputError(f"design_model = {design_model!r}: must be improved or single")


def parameter_values(case: Case, design_model: str = "improved",
                     calibration: Calibration | None = None) -> dict[str, float]:
    """The case's values of :func:`parameter_names`, SI."""
    values = {"gravity": case.environment.gravity,
              "air_density": case.environment.air_density,
              "payload_mass": case.payload.mass,
              "payload_drag_area": case.payload.drag_area,
              "payload_drag_coefficient": case.payload.drag_coefficient,
              "lumped_mass_per_length": case.lumped_mass_per_length}
    if calibration is not None:
        return {**values, "K1": calibration.k1, "K2": calibration.k2}
    if design_model == "improved":
        point = matching.match_equilibrium(case)
        return {**values, "p1E": point.p1e, "p2": point.p2, "K1": case.matching.k1,
                "K2": case.matching.k2}
    parameter_names(design_model)  # refuses an unknown model
    return values


@dataclass(frozen=True)
class Expressions:
    """A simple model's expressions (CasADi symbols or numbers): ``rates`` is dx/dt,
    ``tip`` (behind, below) [m], and the link's tension estimate [N]."""

    rates: list[Any]
    tip: tuple[Any, Any]
    length: Any  # the model's l [m]
    tension: Any  # the link's tension [N]: radial balance of the lumped mass
    #: the same with the payload's own drag alone (what the link carries of the pull on
    #: the aircraft, :mod:`towcable.matching.pull`) [N]
    payload_tension: Any = None


def model_expressions(x: Any, u: Any, values: Any, design_model: str = "improved",
                      calibration: Calibration | None = None) -> Expressions:
    """The expressions of a simple model on CasADi symbols (or numbers): eq. 4
    (:func:`theta_acceleration_any`, the kernel's own function) with eq. 21's drag and
    the model's length.  ``values`` maps :func:`parameter_names` to numbers or symbols:
    the planner passes the case's values, the FMU export symbols.

    The tension is the link's pull on the lumped mass from its radial equation,
    ``T = M (g cos(theta) + u1 sin(theta) + l thetadot^2 - lddot) - D (1 + p1) |V|
    (ldot - U sin(theta))``; ``lddot`` is ``(1 + p2) u2`` (a calibrated schedule's own
    second derivative is left out).  In the steady tow it is ``M g / cos(theta)``.
    """
    v = values
    drag = 0.5 * v["air_density"] * v["payload_drag_area"] * v["payload_drag_coefficient"]
    speed, theta, rate, big_l, big_ld = (x[i] for i in range(5))
    extra: list[Any] = []
    if calibration is not None:
        sched = calibration.schedule
        if len(sched.lengths) < 4:
            raise InputError("a calibrated model in CasADi needs a schedule over lengths")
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
        # eq. 21 with the swing-damping schedule on its gain (docs/calibration.md)
        p1 = p1e_fn(ca.vertcat(uf, big_l)) + calibration.damping(uf) * matched_p1(
            0.0, length, rate, v["K1"], v["K2"])
        extra = [uf_rate] if lag > 0 else []
    elif design_model == "improved":
        length, ldot = (1 + v["p2"]) * big_l, (1 + v["p2"]) * big_ld
        p1 = matched_p1(v["p1E"], length, rate, v["K1"], v["K2"])
    elif design_model == "single":
        length, ldot, p1 = big_l, big_ld, 0.0
    else:
        raise InputError(f"design_model = {design_model!r}: must be improved or single")
    mass = v["payload_mass"] + v["lumped_mass_per_length"] * length
    acc = theta_acceleration_any(speed, theta, rate, length, ldot, u[0], v["gravity"],
                                 drag * (1 + p1), mass)
    s, c = ca.sin(theta), ca.cos(theta)
    air = ca.sqrt((speed - ldot * s - length * rate * c) ** 2
                  + (-ldot * c + length * rate * s) ** 2)
    lddot = u[1] * (length / big_l)
    inertia = mass * (v["gravity"] * c + u[0] * s + length * rate**2 - lddot)
    tension = inertia - drag * (1 + p1) * air * (ldot - speed * s)
    return Expressions([u[0], rate, acc, big_ld, u[1], *extra], (length * s, length * c),
                       length, tension, inertia - drag * air * (ldot - speed * s))


def plan_model(case: Case, design_model: str = "improved",
               calibration: Calibration | None = None, aircraft: bool = False) -> PlanModel:
    """The design model of the plan (``improved``, ``single``, or the calibrated model);
    ``aircraft``: with the case's tow aircraft (:mod:`towcable.symbolic.aircraft`), the
    inputs thrust command [N] and reel acceleration."""
    # The B-spline node of the schedule exists for MX only; SX is faster otherwise.
    # (CasADi symbols are typed Any: its stubs do not mix SX and MX.)
    sym: Any = ca.SX if calibration is None else ca.MX
    lagged = calibration is not None and calibration.lag > 0
    x: Any = sym.sym("x", 5 + int(lagged) + int(aircraft))
    u: Any = sym.sym("u", 2)
    values = parameter_values(case, design_model, calibration)
    inputs, tau, trim = INPUTS, 0.0, None
    e = model_expressions(x, u, values, design_model, calibration)
    rates = e.rates
    if aircraft:
        from towcable.matching.pull import pull_correction
        from towcable.symbolic.aircraft import aircraft_rates, aircraft_values, trim_thrust

        values = {**values, **aircraft_values(case)}
        matched = pull_correction(case, design_model, calibration)
        rates = aircraft_rates(x, u, values, design_model, calibration, matched)
        inputs, tau = AIRCRAFT_INPUTS, values["thrust_time_constant"]
        trim = ca.Function("trim", [x], [trim_thrust(x, values, design_model, calibration,
                                                     matched)])
    tip = e.tip
    if calibration is not None:
        name, lag = "calibrated", calibration.lag
        states = STATES + (("lagged_speed",) if lagged else ())
    else:
        name, lag, states = design_model, 0.0, STATES
    states += ("thrust",) if aircraft else ()
    f = ca.Function("f", [x, u], [ca.vertcat(*rates)])
    return PlanModel(name, f, ca.Function("tip", [x], [ca.vertcat(*tip)]), states, lag,
                     inputs, tau, trim)
