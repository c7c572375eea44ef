"""The aircraft's horizontal path and the wind, as exact inputs over time.

The aircraft flies at constant altitude with airspeed ``V(t)`` (``tow.speed`` and
``maneuver.aircraft_acceleration``) along its heading ``psi(t)`` (radians from east,
counter-clockwise; ``psi(0) = 0``) *relative to the air mass*, turning at

* ``omega = V / R`` on a circle of radius ``R`` (``tow.path = "circle"``), or
* ``omega(t)`` from ``maneuver.turn_rate`` (deg/s) on a straight path;

``psi`` is the integral of ``omega``.  The air mass moves with the uniform wind ``W(t)``,
so over the ground the aircraft is at ``integral(V (cos psi, sin psi) + W_h) dt``.
All of these except the ground track are exact piecewise polynomials, cut at the same
breakpoints as the other inputs so that the integrator never steps across a kink.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import CaseFileError
from towcable.case.maneuver import as_ppoly
from towcable.case.piecewise import Piecewise
from towcable.case.profile import InputProfile, interior_breakpoints
from towcable.case.wind import wind_pieces

FloatArray = NDArray[np.float64]

#: Gauss-Legendre nodes per sub-interval of the ground-track quadrature.
_GAUSS = np.polynomial.legendre.leggauss(6)


@dataclass(frozen=True)
class SpatialProfile(InputProfile):
    """:class:`~towcable.case.profile.InputProfile` plus turn rate [rad/s], heading [rad] and
    the wind east, north, up [m/s]."""

    turn_rate: Piecewise = field(kw_only=True)
    heading: Piecewise = field(kw_only=True)
    wind_east: Piecewise = field(kw_only=True)
    wind_north: Piecewise = field(kw_only=True)
    wind_up: Piecewise = field(kw_only=True)
    #: where the air-mass track starts: ``(t, east, north)`` [s, m, m] (a closed loop's
    #: hold starts where the last one ended; a whole run at the origin at t = 0)
    track_start: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0), kw_only=True)
    #: on a turning path, the air-mass track rows (:meth:`pieces`) are cubics between
    #: knots this far apart [s] (a run in turbulence samples the field along them; the
    #: default, no knots, suits still air, where nothing reads them)
    track_knots: float = field(default=math.inf, kw_only=True)

    @property
    def turns(self) -> bool:
        """Whether the path turns anywhere."""
        return bool(np.any(self.turn_rate.c != 0.0))

    def kinks(self) -> FloatArray:
        """The times [s] where an input or the wind is not smooth (the breakpoints but
        the track's knots, where the inputs stay smooth)."""
        t = self.aircraft_acceleration.x
        for poly in (self.reel_acceleration, self.turn_rate, self.wind_east,
                     self.wind_north, self.wind_up):
            t = np.union1d(t, poly.x)
        return interior_breakpoints(t, self.duration)

    def breakpoints(self) -> FloatArray:
        """The times [s] where an input or the wind is not smooth, and the track's knots
        on a turning path in turbulence (where its rows' pieces change)."""
        t = self.kinks()
        if math.isfinite(self.track_knots) and self.turns:
            t0 = self.track_start[0]
            count = math.ceil((self.duration - t0) / self.track_knots)
            t = np.union1d(t, np.linspace(t0, self.duration, count + 1))
        return interior_breakpoints(t, self.duration)

    @functools.cached_property
    def _rows(self) -> tuple[Piecewise, ...]:
        """Rows of :meth:`pieces`: the plane's four, then turn rate, heading, the wind's
        acceleration east and north and the vertical wind: the nine rows
        ``multi_link_solver.evaluate`` reads as 3-D; then the distance flown through the
        air mass (the turbulence's along-track coordinate)."""
        east, north = self._track_rows
        return (self.speed, self.aircraft_acceleration, self.length, self.reel_rate,
                self.turn_rate, self.heading, self.wind_east.derivative(),
                self.wind_north.derivative(), self.wind_up, self.distance, east, north)

    @functools.cached_property
    def _track_rows(self) -> tuple[Piecewise, Piecewise]:
        """The aircraft's position in the air mass, east and north [m], as cubic Hermite
        pieces between the breakpoints (exact on a straight track, where it is the
        distance flown along the heading; within ``V omega^3 h^4 / 384`` of it between
        knots ``h`` apart on a turn)."""
        t0 = self.track_start[0]
        inside = self.breakpoints()
        knots = np.concatenate([[t0], inside[inside > t0], [max(self.duration, t0)]])
        east, north = self.air_track(knots)
        speed, psi = self.speed(knots), self.heading(knots)
        return (hermite(knots, east, speed * np.cos(psi)),
                hermite(knots, north, speed * np.sin(psi)))

    def turn_rate_jumps(self) -> tuple[FloatArray, FloatArray]:
        """Times in ``(0, duration)`` where the turn rate jumps, and the jumps [s, rad/s].

        The heading frame's rotation then changes at once, so velocities relative to it
        jump by ``-(delta omega) e_z x r`` (inertial velocities are continuous)."""
        times = self.turn_rate.x[1:-1]
        times = times[(times > 0.0) & (times < self.duration)]
        if times.size == 0:
            return times, times
        right = self.turn_rate(times)
        # left limits exactly: the piece on the left evaluated at its right end
        k = np.searchsorted(self.turn_rate.x, times) - 1
        left = np.array([np.polyval(self.turn_rate.c[:, i], t - self.turn_rate.x[i])
                         for i, t in zip(k, times, strict=True)])
        jumps = right - left
        keep = jumps != 0.0
        return times[keep], jumps[keep]

    @functools.cached_property
    def _track_table(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The air-mass track at knots over ``[0, duration]`` (every breakpoint, at most
        1 s apart), integrated once: ``(knots, east, north)``."""
        t0, east0, north0 = self.track_start
        inside = self.breakpoints()
        edges = np.concatenate([[t0], inside[inside > t0], [max(self.duration, t0)]])
        fine = [edges[:1]]
        for a, b in itertools.pairwise(edges):
            fine.append(np.linspace(a, b, max(1, math.ceil(b - a)) + 1)[1:])
        knots = np.concatenate(fine)
        east, north = self._track_pieces(knots[:-1], knots[1:])
        return (knots, np.concatenate([[east0], east0 + np.cumsum(east)]),
                np.concatenate([[north0], north0 + np.cumsum(north)]))

    def _track_pieces(self, a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``integral_a^b V (cos psi, sin psi) dt`` for each pair, no breakpoint inside
        (six-point Gauss-Legendre: within round-off of exact over at most 1 s)."""
        x, w = _GAUSS
        half = 0.5 * (b - a)
        s = half[:, None] * x[None, :] + (0.5 * (a + b))[:, None]
        v = self.speed(s)
        psi = self.heading(s)
        return half * ((v * np.cos(psi)) @ w), half * ((v * np.sin(psi)) @ w)

    def air_track(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The aircraft's position in the air mass, east and north [m], from the origin
        at ``t = 0``: the tabulated track at the knot below ``t`` plus the rest by
        quadrature, so each call costs O(len(t))."""
        knots, east, north = self._track_table
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, knots.size - 2)
        de, dn = self._track_pieces(knots[k], t)
        return east[k] + de, north[k] + dn

    def drift(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """How far the air mass has moved east and north since ``t = 0`` [m] (exact)."""
        return (self.wind_east.antiderivative()(t), self.wind_north.antiderivative()(t))


def hermite(knots: FloatArray, value: FloatArray, rate: FloatArray) -> Piecewise:
    """The C1 piecewise cubic through ``value`` with slopes ``rate`` at ``knots``."""
    h = np.diff(knots)
    h = np.where(h > 0.0, h, 1.0)
    secant = np.diff(value) / h
    m0, m1 = rate[:-1], rate[1:]
    c = np.vstack([(m0 + m1 - 2.0 * secant) / h**2, (3.0 * secant - 2.0 * m0 - m1) / h,
                   m0, value[:-1]])
    return Piecewise.unchecked(np.ascontiguousarray(c), np.ascontiguousarray(knots))


def hold_profile(base: SpatialProfile, t0: float, t1: float, speed: float, length: float,
                 reel_rate: float, u1: float, u2: float, turn_rate: float, heading: float,
                 distance: float, east: float, north: float) -> SpatialProfile:
    """A closed loop's hold over ``[t0, t1]``: constant accelerations ``u1``, ``u2``
    [m/s^2] and turn rate [rad/s] from the state at ``t0`` (speed, deployed length, reel
    speed, heading, distance flown and air-mass position), in ``base``'s wind."""
    x = np.array([float(t0), float(t1)])
    line = Piecewise.unchecked
    return SpatialProfile(
        float(t1), line(np.array([[float(u1)]]), x),
        line(np.array([[float(u1)], [float(speed)]]), x),
        line(np.array([[float(u2)]]), x), line(np.array([[float(u2)], [float(reel_rate)]]), x),
        line(np.array([[0.5 * u2], [float(reel_rate)], [float(length)]]), x),
        distance_start=float(distance),
        turn_rate=line(np.array([[float(turn_rate)]]), x),
        heading=line(np.array([[float(turn_rate)], [float(heading)]]), x),
        wind_east=base.wind_east, wind_north=base.wind_north, wind_up=base.wind_up,
        track_start=(float(t0), float(east), float(north)), track_knots=base.track_knots)


class HeldInputs:
    """What a 3-D system offers a closed loop (:mod:`towcable.control.closed_loop`): its
    inputs over a hold, and the turn rate its path asks for when the controller does
    not command one.  Mixed into the 3-D systems, which have ``case`` and ``profile``."""

    case: Case
    profile: InputProfile
    #: it turns: a closed loop holds its turn rate too (:class:`~towcable.systems.TurningSystem`)
    turns: ClassVar[bool] = True

    def hold(self, t0: float, t1: float, speed: float, length: float, reel_rate: float,
             u1: float, u2: float, turn_rate: float, heading: float, distance: float,
             east: float, north: float) -> SpatialProfile:
        """The inputs over a closed loop's hold ``[t0, t1]`` at the given commands."""
        assert isinstance(self.profile, SpatialProfile)
        return hold_profile(self.profile, t0, t1, speed, length, reel_rate, u1, u2,
                            turn_rate, heading, distance, east, north)

    def path_turn_rate(self, t: float, speed: float) -> float:
        """The turn rate [rad/s] of the case's path at ``t`` and airspeed ``speed``: a
        circle's ``V / R``, or the scheduled turn rate."""
        if self.case.tow.circling:
            return speed / float(self.case.tow.turn_radius)  # type: ignore[arg-type]
        return float(_scheduled_turn(self.case)(t))


@functools.lru_cache(maxsize=32)
def _scheduled_turn(case: Case) -> Piecewise:
    degrees = as_ppoly(case.maneuver.turn_rate, case.maneuver.duration)
    return Piecewise(degrees.c * (math.pi / 180.0), degrees.x)


#: What a run of an orbit-design case says (it has a payload radius, no turn radius yet).
DESIGN_ONLY = ("tow.payload_radius is an orbit-design target: towcable equilibrium solves "
               "the turn radius that gives it; set tow.turn_radius to the solution to fly it")


#: The air-mass track's knots on a turn in turbulence: at most this far apart [s], and
#: at most :data:`TRACK_TURN` rad of heading apart (then the cubic is within
#: ``V TRACK_TURN^4 / (384 omega)`` of the track: 4 mm at 45 m/s on a 206 m circle).
TRACK_KNOTS = 10.0
TRACK_TURN = 0.3


def flight_profile(case: Case) -> SpatialProfile:
    """The case's inputs with its path and wind (:class:`SpatialProfile`)."""
    base = case.profile()
    if case.tow.circling:
        if case.tow.turn_radius is None:
            raise CaseFileError(DESIGN_ONLY)
        radius = float(case.tow.turn_radius)
        turn_rate = Piecewise(base.speed.c / radius, base.speed.x)
    else:
        degrees = as_ppoly(case.maneuver.turn_rate, case.maneuver.duration)
        turn_rate = Piecewise(degrees.c * (math.pi / 180.0), degrees.x)
    heading = turn_rate.antiderivative()
    east, north, up = wind_pieces(case.environment.wind, case.maneuver.duration)
    knots = math.inf
    if case.environment.turbulence is not None:  # the field is sampled along the track
        fastest = float(np.max(np.abs(turn_rate(np.linspace(0.0, base.duration, 2001)))))
        knots = min(TRACK_KNOTS, TRACK_TURN / fastest) if fastest > 0.0 else math.inf
    return SpatialProfile(base.duration, base.aircraft_acceleration, base.speed,
                          base.reel_acceleration, base.reel_rate, base.length,
                          turn_rate=turn_rate, heading=heading, wind_east=east,
                          wind_north=north, wind_up=up, track_knots=knots)
