"""The tow aircraft flown as a plant on a circle (``towcable simulate`` with ``[aircraft]``
and ``tow.path = "circle"``, docs/aircraft.md).

The turning-frame models of :mod:`towcable.control.turning` (the 3-D cable, the
spherical pendulums) with the aircraft a point mass in level flight
(:mod:`towcable.kernels.aircraft`) at their top.  The cable pulls it with ``F`` (heading
frame: forward, left, up; the top element's tension and the half of its drag the
aircraft holds for ``multi``, the link's tension for a pendulum, and the weight of the
cable mass ``m_r`` that rides with the aircraft).  Its lift, banked by ``phi``, holds its
weight and the pull down, and turns it:

``L cos(phi) = m g - F_z``,  ``L sin(phi) = (m + m_r) V omega - F_y``,
``(m + m_r) dV/dt = T - D(V, L) + F_x``,  ``dT/dt = (T_c - T) / tau``.

The bank is the autopilot's: it flies the circle's turn rate ``omega = V / R`` at every
speed (the lateral balance gives the bank that does), so the radius is held and
``domega/dt = (dV/dt) / R``.  The bank it needs is an output; a run that needs more than
``aircraft.bank_limit`` fails at that moment, as does a wing that stalls.  The thrust
command is the plane's (:func:`~towcable.control.aircraft_tow.thrust_command`: the speed
hold on the maneuver's speed schedule, or the trim plus ``[maneuver] thrust``).  The
induced drag follows the whole lift, so the cable's pull outward costs thrust.  A link's
pull is affine in ``dV/dt`` (the payload's radial equation), so ``dV/dt`` is the closed
form of :func:`~towcable.kernels.aircraft.pulled_acceleration` with the sideways force.
Still air; integrated by scipy (LSODA) on the compiled 3-D cable kernel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError
from towcable.case.maneuver import as_ppoly
from towcable.case.piecewise import Piecewise
from towcable.case.profile import InputProfile
from towcable.control.aircraft_tow import stall_problem, thrust_command
from towcable.control.turning import OrbitPieces, orbit_pieces
from towcable.kernels import multi_link_3d as ml3
from towcable.kernels.aircraft import polar_drag, pulled_acceleration
from towcable.statics.orbit import OrbitEquilibrium
from towcable.systems import SystemBase

FloatArray = NDArray[np.float64]
#: The plant's outputs at each sample (SI; the bank in radians, positive left).
TURN_OUTPUTS = ("tip_behind", "tip_below", "tip_lateral", "cable_length", "chord_length",
                "theta", "speed", "aircraft_acceleration", "reel_acceleration", "thrust",
                "thrust_command", "aircraft_drag", "cable_pull_behind", "cable_pull_down",
                "cable_pull_outward", "bank", "top_tension", "reel_rate", "turn_rate",
                "heading", "aircraft_east", "aircraft_north")
#: The states after the model's: thrust [N], the speed hold's integral [m], heading
#: [rad], the aircraft's east and north [m].
EXTRA_STATES = 5


@dataclass(frozen=True)
class Forces:
    """The aircraft's balance at one state [SI]."""

    acceleration: float  # dV/dt [m/s^2]
    drag: float  # [N]
    behind: float  # the cable's pull behind [N]
    down: float  # [N]
    outward: float  # away from the turn's centre, the riding mass's inertia in it [N]
    lift: float  # [N]
    bank: float  # [rad], positive into a left turn


