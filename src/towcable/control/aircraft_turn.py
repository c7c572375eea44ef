"""The tow aircraft flown as a plant in a turn (``towcable simulate`` with ``[aircraft]``
on a circle or a scheduled turn, docs/aircraft.md).

The turning-frame models of :mod:`towcable.control.turning` (the 3-D cable, the
spherical pendulums) with the aircraft a point mass in level flight
(:mod:`towcable.kernels.aircraft`) at their top.  The cable pulls it with ``F`` (heading
frame: forward, left, up; the top element's tension and the half of its drag the
aircraft holds for ``multi``, the link's tension for a pendulum, and the weight of the
cable mass ``m_r`` that rides with the aircraft).  Its lift, banked by ``phi``, holds its
weight and the pull down; its horizontal part turns it:

``L cos(phi) = m g - F_z``,  ``(m + m_r) V omega = L sin(phi) + F_y``,
``(m + m_r) dV/dt = T - D(V, L) + F_x``,  ``dT/dt = (T_c - T) / tau``,
``dphi/dt = (phi_c - phi) / tau_phi``.

The turn rate is the lateral balance's at the bank (:meth:`AircraftTurn.balance`), the
induced drag follows the whole lift, and the turn's rate of change turns the model's
frame (:meth:`AircraftTurn.rates`).  The thrust command is the plane's
(:mod:`towcable.control.autopilot`), the bank's the circle or heading hold's
(:meth:`AircraftTurn.commands`); held commands fly through :meth:`AircraftTurn.rates`.
A run whose turn needs more bank than ``aircraft.bank_limit`` fails at that moment, as
does a wing that stalls.  A scheduled turn starts from the straight tow.  Still air;
integrated by scipy (LSODA).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError
from towcable.case.maneuver import as_ppoly
from towcable.case.path import SpatialProfile, flight_profile
from towcable.case.piecewise import Piecewise
from towcable.case.profile import InputProfile
from towcable.case.wind import WindTable
from towcable.control import autopilot
from towcable.control.aircraft_tow import stall_problem
from towcable.control.turning import OrbitPieces, orbit_pieces
from towcable.kernels import multi_link_3d as ml3
from towcable.kernels.aircraft import level_flight, polar_drag, pulled_acceleration, pulls
from towcable.matching.pull import TurnPullCorrection, turn_pull_correction
from towcable.statics.orbit import OrbitEquilibrium
from towcable.systems import SystemBase

FloatArray = NDArray[np.float64]
#: The plant's outputs at each sample (SI; the bank in radians, positive left).
TURN_OUTPUTS = ("tip_behind", "tip_below", "tip_lateral", "cable_length", "chord_length",
                "theta", "speed", "aircraft_acceleration", "reel_acceleration", "thrust",
                "thrust_command", "aircraft_drag", "cable_pull_behind", "cable_pull_down",
                "cable_pull_outward", "bank", "bank_command", "top_tension", "reel_rate",
                "turn_rate", "heading", "aircraft_east", "aircraft_north")
#: The states after the model's: thrust [N], the speed hold's integral [m], bank [rad],
#: heading [rad], the aircraft's east and north [m]; their indices from the end.
EXTRA_STATES = 6
THRUST, INTEGRAL, BANK, HEADING, EAST, NORTH = range(-EXTRA_STATES, 0)
#: The turn rate's balance: at most this many secant steps.
BALANCE_ITERATIONS = 20
#: The time step [s] of the turn rate's difference along the state's rate.
SLOPE_STEP = 1e-4


@dataclass(frozen=True)
class Forces:
    """The aircraft's balance at one state [SI]."""

    acceleration: float  # dV/dt [m/s^2]
    drag: float  # [N]
    behind: float  # the cable's pull behind [N]
    down: float  # [N]
    outward: float  # away from the turn's centre, the riding mass's inertia in it [N]
    bank: float  # [rad], positive into a left turn
    turn_rate: float  # [rad/s], positive left
    force: FloatArray  # the cable's force on the aircraft (forward, left, up) [N]


