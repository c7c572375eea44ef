"""The simple model of a 3-D case: the spherical pendulum of
:mod:`towcable.kernels.spherical_pendulum`, with the paper's adjustments.

``p1`` scales the payload drag (eq. 9, with eq. 21's ``gain * thetadot``), ``p2`` the
length (eq. 10), and ``turn_drag_fraction`` (``s``) how much of the turn's air velocity
``Omega x p`` the lumped drag sees (1: a rigid link; matched in
:mod:`towcable.matching.orbit`).  The state is ``(theta, thetadot, phi, phidot)``;
integrated by scipy's DOP853 segment by segment, inputs from inside each segment.  A run
starts at the model's own steady state at ``t = 0`` (:func:`steady_angles`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import OperatingPointError
from towcable.case.path import HeldInputs, SpatialProfile, flight_profile
from towcable.case.turbulence import GustField, case_field, gust_outputs
from towcable.case.wind import initial_wind_up
from towcable.kernels import spherical_pendulum as sp
from towcable.kernels.gust_field import still_air
from towcable.systems import SystemBase

if TYPE_CHECKING:
    from towcable.statics.orbit import OrbitEquilibrium

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TurnSchedule:
    """A turn calibration's schedule (:mod:`towcable.matching.turn_calibration`): ``p1``,
    ``p1_gain``, ``p2`` and ``s`` as tensor polynomials
    ``sum c[a][b][k] x^a y^b mu^(2k)`` of ``x = V / reference_speed - 1``,
    ``y = L / reference_length - 1`` and ``mu = L omega / V``
    (:func:`~towcable.kernels.spherical_pendulum.link`)."""

    reference_speed: float  # [m/s]
    reference_length: float  # [m]
    #: ``[row][a][b][k]``, rows p1, p1_gain [s], p2, s
    coefficients: tuple[tuple[tuple[tuple[float, ...], ...], ...], ...]

    def array(self) -> FloatArray:
        """The coefficients as an array for the kernel."""
        return np.array(self.coefficients, dtype=float)

    @classmethod
    def from_array(cls, reference_speed: float, reference_length: float,
                   coefficients: FloatArray) -> TurnSchedule:
        """A schedule from its references and coefficient array."""
        return cls(float(reference_speed), float(reference_length),
                   tuple(tuple(tuple(tuple(float(c) for c in k) for k in b) for b in a)
                         for a in np.asarray(coefficients, dtype=float)))


@dataclass(frozen=True)
class PendulumParameters:
    """The simple model's adjustments: eq. 9 (``p1``, ``p1_gain``), eq. 10 (``p2``), the
    turn-drag fraction ``s`` and the swing-drag fraction ``s_v``; a turn calibration's
    ``schedule`` replaces the first four."""

    p1: float = 0.0
    p1_gain: float = 0.0
    p2: float = 0.0
    turn_drag_fraction: float = 1.0
    swing_drag_fraction: float = 1.0
    schedule: TurnSchedule | None = None

    def schedule_array(self) -> FloatArray:
        """The schedule as the kernel reads it, ``(4, na, nb, nc)`` (``na = 0``: none)."""
        if self.schedule is None:
            return np.zeros((4, 0, 1, 1))
        return self.schedule.array()

    def reference_array(self) -> FloatArray:
        """``(V_ref, L_ref)`` of the schedule (ones without one)."""
        if self.schedule is None:
            return np.ones(2)
        return np.array([self.schedule.reference_speed, self.schedule.reference_length])


def kernel_constants(case: Case, parameters: PendulumParameters) -> tuple[Any, ...]:
    """``m_p, mu, D, g, p1, p1_gain, p2, s, s_v, schedule, reference`` for the pendulum
    kernel (:func:`~towcable.kernels.spherical_pendulum.tip_accelerations`) [SI]."""
    drag = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient
    p = parameters
    return (case.payload.mass, case.lumped_mass_per_length, drag, case.environment.gravity,
            p.p1, p.p1_gain, p.p2, p.turn_drag_fraction, p.swing_drag_fraction,
            p.schedule_array(), p.reference_array())


@dataclass(frozen=True)
class SphericalPendulumSystem(HeldInputs, SystemBase):
    """The 3-D simple model of one case (see the module docstring)."""

    check_status: ClassVar[str] = "OUT_OF_DOMAIN"  # its singular angles
    case: Case
    parameters: PendulumParameters = PendulumParameters()
    name: str = "single"
    default_method: str = "DOP853"
    profile: SpatialProfile = field(init=False, repr=False, compare=False)
    gust_field: GustField | None = field(init=False, repr=False, compare=False)
    _constants: tuple[Any, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "profile", flight_profile(self.case))
        field_ = case_field(self.case, self.profile)
        object.__setattr__(self, "gust_field", field_)
        kernel = field_.kernel() if field_ is not None else still_air()
        object.__setattr__(self, "_constants",
                           (*kernel_constants(self.case, self.parameters), kernel))

    def kernel_constants(self) -> tuple[Any, ...]:
        """The trailing arguments of :func:`~towcable.kernels.spherical_pendulum.pendulum_rhs`
        (the constants, then the gust field), built once."""
        return self._constants

    def initial_state(self) -> FloatArray:
        """The pendulum's steady orbit or straight tow at the start."""
        theta, phi = steady_angles(self, 0.0)
        return np.array([theta, 0.0, phi, 0.0])

    def max_step(self) -> float:
        """No step limit: the pendulum is not stiff."""
        return math.inf

    def link(self, airspeed: Any, u1: Any, deployed: Any, reel_rate: Any, omega: Any,
             omega_rate: Any) -> tuple[Any, Any, Any, Any, Any]:
        """``(p1, p1_gain, s, l, ldot)`` at the inputs (floats or arrays;
        :func:`~towcable.kernels.spherical_pendulum.link`)."""
        _, _, _, _, p1, p1_gain, p2, s, _, schedule, reference = self._constants[:11]
        return sp.link(schedule, reference, p1, p1_gain, p2, s, airspeed, u1, deployed,
                       reel_rate, omega, omega_rate)

    def link_at(self, t: Any) -> tuple[Any, Any, Any, Any, Any]:
        """:meth:`link` at time(s) ``t`` [s] of the profile (one piece)."""
        t_arr = np.asarray(t, dtype=float)
        coef, lefts = self.profile.pieces(float(t_arr.min()), float(t_arr.max()))

        def ev(row: int, nu: int = 0) -> Any:
            return np.polyval(np.polyder(coef[row], nu) if nu else coef[row], t - lefts[row])

        return self.link(ev(0), ev(1), ev(2), ev(3), ev(4), ev(4, 1))

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` of the pendulum at ``t``."""
        coef, lefts = self.profile.pieces(t, t)
        return sp.pendulum_rhs(t, np.asarray(y, dtype=float), coef, lefts,
                               *self.kernel_constants())

    def chunk_rhs(self, t0: float, t1: float) -> Callable[[float, FloatArray], FloatArray]:
        """The right-hand side with the inputs of the segment ``[t0, t1]``."""
        coef, lefts = self.profile.pieces(t0, t1)
        constants = self.kernel_constants()

        def fun(t: float, y: FloatArray) -> FloatArray:
            return sp.pendulum_rhs(t, y, coef, lefts, *constants)

        return fun

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """Tip position, rates and accelerations, angles, lengths and inputs at ``t``."""
        coef, lefts = self.profile.pieces(float(t[0]), float(t[-1]))

        def ev(row: int, nu: int = 0) -> FloatArray:
            c = np.polyder(coef[row], nu) if nu else coef[row]
            return np.polyval(c, t - lefts[row])

        _, _, _, length, length_rate = self.link_at(t)
        theta, thd, phi, phd = y
        st, ct, s_, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
        fwd, left, up = -st * cp * length, s_ * length, -ct * cp * length
        v_fwd = -st * cp * length_rate + length * (-ct * cp * thd + st * s_ * phd)
        v_left = s_ * length_rate + length * cp * phd
        v_up = -ct * cp * length_rate + length * (st * cp * thd + ct * s_ * phd)
        heading = ev(5)
        air_east, air_north = self.profile.air_track(t)
        drift_e, drift_n = self.profile.drift(t)
        east, north = air_east + drift_e, air_north + drift_n
        cos, sin = np.cos(heading), np.sin(heading)
        return {
            **gust_outputs(self.gust_field, air_east, air_north, heading, fwd, left, up),
            "tip_behind": -fwd, "tip_below": -up, "tip_lateral": -left,
            "tip_behind_rate": -v_fwd, "tip_below_rate": -v_up, "tip_lateral_rate": -v_left,
            "theta": theta, "phi": phi, "chord_length": length,
            "speed": ev(0), "aircraft_acceleration": ev(1), "cable_length": ev(2),
            "reel_acceleration": ev(3, 1), "turn_rate": ev(4), "heading": heading,
            "aircraft_east": east, "aircraft_north": north,
            "payload_east": east + cos * fwd - sin * left,
            "payload_north": north + sin * fwd + cos * left,
            "payload_up": up,
        }

    def next_rebuild(self, t: float) -> float:
        """The next jump of the turn rate (see :meth:`rebuild`)."""
        times, _ = self.profile.turn_rate_jumps()
        later = times[times > t + 1e-9]
        return float(later[0]) if later.size else math.inf

    def rebuild(self, t: float, y: FloatArray) -> tuple[SphericalPendulumSystem, FloatArray]:
        """At a jump ``delta omega`` of the turn rate the tip's velocity relative to the
        heading frame jumps by ``-(delta omega) e_z x p``; its angle rates follow."""
        times, jumps = self.profile.turn_rate_jumps()
        hit = np.flatnonzero(np.abs(times - t) <= 1e-9 * max(1.0, t))
        if not hit.size:
            return self, y
        return self, self.turn_jump(y, float(jumps[hit[0]]), t)

    def turn_jump(self, y: FloatArray, jump: float, t: float | None = None) -> FloatArray:
        """The state after the turn rate jumps by ``jump`` [rad/s] at ``t`` (default: the
        profile's end, where a closed loop's hold ends)."""
        at = self.profile.duration if t is None else t
        theta, phi = float(y[0]), float(y[2])
        length = float(self.link_at(at)[3])
        ux, uy, _ = sp.direction(theta, phi)
        dvx, dvy = jump * length * uy, -jump * length * ux
        st, ct, s_, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
        out = np.array(y, dtype=float)
        out[1] += (-ct * cp * dvx) / (length * cp * cp)
        out[3] += (st * s_ * dvx + cp * dvy) / length
        return out

    def driven(self, profile: SpatialProfile) -> SphericalPendulumSystem:
        """The same pendulum with its inputs from ``profile`` (a closed loop's hold)."""
        twin = object.__new__(type(self))
        twin.__dict__.update(self.__dict__)
        object.__setattr__(twin, "profile", profile)
        return twin

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """A link swung out to the horizontal (singular angles), or ``""``."""
        phi = outputs["phi"]
        if np.any(np.abs(phi) > 0.49 * math.pi):
            return ("the link swung out to the horizontal (|phi| near 90 deg), where its "
                    "angles are singular")
        return ""


def steady_angles(system: SphericalPendulumSystem, t: float) -> tuple[float, float]:
    """``(theta, phi)`` at rest in the frame turning with the inputs at ``t`` [rad].

    A 2-D root: from eq. 7's angle at the straight tow, continued in ten steps of turn
    rate to the one at ``t`` (one steady state is continued from the straight tow, as for
    the cable's branch 0).
    """
    from scipy.optimize import fsolve

    coef, lefts = system.profile.pieces(t, t)
    constants: tuple[Any, ...] = (*system.kernel_constants()[:-1], still_air())  # mean flow
    omega = float(np.polyval(coef[4], t - lefts[4]))
    guess = np.array([0.0, 0.0])
    q = np.zeros(4)
    for k in range(11):
        # steady inputs: the values at t, held (no accelerations, no reel, no gusts)
        scaled = np.zeros_like(coef)
        for row in (0, 2, 8):
            scaled[row, -1] = np.polyval(coef[row], t - lefts[row])
        scaled[4, -1] = omega * k / 10.0

        def residual(a: FloatArray, c: FloatArray = scaled) -> FloatArray:
            q[0], q[2] = a[0], a[1]
            f = sp.pendulum_rhs(t, q, c, lefts, *constants)
            return np.array([f[1], f[3]])

        root, _info, _ok, _ = fsolve(residual, guess, full_output=True, xtol=1e-13)
        # judged by the residual: xtol = 1e-13 may be below what fsolve can certify
        size = float(np.max(np.abs(residual(root)))) if np.all(np.isfinite(root)) else math.inf
        if not size < 1e-10 * float(constants[3]) / float(scaled[2, -1]):
            raise OperatingPointError(
                f"no steady state of the simple model at turn rate {omega:.4g} rad/s "
                f"(continuation stalled at {omega * k / 10:.4g} rad/s)")
        guess = root
    if abs(guess[1]) >= 0.49 * math.pi:
        raise OperatingPointError("the simple model's steady state has the link horizontal")
    return float(guess[0]), float(guess[1])


def pendulum_orbit(system: SphericalPendulumSystem, speed: float | None = None
                   ) -> OrbitEquilibrium:
    """The pendulum's steady orbit on the case's circle (off a circle, the straight tow:
    an infinite radius), in the cable's terms
    (:class:`~towcable.statics.orbit.OrbitEquilibrium`, one element)."""
    from towcable.statics.orbit import OrbitEquilibrium

    case = system.case
    if speed is not None and speed != case.tow.speed:
        system = SphericalPendulumSystem(case.updated({"tow": {"speed": speed}}),
                                         system.parameters, name=system.name)
        case = system.case
    theta, phi = steady_angles(system, 0.0)
    v = case.tow.speed
    radius = float(case.tow.turn_radius) if case.tow.circling else math.inf  # type: ignore[arg-type]
    omega = v / radius
    thdd, phdd, tension, length = steady_balance(case, system.parameters, theta, phi, v,
                                                 omega)
    ux, uy, uz = sp.direction(theta, phi)
    mass = case.payload.mass + case.lumped_mass_per_length * length
    positions = np.array([[0.0, 0.0, 0.0], [length * ux, length * uy, length * uz]])
    return OrbitEquilibrium(v, radius, positions, np.array([tension]), np.array([length]),
                            mass * length * max(abs(thdd), abs(phdd)), 0, (), system.name)


def steady_balance(case: Case, parameters: PendulumParameters, theta: float, phi: float,
                   speed: float, omega: float) -> tuple[float, float, float, float]:
    """At rest in a frame turning steadily at ``omega``: ``(thetaddot, phiddot, tension,
    l)`` [rad/s^2, rad/s^2, N, m] of the pendulum held at ``(theta, phi)`` at the case's
    deployed length (the steady state makes the first two zero)."""
    q = np.array([theta, 0.0, phi, 0.0])
    constants = kernel_constants(case, parameters)
    thdd, phdd, ax, ay, az, length = sp.tip_accelerations(
        q, speed, 0.0, case.cable.length, 0.0, omega, 0.0, 0.0, 0.0,
        initial_wind_up(case.environment.wind), *constants)
    ux, uy, uz = sp.direction(theta, phi)
    mass = case.payload.mass + case.lumped_mass_per_length * length
    return thdd, phdd, mass * (ux * ax + uy * ay + uz * az), length
