"""State-space models of every towed-cable model at a steady tow, derivatives exact.

``linearize(case, model, speed, cable_length, calibration)`` returns a
:class:`~towcable.control.linear_model.LinearModel` ``dx/dt = A dx + B du``,
``dy = C dx + D du`` about the steady tow at ``speed`` [m/s] with ``cable_length`` [m]
deployed (default: the case's).  Inputs are ``aircraft_acceleration`` (u1) and
``reel_acceleration`` (u2) [m/s^2]; outputs ``tip_behind``, ``tip_below``, the deployed
``cable_length`` [m] and ``top_tension`` [N] (the cable's pull on the aircraft: the top
element's for ``multi``, the link's for the simple models, from the payload's radial
equation, :func:`~towcable.kernels.single_link.link_tension_any`).  The gusts ``gust_u``
(forward) and ``gust_w`` (up) enter through the model's
:class:`~towcable.control.linear_model.Disturbance`: at the payload alone for the simple
models, at every node (and the aircraft, whose gust the top element's drag sees) with its
own delay for ``multi``.

States:

* ``single`` and ``improved`` (eq. 4 with eqs. 9-11 and 21): speed, theta, theta_rate,
  the model's own length ``l = L (1 + p2)`` and its rate (the position ``x`` is left out:
  nothing depends on it);
* ``improved`` with a calibration (the speed-scheduled model): speed, theta, theta_rate,
  deployed length ``L``, its rate, and the lagged airspeed ``U_f`` when the schedule has
  a lag; ``l = L (1 + p2(U_f, L))`` is then algebraic;
* ``multi``: ``(x, z, vx, vz)`` of nodes 1..n (aircraft frame, x forward, z up), then
  speed, deployed length and reel rate, 4 n + 3 in all.

Derivatives are complex-step (Squire and Trapp 1998): ``f'(x) = Im f(x + i h) / h`` with
``h = 1e-30`` has no subtractive cancellation, so A, B, C are exact to round-off.  The
right-hand sides differentiated are the complex-safe forms of eq. 4
(:func:`~towcable.kernels.single_link.theta_acceleration_any`) and of the multi-link
kernel (:mod:`towcable.kernels.multi_link_numpy`), which the tests hold to the compiled
kernels; the schedule's splines enter through their analytic derivatives.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError, OperatingPointError
from towcable.control.linear_model import (
    Disturbance,
    LinearModel,
    OperatingPoint,
    VectorField,
    complex_step_jacobian,
    gust_entry,
)
from towcable.kernels import multi_link, multi_link_numpy
from towcable.kernels import single_link as sl
from towcable.matching import plane as matching
from towcable.statics.shape import static_shape

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]
INPUTS = ("aircraft_acceleration", "reel_acceleration")
OUTPUTS = ("tip_behind", "tip_below", "cable_length", "top_tension")
#: The plane's gust inputs and their columns of a (forward, right, up) gust.
GUST_INPUTS = ("gust_u", "gust_w")
GUST_COLUMNS = (0, 2)
Jacobian = Callable[[Callable[[Any], Any], FloatArray], FloatArray]


@dataclass(frozen=True)
class ModelPieces:
    """What one model's linearisation is made of (each builder gives one)."""

    field: VectorField  # f(x, u) [state rates]
    positions: Callable[[Any], Any]  # (tip_behind, tip_below, cable_length)(x) [m]
    gusts: Callable[[Any, Any], Any]  # f(x, g) at held inputs, g (points, 3) [m/s]
    tension: Callable[[Any, Any, Any], Any]  # top tension T(x, u, g) [N]
    x0: FloatArray
    point: OperatingPoint
    states: tuple[str, ...]
    forward: FloatArray  # the gust points' forward positions [m], payload last
    up: FloatArray  # their heights relative to the aircraft [m]
    jacobian: Jacobian  # complex step, or central differences for float-only kernels
    #: the cable's pull on the aircraft (behind, down) [N] at (x, u) (a simple model's:
    #: its payload's tension, to which the matched pull adds), and the cable mass that
    #: rides with the aircraft [kg] (docs/aircraft.md); None: not given
    pull: Callable[[Any, Any], Any] | None = None
    riding_mass: float = 0.0
    #: whether ``pull`` depends on the aircraft's acceleration ``u[0]`` (a link's tension
    #: does, through the payload's radial equation; the cable's is a state's)
    pull_reads_acceleration: bool = True
    #: ``field`` and ``pull`` on floats alone, compiled (the plant integrates with them);
    #: None: ``field`` and ``pull``
    fast_field: VectorField | None = None
    fast_pull: Callable[[Any, Any], Any] | None = None


