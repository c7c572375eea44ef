"""State-space models of every towed-cable model at a steady tow, derivatives exact.

``linearize(case, model, speed, cable_length, calibration)`` returns a
:class:`LinearModel` ``dx/dt = A dx + B du``, ``dy = C dx + D du`` about the steady tow at
``speed`` [m/s] with ``cable_length`` [m] deployed (default: the case's).  Inputs are
``aircraft_acceleration`` (u1) and ``reel_acceleration`` (u2) [m/s^2]; outputs
``tip_behind``, ``tip_below`` and the deployed ``cable_length`` [m].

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
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError, OperatingPointError
from towcable.kernels import multi_link_numpy
from towcable.kernels import single_link as sl
from towcable.matching import plane as matching
from towcable.statics.shape import static_shape

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]
STEP = 1e-30
INPUTS = ("aircraft_acceleration", "reel_acceleration")
OUTPUTS = ("tip_behind", "tip_below", "cable_length")
VectorField = Callable[[Any, Any], Any]


@dataclass(frozen=True)
class OperatingPoint:
    """The steady tow a model is linearised about [SI]."""

    speed: float
    cable_length: float  # deployed
    state: FloatArray
    theta: float  # chord angle from the downward vertical [rad]
    tip_behind: float
    tip_below: float
    top_tension: float | None = None  # multi-link only [N]


@dataclass(frozen=True)
class LinearModel:
    """``dx' = A dx + B du``, ``dy = C dx + D du`` about :attr:`operating_point`."""

    model: str
    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    operating_point: OperatingPoint
    nonlinear: VectorField = field(repr=False, compare=False)
    output_map: Callable[[Any], Any] = field(repr=False, compare=False)
    #: "plane" (about the straight tow) or "turning" (about a steady orbit, in the
    #: heading frame: :mod:`towcable.control.turning`)
    frame: str = "plane"
    turn_radius: float | None = None  # [m], signed (positive left); turning frame only
    orbit: Any = field(default=None, repr=False, compare=False)  # its OrbitEquilibrium
    #: turning frame: ``E = df/d(omegadot)``, the states' shift ``z = x - E domega``
    turn_shift: Any = field(default=None, repr=False, compare=False)

    def eigenvalues(self) -> NDArray[np.complex128]:
        """Eigenvalues of A [1/s], sorted by magnitude."""
        ev = np.linalg.eigvals(self.A).astype(np.complex128)
        return ev[np.argsort(np.abs(ev), kind="stable")]

    def sparse(self) -> Any:
        """A as a ``scipy.sparse`` CSR matrix (the multi-link A is banded)."""
        from scipy.sparse import csr_matrix

        return csr_matrix(self.A)

    def to_control(self) -> Any:
        """A python-control ``StateSpace`` with the states, inputs and outputs named."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, states=list(self.states),
                          inputs=list(self.inputs), outputs=list(self.outputs),
                          name=self.model)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``towcable linearize --json``."""
        ev = self.eigenvalues()
        return {
            "model": self.model,
            "speed_m_s": self.operating_point.speed,
            "cable_length_m": self.operating_point.cable_length,
            "states": list(self.states), "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
            "D": self.D.tolist(),
            "eigenvalues": [[float(e.real), float(e.imag)] for e in ev],
            "frame": self.frame,
            **({"turn_radius_m": self.turn_radius} if self.turn_radius is not None else {}),
        }

    def mat_dict(self) -> dict[str, Any]:
        """The variables of the MATLAB file (``scipy.io.savemat``)."""
        return {"A": self.A, "B": self.B, "C": self.C, "D": self.D,
                "states": np.array(self.states, dtype=object),
                "inputs": np.array(self.inputs, dtype=object),
                "outputs": np.array(self.outputs, dtype=object),
                "speed": self.operating_point.speed,
                "cable_length": self.operating_point.cable_length,
                "x0": self.operating_point.state}


def complex_step_jacobian(f: Callable[[Any], Any], x0: FloatArray) -> FloatArray:
    """``df/dx`` at ``x0`` by complex step, one column per component [exact to round-off]."""
    x0 = np.asarray(x0, dtype=float)
    f0 = np.asarray(f(x0.astype(complex)))
    jac = np.empty((f0.size, x0.size))
    for j in range(x0.size):
        x = x0.astype(complex)
        x[j] += 1j * STEP
        jac[:, j] = np.imag(np.asarray(f(x))) / STEP
    return jac