@dataclass(frozen=True)
class AircraftTurn(SystemBase):
    """A 3-D model on the case's circle or scheduled turn with the case's aircraft in the
    loop (module docstring); ``parameters``: a turn calibration's pendulum."""

    check_status: ClassVar[str] = "OUT_OF_DOMAIN"  # a stalled wing, a bank past its limit

    case: Case
    model: str
    parameters: Any = None
    name: str = "multi"
    default_method: str = "LSODA"
    profile: InputProfile = field(init=False, repr=False, compare=False)
    path: SpatialProfile = field(init=False, repr=False, compare=False)  # the references
    pieces: OrbitPieces = field(init=False, repr=False, compare=False)
    orbit: OrbitEquilibrium = field(init=False, repr=False, compare=False)
    pendulum: Any = field(init=False, repr=False, compare=False)
    thrust_schedule: Piecewise = field(init=False, repr=False, compare=False)
    trim: float = field(init=False)  # the trimmed thrust on the orbit [N]
    trim_bank: float = field(init=False)  # its bank [rad], positive left
    #: a pendulum's matched pull in the turn (:mod:`towcable.matching.pull`); None: multi
    correction: TurnPullCorrection | None = field(init=False, repr=False, compare=False)
    #: the kernels' cable constants, and where the speed, deployed length and reel speed
    #: are in the state (set once: the right-hand side reads them at every call)
    constants: CableConstants = field(init=False, repr=False, compare=False)
    speed_index: int = field(init=False, repr=False, compare=False)
    length_index: int = field(init=False, repr=False, compare=False)
    reel_index: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = self.case
        if c.aircraft is None:
            raise InputError("the aircraft plant needs an [aircraft] section")
        if ((c.tow.circling and c.maneuver.turns) or not c.environment.steady_horizontal_wind
                or c.environment.turbulence is not None):
            raise InputError("[aircraft] is flown straight, on a circle or on a scheduled "
                             "turn (not both), in still air or a steady horizontal wind: a "
                             "wind table, a vertical wind and [environment.turbulence] fly "
                             "the aircraft's motion as given (remove [aircraft])")
        autopilot.check_thrust_schedule(c)
        object.__setattr__(self, "profile", c.profile())
        object.__setattr__(self, "path", flight_profile(c))
        if self.model == "multi" and self.profile.minimum("length")[0] < c.cable.length:
            raise InputError("maneuver.reel_acceleration reels in: the aircraft plant in a "
                             "turn does not re-mesh the reeled cable yet (reel out only)")
        object.__setattr__(self, "thrust_schedule",
                           as_ppoly(c.maneuver.thrust, c.maneuver.duration))
        pieces, orbit, pendulum = orbit_pieces(c, self.model, parameters=self.parameters)
        correction = None if pendulum is None else turn_pull_correction(c, pendulum)
        states = pieces.states
        for name, value in (("pieces", pieces), ("orbit", orbit), ("pendulum", pendulum),
                            ("correction", correction),
                            ("constants", CableConstants.from_params(c)),
                            ("speed_index", states.index("speed")),
                            ("length_index", states.index("cable_length")),
                            ("reel_index", states.index("reel_rate"))):
            object.__setattr__(self, name, value)
        # the trim: the level flight at the orbit's pull, as the statics' trim
        omega = orbit.turn_rate
        pull = pulls(self.cable_force(pieces.x0, 0.0, 0.0, omega),
                     self.riding_mass(pieces.x0, omega), orbit.speed, omega)
        env, a = c.environment, c.aircraft
        thrust, _, _, _, bank = level_flight(
            a.mass, env.gravity, env.air_density, a.wing_area, a.zero_lift_drag_coefficient,
            a.induced_drag_factor, orbit.speed, *pull, omega)
        object.__setattr__(self, "trim", thrust)
        object.__setattr__(self, "trim_bank", bank)

    def driven(self, profile: InputProfile) -> AircraftTurn:
        """A closed loop cannot drive it: the aircraft flies its own autopilot."""
        raise InputError("the aircraft plant flies its own thrust and bank")

    def riding_mass(self, x: FloatArray, omega: float,
                    tip: FloatArray | None = None) -> float:
        """The cable mass that rides with the aircraft [kg] at the state and turn rate:
        the top element's upper half (``multi``) or the cable a link does not carry
        (``tip``: the link's tip, heading frame, if at hand)."""
        c = self.case
        if self.pendulum is None:
            return 0.5 * c.cable.mass_per_length * self._unstrained(x)[0]
        if tip is None:
            tip = self.tip(x, omega)
        return c.cable.mass - c.lumped_mass_per_length * float(np.linalg.norm(tip))

    def tip(self, x: FloatArray, omega: float) -> FloatArray:
        """A pendulum's tip from the aircraft, heading frame (forward, left, up) [m]."""
        return self.positions(x, omega)[[0, 3, 1]] * -1.0

    def _unstrained(self, x: FloatArray) -> FloatArray:
        below = np.asarray(self.orbit.unstrained[1:], dtype=float)
        return np.concatenate([[x[self.length_index] - below.sum()], below])

    def positions(self, x: FloatArray, omega: float) -> FloatArray:
        """``(tip_behind, tip_below, cable_length, tip_lateral)`` at ``x`` and ``omega``."""
        if self.pendulum is None:
            return np.asarray(self.pieces.positions(x))
        return np.asarray(self.pieces.positions(x, omega - self.orbit.turn_rate))

    def cable_force(self, x: FloatArray, acceleration: float, reel: float, omega: float,
                    tip: FloatArray | None = None) -> FloatArray:
        """The cable's force on the aircraft, heading frame (forward, left, up) [N], the
        riding mass's weight in it (module docstring), at ``dV/dt = acceleration`` and
        the turn rate ``omega`` (a link's tension does not read the turn's rate of
        change: its Euler force is normal to the link); ``tip``: a pendulum's
        (:meth:`tip`), if at hand."""
        c = self.case
        speed = float(x[self.speed_index])
        g = c.environment.gravity
        if self.pendulum is None:
            k = self.constants
            n = c.cable.elements
            behind, right, down = ml3.aircraft_pull_3d(
                x[:6 * n], self._unstrained(x), float(x[6 * n + 2]), speed, omega,
                k.mass_per_length, k.axial_stiffness, k.damping, k.air_density, k.diameter,
                k.cn, k.ct, g, k.evaluation, k.magnitude)
            return np.array([-behind, -right, -down])
        if tip is None:
            tip = self.tip(x, omega)
        v = np.array([acceleration, reel, omega - self.orbit.turn_rate, 0.0])
        tension = float(self.pieces.tension(x, v, None))
        force = tension * tip / float(np.linalg.norm(tip))
        force[2] -= self.riding_mass(x, omega, tip) * g
        if self.correction is not None:  # behind, down, outward: into the frame's axes
            b, d, o = self.correction(speed, float(x[self.length_index]))
            force -= np.array([b, np.sign(self.orbit.turn_rate) * o, d])
        return force

    def balance(self, y: FloatArray, reel: float, guess: float | None = None) -> Forces:
        """The aircraft's :class:`Forces` at the plant's state ``y``: ``dV/dt`` and the
        turn rate from the momentum balance along the track and across it at the state's
        bank and thrust (module docstring).  The pull reads the turn rate weakly, so the
        turn rate is the fixed point of the lateral balance, found by the secant method
        from ``guess`` (default: the orbit's, scaled by the speed) to round-off."""
        a = self.case.aircraft
        assert a is not None
        env = self.case.environment
        x = y[:-EXTRA_STATES]
        thrust, slope = float(y[THRUST]), math.tan(float(y[BANK]))
        speed = float(x[self.speed_index])
        weight = a.mass * env.gravity

        def turned(omega: float) -> tuple[float, float, FloatArray, float]:
            tip = None if self.pendulum is None else self.tip(x, omega)
            mass = a.mass + self.riding_mass(x, omega, tip)
            f0 = self.cable_force(x, 0.0, reel, omega, tip)
            rate = (np.zeros(3) if self.pendulum is None
                    else self.cable_force(x, 1.0, reel, omega, tip) - f0)
            u1 = float(pulled_acceleration(
                mass, weight, env.air_density, a.wing_area, a.zero_lift_drag_coefficient,
                a.induced_drag_factor, speed, thrust, -f0[2], -rate[2], -f0[0], -rate[0],
                (weight - f0[2]) * slope, -rate[2] * slope))
            f = f0 + u1 * rate
            return ((weight - f[2]) * slope + f[1]) / (mass * speed), u1, f, mass

        w0 = guess if guess is not None else self.orbit.turn_rate * speed / self.orbit.speed
        image, u1, f, mass = turned(w0)
        g0, w1 = image - w0, image  # G(w) = T(w) - w, its root the turn rate
        for _ in range(BALANCE_ITERATIONS):
            image, u1, f, mass = turned(w1)
            g1 = image - w1
            if abs(g1) <= 1e-12 * max(abs(image), 1e-4):
                break
            w0, w1, g0 = w1, (w1 - g1 * (w1 - w0) / (g1 - g0) if g1 != g0 else image), g1
        omega = image
        vertical = weight - f[2]
        drag = float(polar_drag(env.air_density, a.wing_area, a.zero_lift_drag_coefficient,
                                a.induced_drag_factor, speed, math.hypot(vertical,
                                                                         vertical * slope)))
        behind, down, outward = pulls(f, mass - a.mass, speed, omega)
        return Forces(u1, drag, behind, down, outward, float(y[BANK]), omega, f)

    def initial_state(self) -> FloatArray:
        """The steady orbit, trimmed, heading east from the origin."""
        return np.concatenate([self.pieces.x0, [self.trim, 0.0, self.trim_bank, 0.0, 0.0,
                                                0.0]])

    def max_step(self) -> float:
        """No limit: the commands are smooth between breakpoints, where runs are cut."""
        return math.inf

    def breakpoints(self) -> FloatArray:
        """The inputs' and the path's breakpoints and the thrust schedule's edges [s]."""
        return np.union1d(np.asarray(self.path.breakpoints(), dtype=float),
                          self.thrust_schedule.x)

    def commands(self, t: float, y: FloatArray, forces: Forces
                 ) -> tuple[float, float, float]:
        """``(unclipped thrust, thrust, bank)`` commands [N, N, rad] at ``t``: the speed
        hold (or schedule), and the bank that flies the circle hold's or the heading
        hold's turn rate against the present pull (:mod:`towcable.control.autopilot`)."""
        a = self.case.aircraft
        assert a is not None
        x = y[:-EXTRA_STATES]
        speed, heading = float(x[self.speed_index]), float(y[HEADING])
        mass = a.mass + self.riding_mass(x, forces.turn_rate)
        raw, thrust = autopilot.thrust_command(self.case, self.profile, self.thrust_schedule,
                                               self.trim, mass, t, speed, float(y[INTEGRAL]))
        if self.case.tow.circling:
            assert self.case.tow.turn_radius is not None
            turn = autopilot.circle_turn_rate(float(self.case.tow.turn_radius), speed,
                                              heading, float(y[EAST]), float(y[NORTH]))
        else:
            turn = autopilot.heading_turn_rate(float(self.path.turn_rate(t)),
                                               float(self.path.heading(t)), heading)
        weight = a.mass * self.case.environment.gravity
        return raw, thrust, autopilot.bank_for(turn, mass, speed, weight, forces.force)

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` under the autopilot's commands (:meth:`commands`)."""
        a = self.case.aircraft
        assert a is not None
        reel = float(self.profile.reel_acceleration(t))
        forces = self.balance(y, reel)
        raw, thrust, bank = self.commands(t, y, forces)
        held = a.autopilot == "none" or raw != thrust
        speed = float(y[self.speed_index])
        integral = 0.0 if held else float(self.profile.speed(t)) - speed
        return self.rates(y, thrust, reel, bank, integral, forces)

    def rates(self, y: FloatArray, thrust_command: float, reel_acceleration: float,
              bank_command: float, integral_rate: float = 0.0,
              forces: Forces | None = None) -> FloatArray:
        """``dy/dt`` under held commands [N, m/s^2, rad] (the bank's clipped to
        ``aircraft.bank_limit``).  The turn's rate of change turns the model's frame (its
        Euler term), and it is the rate of the turn rate the balance gives: ``domega/dt =
        grad(omega) . dy/dt``, with ``dy/dt`` affine in it (the Euler term), solved exactly
        (its slope by a difference along ``dy/dt``).  A link's pull is affine in ``dV/dt``
        (the payload's radial equation), so ``dV/dt`` is the closed form of
        :func:`~towcable.kernels.aircraft.pulled_acceleration` with the sideways force."""
        a = self.case.aircraft
        assert a is not None
        f = forces if forces is not None else self.balance(y, reel_acceleration)
        x, limit = y[:-EXTRA_STATES], math.radians(a.bank_limit)  # the bank is clipped
        speed, heading = float(x[self.speed_index]), float(y[HEADING])
        still = self.model_rates(x, f.acceleration, reel_acceleration, f.turn_rate, 0.0)
        euler = self.model_rates(x, f.acceleration, reel_acceleration, f.turn_rate,
                                 1.0) - still
        extra = [(thrust_command - float(y[THRUST])) / a.thrust_time_constant,
                 integral_rate, (float(np.clip(bank_command, -limit, limit)) - float(y[BANK]))
                 / a.roll_time_constant,
                 f.turn_rate, speed * math.cos(heading), speed * math.sin(heading)]
        base = np.concatenate([still, extra])
        shift = np.concatenate([euler, np.zeros(EXTRA_STATES)])
        along = self._turn_slope(y, base, reel_acceleration, f.turn_rate)
        across = self._turn_slope(y, shift, reel_acceleration, f.turn_rate)
        turn_acceleration = along / (1.0 - across)
        return base + turn_acceleration * shift

    def _turn_slope(self, y: FloatArray, direction: FloatArray, reel: float,
                    at: float | None = None) -> float:
        """The turn rate's derivative along ``direction``, from ``at`` (the turn rate at
        ``y``), by a forward difference over :data:`SLOPE_STEP` seconds of it (its error,
        half the step times the turn rate's second derivative, is below 1e-4 of it)."""
        base = self.balance(y, reel).turn_rate if at is None else at
        return (self.balance(y + SLOPE_STEP * direction, reel, base).turn_rate
                - base) / SLOPE_STEP

    def model_rates(self, x: FloatArray, u1: float, reel: float, omega: float,
                    turn_acceleration: float) -> FloatArray:
        """The model's own ``dx/dt`` at the aircraft's ``dV/dt = u1``, the reel, the turn
        rate ``omega`` and its rate [rad/s^2]."""
        if self.pendulum is not None:
            v = np.array([u1, reel, omega - self.orbit.turn_rate, turn_acceleration])
            return np.asarray(self.pieces.field(x, v), dtype=float)
        n = self.case.cable.elements
        speed, reel_rate = float(x[6 * n]), float(x[6 * n + 2])
        nodes = ml3.rhs_3d(x[:6 * n], self._unstrained(x), reel_rate, speed, u1, omega,
                           turn_acceleration, 0.0, 0.0, 0.0, *self.constants.kernel_args())
        return np.concatenate([nodes, [u1, reel_rate, reel]])

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """:data:`TURN_OUTPUTS` at every sample."""
        rows = [self.sample(float(t[k]), y[:, k]) for k in range(t.size)]
        return {name: np.array([r[name] for r in rows], dtype=float) for name in TURN_OUTPUTS}

    def sample(self, t: float, y: FloatArray) -> dict[str, float]:
        """One sample of :data:`TURN_OUTPUTS` at ``y``."""
        wind = self.case.environment.wind  # steady (checked): the air mass's drift
        drift = (0.0, 0.0) if isinstance(wind, WindTable) else wind[:2]
        x = y[:-EXTRA_STATES]
        speed = float(x[self.speed_index])
        reel = float(self.profile.reel_acceleration(t))
        f = self.balance(y, reel)
        _, thrust_command, bank_command = self.commands(t, y, f)
        behind, below, length, lateral = (float(v) for v in self.positions(x, f.turn_rate))
        v = np.array([f.acceleration, reel, f.turn_rate - self.orbit.turn_rate, 0.0])
        tension = float(self.pieces.tension(x, v, None))
        values = (behind, below, lateral, length, math.sqrt(behind**2 + below**2 + lateral**2),
                  math.atan2(behind, below), speed, f.acceleration, reel, float(y[THRUST]),
                  thrust_command, f.drag, f.behind, f.down, f.outward, f.bank, bank_command,
                  tension, float(x[self.reel_index]), f.turn_rate,
                  float(y[HEADING]), float(y[EAST]) + drift[0] * t,
                  float(y[NORTH]) + drift[1] * t)
        return dict(zip(TURN_OUTPUTS, values, strict=True))

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """The wing stalled (on the whole lift) or the circle needed more bank than
        ``aircraft.bank_limit``, or ``""``."""
        a = self.case.aircraft
        assert a is not None
        vertical = a.mass * self.case.environment.gravity + outputs["cable_pull_down"]
        stall = stall_problem(self.case, t, outputs["speed"], vertical / np.cos(outputs["bank"]))
        if stall:
            return stall
        banked = np.degrees(np.abs(outputs["bank_command"])) > a.bank_limit
        if np.any(banked):
            k = int(np.argmax(banked))
            needed = math.degrees(abs(outputs["bank_command"][k]))
            return (f"the turn needs a bank of {needed:.2f} deg at t = {t[k]:.4g} s, beyond "
                    f"aircraft.bank_limit = {a.bank_limit:g} deg: the aircraft cannot fly it")
        return ""