def linearize(case: Case, model: str = "improved", speed: float | None = None,
              cable_length: float | None = None, calibration: Calibration | None = None,
              aircraft: bool = False, gust_states: bool = False) -> LinearModel:
    """The linear model of ``model`` at the steady tow (see the module docstring).

    Plane cases only; a circle case's orbit linearises in the turning frame
    (:func:`towcable.control.turning.linearize_orbit`; :func:`towcable.api.linearize`
    picks the one that applies).

    Raises :class:`~towcable.case.errors.OperatingPointError` when the model has no steady
    tow there, :class:`~towcable.case.errors.InputError` for an unknown model or a
    calibration with another model.
    """
    case.require_plane("linearisation (a circle case linearises about its orbit)")
    u = case.tow.speed if speed is None else float(speed)
    length = case.cable.length if cable_length is None else float(cable_length)
    if not (u > 0 and math.isfinite(u)):
        raise InputError(f"speed = {u}: must be a finite number > 0 [m/s]")
    if not (length > 0 and math.isfinite(length)):
        raise InputError(f"cable_length = {length}: must be a finite number > 0 [m]")
    if calibration is not None and model != "improved":
        raise InputError(f"a calibration applies to model 'improved', not {model!r}")
    at = case if cable_length is None else case.updated({"cable": {"length": length}})
    pieces = model_pieces(at, model, u, calibration, gust_states)
    name = model if calibration is None else "calibrated"
    if aircraft:  # the tow aircraft in the loop: thrust in place of its acceleration
        from towcable.control.aircraft_plant import AIRCRAFT_INPUTS, with_aircraft
        from towcable.matching.pull import pull_correction

        correction = None if model == "multi" else pull_correction(at, model, calibration)
        return assemble(with_aircraft(pieces, at, correction), name, AIRCRAFT_INPUTS)
    return assemble(pieces, name)


def model_pieces(case: Case, model: str, speed: float,
                 calibration: Calibration | None = None,
                 gust_states: bool = False) -> ModelPieces:
    """The :class:`ModelPieces` of ``model`` (``single``, ``improved``, ``multi``; the
    calibrated model with ``calibration``, and with ``gust_states`` its breathing's states
    if it has gust terms) at its steady tow at ``speed`` [m/s].

    Raises
    ------
    InputError
        For another model name.
    """
    if model == "multi":
        return _multi(case, speed)
    if model == "improved" and calibration is not None:
        from towcable.control.scheduled import scheduled_pieces

        return scheduled_pieces(case, speed, calibration, gust_states)
    if model in ("single", "improved"):
        return _single(case, speed, model)
    raise InputError(f"model = {model!r}: must be one of single, improved, multi")