def linearize(case: Case, model: str = "improved", speed: float | None = None,
              cable_length: float | None = None, calibration: Calibration | None = None
              ) -> LinearModel:
    """The linear model of ``model`` at the steady tow (see the module docstring).

    Plane cases only; a circle case's orbit linearises in the turning frame
    (:func:`towcable.control.turning.linearize_orbit`; :func:`towcable.api.linearize`
    picks the one that applies).

    Raises :class:`~towcable.case.errors.OperatingPointError` when the model has no steady tow
    there, ``ValueError`` for an unknown model or a calibration with another model.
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
    if model == "multi":
        field_, output, x0, point, names = _multi(at, u)
    elif model == "improved" and calibration is not None:
        field_, output, x0, point, names = _scheduled(at, u, calibration)
    elif model in ("single", "improved"):
        field_, output, x0, point, names = _single(at, u, model)
    else:
        raise InputError(f"model = {model!r}: must be one of single, improved, multi")
    u0 = np.zeros(2)
    a = complex_step_jacobian(lambda x: field_(x, u0.astype(complex)), x0)
    b = complex_step_jacobian(lambda v: field_(x0.astype(complex), v), u0)
    c = complex_step_jacobian(output, x0)
    residual = np.max(np.abs(np.real(field_(x0.astype(complex), u0.astype(complex)))))
    # Rest to round-off: the floor is eps |A| |x0| (a stiff cable's strain is tiny).
    floor = 64 * np.finfo(float).eps * np.abs(a).max() * np.abs(x0).max()
    if not residual < max(1e-6, floor):
        raise OperatingPointError(f"the steady tow of {model} at {u:g} m/s is not a rest "
                                  f"point (residual {residual:.3g})")
    return LinearModel(model if calibration is None else "calibrated", a, b, c,
                       np.zeros((3, 2)), names, INPUTS, OUTPUTS, point, field_, output)


def _drag(case: Case) -> float:
    return 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient


def _single(case: Case, speed: float, model: str) -> tuple[VectorField, Any, FloatArray,
                                                          OperatingPoint, tuple[str, ...]]:
    g, mp, mu = case.environment.gravity, case.payload.mass, case.lumped_mass_per_length
    drag = _drag(case)
    if model == "improved":
        point = matching.match_equilibrium(case, speed)
        p1e, p2 = point.p1e, point.p2
        k1, k2, gain = case.matching.k1, case.matching.k2, 1.0
    else:
        p1e = p2 = k1 = 0.0
        k2, gain = 1.0, 0.0
    scale = 1.0 + p2

    def f(x: Any, v: Any) -> Any:
        speed_, theta, rate, length, ldot = x
        p1 = p1e + gain * sl.eq21_gain(length, k1, k2) * rate
        acc = sl.theta_acceleration_any(speed_, theta, rate, length, ldot, v[0], g,
                                        drag * (1.0 + p1), mp + mu * length)
        return np.array([v[0], rate, acc, ldot, scale * v[1]])

    def y(x: Any) -> Any:
        return np.array([x[3] * np.sin(x[1]), x[3] * np.cos(x[1]), x[3] / scale])

    length = case.cable.length * scale
    theta = sl.equilibrium_angle(speed, length, g, drag * (1.0 + p1e), mp, mu)
    x0 = np.array([speed, theta, 0.0, length, 0.0])
    point_ = OperatingPoint(speed, case.cable.length, x0, theta, length * math.sin(theta),
                            length * math.cos(theta))
    return f, y, x0, point_, ("speed", "theta", "theta_rate", "model_length",
                              "model_length_rate")


def _spline(fn: Callable[..., Any], speed: Any, length: Any, du: int = 0, dl: int = 0) -> Any:
    """A schedule spline at possibly complex arguments: value plus the complex-step term
    from its analytic partial derivatives."""
    su, sl_ = float(np.real(speed)), float(np.real(length))
    value = float(fn(su, sl_, du, dl))
    iu, il = float(np.imag(speed)), float(np.imag(length))
    if iu == 0.0 and il == 0.0:
        return value
    grad = (float(fn(su, sl_, du + 1, dl)) * iu if iu else 0.0) \
        + (float(fn(su, sl_, du, dl + 1)) * il if il else 0.0)
    return value + 1j * grad


def _scheduled(case: Case, speed: float, calibration: Calibration
               ) -> tuple[VectorField, Any, FloatArray, OperatingPoint, tuple[str, ...]]:
    from towcable.case.errors import CalibrationError

    sched = calibration.schedule
    problem = sched.covers((speed, speed), (case.cable.length, case.cable.length))
    if problem:
        raise CalibrationError(f"linearize: {problem}")
    calibration.check(case.updated({"maneuver": {"aircraft_acceleration": [],
                                                  "reel_acceleration": []},
                                     "tow": {"speed": speed}}))
    g, mp, mu = case.environment.gravity, case.payload.mass, case.lumped_mass_per_length
    drag, k1, k2, lag = _drag(case), calibration.k1, calibration.k2, calibration.lag

    def p2(uf: Any, big_l: Any, du: int = 0, dl: int = 0) -> Any:
        return _spline(sched.p2_at, uf, big_l, du, dl)

    def f(x: Any, v: Any) -> Any:
        speed_, theta, rate, big_l, big_ld = x[:5]
        uf = x[5] if lag > 0 else speed_
        uf_rate = (speed_ - uf) / lag if lag > 0 else v[0]
        scale = 1.0 + p2(uf, big_l)
        length = big_l * scale
        ldot = big_ld * scale + big_l * (p2(uf, big_l, 1, 0) * uf_rate
                                         + p2(uf, big_l, 0, 1) * big_ld)
        p1 = sl.matched_p1(_spline(sched.p1e_at, uf, big_l), length, rate, k1, k2)
        acc = sl.theta_acceleration_any(speed_, theta, rate, length, ldot, v[0], g,
                                        drag * (1.0 + p1), mp + mu * length)
        out = [v[0], rate, acc, big_ld, v[1]]
        if lag > 0:
            out.append(uf_rate)
        return np.array(out)

    def y(x: Any) -> Any:
        uf = x[5] if lag > 0 else x[0]
        length = x[3] * (1.0 + p2(uf, x[3]))
        return np.array([length * np.sin(x[1]), length * np.cos(x[1]), x[3]])

    big_l = case.cable.length
    length = big_l * (1.0 + float(sched.p2_at(speed, big_l)))
    theta = sl.equilibrium_angle(speed, length, g,
                                 drag * (1.0 + float(sched.p1e_at(speed, big_l))), mp, mu)
    x0 = np.array([speed, theta, 0.0, big_l, 0.0] + ([speed] if lag > 0 else []))
    names = ("speed", "theta", "theta_rate", "cable_length", "reel_rate",
             *(("lagged_speed",) if lag > 0 else ()))
    point = OperatingPoint(speed, big_l, x0, theta, length * math.sin(theta),
                           length * math.cos(theta))
    return f, y, x0, point, names


def _multi(case: Case, speed: float) -> tuple[VectorField, Any, FloatArray, OperatingPoint,
                                              tuple[str, ...]]:
    n = case.cable.elements
    constants = CableConstants.from_params(case)
    args = constants.kernel_args()
    below = np.full(n - 1, case.cable.length / n)
    shape = static_shape(constants, np.full(n, case.cable.length / n), speed)

    def unstrained(big_l: Any) -> Any:
        return np.concatenate([[big_l - below.sum()], below.astype(np.result_type(big_l))])

    def f(x: Any, v: Any) -> Any:
        y = x[:4 * n]
        big_u, big_l, big_ld = x[4 * n], x[4 * n + 1], x[4 * n + 2]
        rates = multi_link_numpy.rhs(y, unstrained(big_l), big_ld, big_u, v[0], *args)
        return np.concatenate([rates, [v[0], big_ld, v[1]]])

    def y_out(x: Any) -> Any:
        return np.array([-x[4 * n - 4], -x[4 * n - 3], x[4 * n + 1]])

    x0 = np.concatenate([shape.state(), [speed, case.cable.length, 0.0]])
    nodes = (f"node{j}_{c}" for j in range(1, n + 1) for c in ("x", "z", "vx", "vz"))
    names = (*nodes, "speed", "cable_length", "reel_rate")
    point = OperatingPoint(speed, case.cable.length, x0, shape.theta, shape.tip_behind,
                           shape.tip_below, shape.top_tension)
    return f, y_out, x0, point, names