@dataclass(frozen=True)
class AircraftTurn(SystemBase):
    """A 3-D model on the case's circle with the case's aircraft in the loop (module
    docstring); ``parameters``: a turn calibration's pendulum (``calibrated``)."""

    case: Case
    model: str
    parameters: Any = None
    name: str = "multi"
    default_method: str = "LSODA"
    profile: InputProfile = field(init=False, repr=False, compare=False)
    pieces: OrbitPieces = field(init=False, repr=False, compare=False)
    orbit: OrbitEquilibrium = field(init=False, repr=False, compare=False)
    pendulum: Any = field(init=False, repr=False, compare=False)
    thrust_schedule: Piecewise = field(init=False, repr=False, compare=False)
    trim: float = field(init=False)  # the trimmed thrust on the orbit [N]

    def __post_init__(self) -> None:
        c = self.case
        if c.aircraft is None:
            raise InputError("the aircraft plant needs an [aircraft] section")
        if (not c.tow.circling or c.maneuver.turns or c.environment.has_wind
                or c.environment.turbulence is not None):
            raise InputError("[aircraft] is flown on straight tows and circles in still air:"
                             " wind, [environment.turbulence] and maneuver.turn_rate fly the "
                             "aircraft's motion as given (remove [aircraft])")
        if c.aircraft.autopilot == "speed" and c.maneuver.thrust.segments:
            raise InputError("maneuver.thrust: with aircraft.autopilot = \"speed\" the "
                             "speed hold sets the thrust; set autopilot = \"none\" to "
                             "schedule it")
        object.__setattr__(self, "profile", c.profile())
        if self.model == "multi" and self.profile.minimum("length")[0] < c.cable.length:
            raise InputError("maneuver.reel_acceleration reels in: the aircraft plant in a "
                             "turn does not re-mesh the reeled cable yet (reel out only)")
        object.__setattr__(self, "thrust_schedule",
                           as_ppoly(c.maneuver.thrust, c.maneuver.duration))
        pieces, orbit, pendulum = orbit_pieces(c, self.model, parameters=self.parameters)
        for name, value in (("pieces", pieces), ("orbit", orbit), ("pendulum", pendulum)):
            object.__setattr__(self, name, value)
        x0 = pieces.x0
        speed = float(x0[self.speed_index])
        forces = self.forces(x0, 0.0, self.turn_rate(speed), at_rest=True)
        object.__setattr__(self, "trim", forces.drag + forces.behind)

    def driven(self, profile: InputProfile) -> AircraftTurn:
        """A closed loop cannot drive it: the aircraft flies its own autopilot."""
        raise InputError("the aircraft plant flies its own thrust and bank; a controller "
                         "cannot drive its acceleration")

    @property
    def speed_index(self) -> int:
        """Where the airspeed is in the state."""
        return self.pieces.states.index("speed")

    @property
    def radius(self) -> float:
        """The circle's radius [m] (negative: a right turn)."""
        assert self.case.tow.turn_radius is not None
        return float(self.case.tow.turn_radius)

    def turn_rate(self, speed: float) -> float:
        """The turn rate the autopilot flies at ``speed``: ``V / R`` [rad/s]."""
        return speed / self.radius

    def riding_mass(self, x: FloatArray) -> float:
        """The cable mass that rides with the aircraft [kg]: the top element's upper half
        (``multi``) or the cable a link does not carry."""
        c = self.case
        if self.pendulum is None:
            return 0.5 * c.cable.mass_per_length * self._unstrained(x)[0]
        return c.cable.mass - c.lumped_mass_per_length * self._link_length(x)

    def _unstrained(self, x: FloatArray) -> FloatArray:
        below = np.asarray(self.orbit.unstrained[1:], dtype=float)
        big_l = x[self.pieces.states.index("cable_length")]
        return np.concatenate([[big_l - below.sum()], below])

    def _positions(self, x: FloatArray) -> FloatArray:
        """``(tip_behind, tip_below, cable_length, tip_lateral)`` at the state."""
        if self.pendulum is None:
            return np.asarray(self.pieces.positions(x))
        turn = self.turn_rate(float(x[self.speed_index])) - self.orbit.turn_rate
        return np.asarray(self.pieces.positions(x, turn))

    def _link_length(self, x: FloatArray) -> float:
        p = self._positions(x)
        return math.sqrt(p[0] ** 2 + p[1] ** 2 + p[3] ** 2)

    def cable_force(self, x: FloatArray, acceleration: float, reel: float) -> FloatArray:
        """The cable's force on the aircraft, heading frame (forward, left, up) [N], the
        riding mass's weight in it (module docstring), at ``dV/dt = acceleration``."""
        c = self.case
        speed = float(x[self.speed_index])
        omega = self.turn_rate(speed)
        g = c.environment.gravity
        if self.pendulum is None:
            k = CableConstants.from_params(c)
            n = c.cable.elements
            behind, right, down = ml3.aircraft_pull_3d(
                x[:6 * n], self._unstrained(x), float(x[6 * n + 2]), speed, omega,
                k.mass_per_length, k.axial_stiffness, k.damping, k.air_density, k.diameter,
                k.cn, k.ct, g, k.evaluation, k.magnitude)
            return np.array([-behind, -right, -down])
        v = np.array([acceleration, reel, omega - self.orbit.turn_rate,
                      acceleration / self.radius])
        tension = float(self.pieces.tension(x, v, None))
        p = self._positions(x)
        tip = np.array([-p[0], -p[3], -p[1]])
        force = tension * tip / float(np.linalg.norm(tip))
        force[2] -= self.riding_mass(x) * g
        return force

    def forces(self, x: FloatArray, reel: float, omega: float, thrust: float = 0.0,
               at_rest: bool = False) -> Forces:
        """The aircraft's :class:`Forces` at the state ``x`` with ``thrust`` [N] (with
        ``at_rest``: at ``dV/dt = 0``, whatever the thrust)."""
        a = self.case.aircraft
        assert a is not None
        env = self.case.environment
        speed = float(x[self.speed_index])
        mass = a.mass + self.riding_mass(x)
        f0 = self.cable_force(x, 0.0, reel)
        rate = (np.zeros(3) if self.pendulum is None or at_rest
                else self.cable_force(x, 1.0, reel) - f0)
        weight = a.mass * env.gravity
        side0 = mass * speed * omega - f0[1]
        if at_rest:
            u1 = 0.0
        else:
            u1 = float(pulled_acceleration(mass, weight, env.air_density, a.wing_area,
                                           a.zero_lift_drag_coefficient,
                                           a.induced_drag_factor, speed, thrust, -f0[2],
                                           -rate[2], -f0[0], -rate[0], side0, -rate[1]))
        f = f0 + u1 * rate
        vertical, side = weight - f[2], mass * speed * omega - f[1]
        lift = math.hypot(vertical, side)
        drag = float(polar_drag(env.air_density, a.wing_area, a.zero_lift_drag_coefficient,
                                a.induced_drag_factor, speed, lift))
        sign = math.copysign(1.0, omega)
        outward = sign * (-f[1]) + (mass - a.mass) * speed * abs(omega)
        return Forces(u1, drag, -f[0], -f[2], outward, lift, math.atan2(side, vertical))

    def initial_state(self) -> FloatArray:
        """The steady orbit, trimmed, heading east from the origin."""
        return np.concatenate([self.pieces.x0, [self.trim, 0.0, 0.0, 0.0, 0.0]])

    def max_step(self) -> float:
        """No limit: the command is smooth between breakpoints, where the runs are cut."""
        return math.inf

    def breakpoints(self) -> FloatArray:
        """The inputs' breakpoints and the thrust schedule's edges [s]."""
        return np.union1d(np.asarray(self.profile.breakpoints(), dtype=float),
                          self.thrust_schedule.x)

    def command(self, t: float, y: FloatArray) -> tuple[float, float]:
        """``(unclipped, clipped)`` thrust command [N] at ``t``."""
        a = self.case.aircraft
        assert a is not None
        x = y[:-EXTRA_STATES]
        return thrust_command(self.case, self.profile, self.thrust_schedule, self.trim,
                              a.mass + self.riding_mass(x), t, float(x[self.speed_index]),
                              float(y[-EXTRA_STATES + 1]))

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt``: the model driven by the aircraft's acceleration and turn, the
        engine's lag, the speed hold's integral and the ground track."""
        a = self.case.aircraft
        assert a is not None
        raw, cmd = self.command(t, y)
        x = y[:-EXTRA_STATES]
        speed = float(x[self.speed_index])
        held = a.autopilot == "none" or raw != cmd
        integral = 0.0 if held else float(self.profile.speed(t)) - speed
        reel = float(self.profile.reel_acceleration(t))
        thrust, heading = float(y[-EXTRA_STATES]), float(y[-EXTRA_STATES + 2])
        omega = self.turn_rate(speed)
        u1 = self.forces(x, reel, omega, thrust=thrust).acceleration
        rates = self.model_rates(x, u1, reel, omega)
        return np.concatenate([rates, [(cmd - thrust) / a.thrust_time_constant, integral,
                                       omega, speed * math.cos(heading),
                                       speed * math.sin(heading)]])

    def model_rates(self, x: FloatArray, u1: float, reel: float, omega: float) -> FloatArray:
        """The model's own ``dx/dt`` at the aircraft's ``dV/dt = u1``, the reel and the
        turn rate ``omega`` (its rate ``u1 / R``)."""
        if self.pendulum is not None:
            v = np.array([u1, reel, omega - self.orbit.turn_rate, u1 / self.radius])
            return np.asarray(self.pieces.field(x, v), dtype=float)
        k = CableConstants.from_params(self.case)
        n = self.case.cable.elements
        speed, reel_rate = float(x[6 * n]), float(x[6 * n + 2])
        nodes = ml3.rhs_3d(x[:6 * n], self._unstrained(x), reel_rate, speed, u1, omega,
                           u1 / self.radius, 0.0, 0.0, 0.0, *k.kernel_args())
        return np.concatenate([nodes, [u1, reel_rate, reel]])

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """:data:`TURN_OUTPUTS` at every sample."""
        rows = [self.sample(float(t[k]), y[:, k]) for k in range(t.size)]
        return {name: np.array([r[name] for r in rows], dtype=float) for name in TURN_OUTPUTS}

    def sample(self, t: float, y: FloatArray) -> dict[str, float]:
        """One sample of :data:`TURN_OUTPUTS` at ``y``."""
        x = y[:-EXTRA_STATES]
        thrust, _, heading, east, north = (float(v) for v in y[-EXTRA_STATES:])
        speed = float(x[self.speed_index])
        omega = self.turn_rate(speed)
        reel = float(self.profile.reel_acceleration(t))
        f = self.forces(x, reel, omega, thrust=thrust)
        behind, below, length, lateral = (float(v) for v in self._positions(x))
        v = np.array([f.acceleration, reel, omega - self.orbit.turn_rate,
                      f.acceleration / self.radius])
        tension = float(self.pieces.tension(x, v, None))
        values = (behind, below, lateral, length, math.sqrt(behind**2 + below**2 + lateral**2),
                  math.atan2(behind, below), speed, f.acceleration, reel, thrust,
                  self.command(t, y)[1], f.drag, f.behind, f.down, f.outward, f.bank,
                  tension, float(x[self.pieces.states.index("reel_rate")]), omega, heading,
                  east, north)
        return dict(zip(TURN_OUTPUTS, values, strict=True))

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """The wing stalled (:func:`~towcable.control.aircraft_tow.stall_problem`, on the
        whole lift) or the turn needed more bank than ``aircraft.bank_limit``, or ``""``."""
        a = self.case.aircraft
        assert a is not None
        env = self.case.environment
        # the pull outward carries the riding mass's inertia (module docstring)
        side = (a.mass * outputs["speed"] * np.abs(outputs["turn_rate"])
                + outputs["cable_pull_outward"])
        lift = np.hypot(a.mass * env.gravity + outputs["cable_pull_down"], side)
        stall = stall_problem(self.case, t, outputs["speed"], lift)
        if stall:
            return stall
        banked = np.degrees(np.abs(outputs["bank"])) > a.bank_limit
        if np.any(banked):
            k = int(np.argmax(banked))
            return (f"the turn needs a bank of {math.degrees(abs(outputs['bank'][k])):.2f} "
                    f"deg at t = {t[k]:.4g} s, beyond aircraft.bank_limit = "
                    f"{a.bank_limit:g} deg: the aircraft cannot fly this circle")
        return ""