def assemble(pieces: ModelPieces, name: str,
             inputs: tuple[str, ...] = INPUTS) -> LinearModel:
    """The :class:`LinearModel` of a builder's pieces: A, B, C, D and the disturbance."""
    x0, field_ = pieces.x0, pieces.field
    u0 = np.zeros(2)
    jac = pieces.jacobian
    a = jac(lambda x: field_(x, u0.astype(x.dtype)), x0)
    b = jac(lambda v: field_(x0.astype(v.dtype), v), u0)
    c_pos = jac(pieces.positions, x0)
    no_gust = np.zeros((pieces.forward.size, 3))
    c_t = jac(lambda x: pieces.tension(x, u0.astype(x.dtype), no_gust), x0)
    d_t = jac(lambda v: pieces.tension(x0.astype(v.dtype), v, no_gust), u0)
    c = np.vstack([c_pos, c_t])
    d = np.vstack([np.zeros((3, 2)), d_t])
    residual = np.max(np.abs(np.real(field_(x0.astype(complex), u0.astype(complex)))))
    # Rest to round-off: the floor is eps |A| |x0| (a stiff cable's strain is tiny).
    floor = 64 * np.finfo(float).eps * np.abs(a).max() * np.abs(x0).max()
    if not residual < max(1e-6, floor):
        raise OperatingPointError(f"the steady tow of {name} at {pieces.point.speed:g} m/s "
                                  f"is not a rest point (residual {residual:.3g})")

    def outputs(x: Any, g: Any) -> Any:
        zero = np.zeros(2, dtype=x.dtype)
        return np.concatenate([pieces.positions(x), [pieces.tension(x, zero, g)]])

    bg, dg = gust_entry(pieces.gusts, outputs, x0, pieces.forward.size, GUST_COLUMNS, jac)
    disturbance = Disturbance(GUST_INPUTS, bg, dg, pieces.forward, pieces.up,
                              np.zeros_like(pieces.forward), pieces.point.speed)
    return LinearModel(name, a, b, c, d, pieces.states, inputs, OUTPUTS, pieces.point,
                       field_, pieces.positions, disturbance=disturbance)


def payload_drag_factor(case: Case) -> float:
    """``0.5 rho A C_d`` of the payload [kg/m]."""
    return 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient


def _single(case: Case, speed: float, model: str) -> ModelPieces:
    g, mp, mu = case.environment.gravity, case.payload.mass, case.lumped_mass_per_length
    drag = payload_drag_factor(case)
    if model == "improved":
        point = matching.match_equilibrium(case, speed)
        p1e, p2 = point.p1e, point.p2
        k1, k2, gain = case.matching.k1, case.matching.k2, 1.0
    else:
        p1e = p2 = k1 = 0.0
        k2, gain = 1.0, 0.0
    scale = 1.0 + p2

    def f(x: Any, v: Any, gust: Any = None) -> Any:
        speed_, theta, rate, length, ldot = x
        p1 = p1e + gain * sl.eq21_gain(length, k1, k2) * rate
        gu, gw = (0.0, 0.0) if gust is None else (gust[-1, 0], gust[-1, 2])
        acc = sl.theta_acceleration_in_gust_any(speed_, theta, rate, length, ldot, v[0], g,
                                                drag * (1.0 + p1), mp + mu * length, gu, gw)
        return np.array([v[0], rate, acc, ldot, scale * v[1]])

    def tension(x: Any, v: Any, gust: Any) -> Any:
        speed_, theta, rate, length, ldot = x
        p1 = p1e + gain * sl.eq21_gain(length, k1, k2) * rate
        return sl.link_tension_any(speed_, theta, rate, length, ldot, scale * v[1], v[0], g,
                                   drag * (1.0 + p1), mp + mu * length, gust[-1, 0],
                                   gust[-1, 2])

    def y(x: Any) -> Any:
        return np.array([x[3] * np.sin(x[1]), x[3] * np.cos(x[1]), x[3] / scale])

    length = case.cable.length * scale
    theta = sl.equilibrium_angle(speed, length, g, drag * (1.0 + p1e), mp, mu)
    x0 = np.array([speed, theta, 0.0, length, 0.0])
    point_ = OperatingPoint(speed, case.cable.length, x0, theta, length * math.sin(theta),
                            length * math.cos(theta))
    w = case.cable.mass_per_length

    def pull(x: Any, v: Any) -> Any:
        # the payload's own tension (its drag alone); the rest of the cable's pull is the
        # matched pull (towcable.matching.pull)
        speed_, theta, rate, length, ldot = x
        t = sl.link_tension_any(speed_, theta, rate, length, ldot, scale * v[1], v[0], g,
                                drag, mp + mu * length)
        return np.array([t * np.sin(theta), t * np.cos(theta)])

    return ModelPieces(f, y, lambda x, gust: f(x, np.zeros(2, dtype=x.dtype), gust),
                       tension, x0, point_, ("speed", "theta", "theta_rate", "model_length",
                                             "model_length_rate"),
                       np.array([-point_.tip_behind]), np.array([-point_.tip_below]),
                       complex_step_jacobian, pull, (w / scale - mu) * length)


def _multi(case: Case, speed: float) -> ModelPieces:
    n = case.cable.elements
    constants = CableConstants.from_params(case)
    args = constants.kernel_args()
    below = np.full(n - 1, case.cable.length / n)
    shape = static_shape(constants, np.full(n, case.cable.length / n), speed)

    def unstrained(big_l: Any) -> Any:
        return np.concatenate([[big_l - below.sum()], below.astype(np.result_type(big_l))])

    def f(x: Any, v: Any, gust: Any = None) -> Any:
        y = x[:4 * n]
        big_u, big_l, big_ld = x[4 * n], x[4 * n + 1], x[4 * n + 2]
        rates = multi_link_numpy.rhs(y, unstrained(big_l), big_ld, big_u, v[0], *args,
                                     gusts=None if gust is None else gust[:, [0, 2]])
        return np.concatenate([rates, [v[0], big_ld, v[1]]])

    def tension(x: Any, v: Any, gust: Any) -> Any:
        return multi_link_numpy.top_tension(x, unstrained(x[4 * n + 1]), x[4 * n + 2],
                                            constants.axial_stiffness, constants.damping, 2)

    def y_out(x: Any) -> Any:
        return np.array([-x[4 * n - 4], -x[4 * n - 3], x[4 * n + 1]])

    x0 = np.concatenate([shape.state(), [speed, case.cable.length, 0.0]])
    nodes = (f"node{j}_{c}" for j in range(1, n + 1) for c in ("x", "z", "vx", "vz"))
    names = (*nodes, "speed", "cable_length", "reel_rate")
    point = OperatingPoint(speed, case.cable.length, x0, shape.theta, shape.tip_behind,
                           shape.tip_below, shape.top_tension)
    forward = np.concatenate([[0.0], x0[0:4 * n:4]])
    up = np.concatenate([[0.0], x0[1:4 * n:4]])

    def pull(x: Any, v: Any) -> Any:
        return multi_link_numpy.aircraft_pull(x[:4 * n], unstrained(x[4 * n + 1]),
                                              x[4 * n + 2], x[4 * n], *args)

    def compiled(x: Any, v: Any, gust: Any = None) -> Any:
        big_u, big_l, big_ld = x[4 * n], x[4 * n + 1], x[4 * n + 2]
        rates = multi_link.rhs(np.ascontiguousarray(x[:4 * n]), unstrained(big_l),
                               float(big_ld), float(big_u), float(v[0]), *args)
        return np.concatenate([rates, [v[0], big_ld, v[1]]])

    def compiled_pull(x: Any, v: Any) -> Any:
        return np.array(multi_link.aircraft_pull(
            np.ascontiguousarray(x[:4 * n]), unstrained(x[4 * n + 1]), float(x[4 * n + 2]),
            float(x[4 * n]), *args))

    riding = 0.5 * constants.mass_per_length * (case.cable.length - below.sum())
    return ModelPieces(f, y_out, lambda x, gust: f(x, np.zeros(2, dtype=x.dtype), gust),
                       tension, x0, point, names, forward, up, complex_step_jacobian, pull,
                       riding, pull_reads_acceleration=False, fast_field=compiled,
                       fast_pull=compiled_pull)
