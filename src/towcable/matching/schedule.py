"""Matching that holds across speeds (and deployed lengths): scheduled p1E and p2.

The paper matches the simple model at one equilibrium speed, so once the aircraft settles
at another speed its improved model stays off by the p1E and p2 mismatch.  Here p1E
(eq. 19) and p2 (eq. 11) are tabulated from exact multi-link equilibria over a grid of
tow speeds ``U`` (and, when the reel moves, deployed lengths ``L``), interpolated by
cubic splines, and the improved model reads them at the current airspeed:

* ``p1 = p1E(U, L) + l / (K1 + K2 / l) * thetadot``  (eq. 21 with scheduled p1E);
* ``l = L(t) (1 + p2(U, L))`` with its exact rates: with ``p2_U``, ``p2_L`` the partial
  derivatives, ``ldot = Ldot (1 + p2) + L (p2_U u1 + p2_L Ldot)`` and ``lddot`` likewise
  (chain rule, second order; the aircraft's jerk is zero inside a maneuver segment and
  the slope of a tabulated acceleration otherwise).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline, RectBivariateSpline

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.case.piecewise import Piecewise, concatenate, hermite
from towcable.case.profile import InputProfile
from towcable.kernels.single_link import matched_p1
from towcable.matching.plane import match_equilibrium
from towcable.systems.single import GustTerms, SingleLinkSystem, TimeForm, hermite_in_time

FloatArray = NDArray[np.float64]

DEFAULT_SPEEDS = tuple(float(u) for u in np.arange(25.0, 90.01, 5.0))


@dataclass(frozen=True)
class EquilibriumSchedule:
    """p1E and p2 on a grid of tow speeds [m/s] x deployed lengths [m] (multi-link)."""

    speeds: tuple[float, ...]
    lengths: tuple[float, ...]
    p1e: tuple[tuple[float, ...], ...]  # [speed][length]
    p2: tuple[tuple[float, ...], ...]
    _splines: tuple[Any, Any] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        u = np.asarray(self.speeds)
        p1e, p2 = np.asarray(self.p1e), np.asarray(self.p2)
        if len(self.speeds) < 4 or len(self.lengths) in (2, 3):
            # The scheduled length needs second derivatives in both directions, which a
            # spline has only when cubic (fitpack: derivative order < degree).
            raise InputError(
                f"a schedule needs at least 4 speeds and 1 or at least 4 lengths (cubic "
                f"splines); got {len(self.speeds)} speeds and {len(self.lengths)} lengths")
        if len(self.lengths) == 1:
            splines: tuple[Any, Any] = (CubicSpline(u, p1e[:, 0]), CubicSpline(u, p2[:, 0]))
        else:
            ll = np.asarray(self.lengths)
            splines = (RectBivariateSpline(u, ll, p1e, kx=3, ky=3),
                       RectBivariateSpline(u, ll, p2, kx=3, ky=3))
        object.__setattr__(self, "_splines", splines)

    def _eval(self, which: int, speed: Any, length: Any, du: int = 0, dl: int = 0) -> Any:
        spline = self._splines[which]
        if len(self.lengths) == 1:
            return spline(speed, du) if dl == 0 else np.zeros_like(np.asarray(speed, float))
        return spline.ev(speed, length, dx=du, dy=dl)

    def p1e_at(self, speed: Any, length: Any, du: int = 0, dl: int = 0) -> Any:
        """Scheduled p1E (or its partial derivatives) at airspeed(s) and length(s)."""
        return self._eval(0, speed, length, du, dl)

    def p2_at(self, speed: Any, length: Any, du: int = 0, dl: int = 0) -> Any:
        """Scheduled p2 (or its partial derivatives) at airspeed(s) and length(s)."""
        return self._eval(1, speed, length, du, dl)

    def covers(self, speed_range: tuple[float, float], length_range: tuple[float, float]
               ) -> str:
        """``""`` if the table covers the ranges, else what falls outside."""
        lo, hi = min(self.speeds), max(self.speeds)
        if speed_range[0] < lo - 1e-9 or speed_range[1] > hi + 1e-9:
            return (f"speeds {speed_range[0]:.4g}..{speed_range[1]:.4g} m/s fall outside the "
                    f"calibrated {lo:g}..{hi:g} m/s")
        if len(self.lengths) > 1:
            lo, hi = min(self.lengths), max(self.lengths)
            if length_range[0] < lo - 1e-9 or length_range[1] > hi + 1e-9:
                return (f"lengths {length_range[0]:.5g}..{length_range[1]:.5g} m fall outside "
                        f"the calibrated {lo:g}..{hi:g} m")
        return ""


def tabulate(case: Case, speeds: tuple[float, ...] = DEFAULT_SPEEDS,
             lengths: tuple[float, ...] | None = None) -> EquilibriumSchedule:
    """Exact multi-link equilibria over the grid; each gives p1E (eq. 19), p2 (eq. 11)."""
    grid_l = lengths if lengths is not None else (case.cable.length,)
    p1e = np.empty((len(speeds), len(grid_l)))
    p2 = np.empty_like(p1e)
    for j, length in enumerate(grid_l):
        at_length = case.updated({"cable": {"length": length}})
        for i, speed in enumerate(speeds):
            point = match_equilibrium(at_length, speed)
            p1e[i, j], p2[i, j] = point.p1e, point.p2
    return EquilibriumSchedule(tuple(speeds), tuple(grid_l),
                               tuple(map(tuple, p1e.tolist())), tuple(map(tuple, p2.tolist())))


@dataclass(frozen=True)
class LaggedSpeed:
    """The airspeed seen through a first-order lag, ``dU_f/dt = (U - U_f) / lag``.

    The drag on the cable answers a speed change at once (in its current shape, which is
    what a constant p1E describes), while the shape itself, and with it the equilibrium
    p1E(U) and p2(U), follows over the swing's time scale; ``lag = 0`` reads the
    schedule at the current speed.  Stored as a C1 piecewise cubic in time.
    """

    profile: InputProfile
    lag: float
    poly: Piecewise = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        p, tau = self.profile, self.lag
        if tau <= 0.0:
            object.__setattr__(self, "poly", p.speed)
            return
        pieces = []
        u_f = float(p.speed(0.0))
        for a, b in p.segments():
            grid = np.linspace(a, b, max(2, int(np.ceil((b - a) / 0.25)) + 1))
            coef, lefts = p.pieces(a, b)
            speed = np.polyval(coef[0], grid - lefts[0])
            # Exact for a speed linear in time (constant u1 within the segment).
            slope = np.polyval(coef[1], a - lefts[1])
            s_a = float(np.polyval(coef[0], a - lefts[0]))
            tt = grid - a
            values = s_a + slope * tt - slope * tau + (u_f - s_a + slope * tau) * np.exp(-tt / tau)
            pieces.append(hermite(grid, values, (speed - values) / tau))
            u_f = float(values[-1])
        object.__setattr__(self, "poly", concatenate(pieces))

    def __call__(self, t: Any, nu: int = 0) -> Any:
        return self.poly(t, nu)


@dataclass(frozen=True)
class SwingDamping:
    """The swing-damping schedule ``s(U_f) = (U_ref / U_f)^n`` on eq. 21's gain: the
    cable's slowest mode decays faster with speed than a link with a fixed gain does
    (docs/calibration.md); ``n = 0`` is eq. 21 as printed."""

    exponent: float = 0.0
    reference_speed: float = 1.0  # U_ref [m/s]

    def __call__(self, speed: Any) -> Any:
        return (self.reference_speed / speed) ** self.exponent

    def rate(self, speed: Any, speed_rate: Any) -> Any:
        """``ds/dt`` along a lagged speed changing at ``speed_rate`` [m/s^2]."""
        return -self.exponent * self(speed) / speed * speed_rate


#: Eq. 21's gain as printed.
NO_DAMPING = SwingDamping()


@dataclass(frozen=True)
class ScheduledP1:
    """Eq. 21 with p1E read from the schedule at the model's airspeed ``q[1]``."""

    schedule: EquilibriumSchedule
    profile: InputProfile
    k1: float
    k2: float
    speed: LaggedSpeed
    damping: SwingDamping = NO_DAMPING

    def __call__(self, t: float, q: FloatArray) -> float:
        """p1 at ``t`` with the link's length ``q[4]`` and swing rate ``q[3]``."""
        base = float(self.schedule.p1e_at(self.speed(t), float(self.profile.length(t))))
        return base + float(self.damping(self.speed(t))) * matched_p1(
            0.0, q[4], q[3], self.k1, self.k2)

    def time_form(self, profile: InputProfile) -> TimeForm:
        """The law in the compiled kernel's form along ``profile``."""
        s = self.schedule

        def values(x: dict[str, FloatArray]) -> tuple[FloatArray, FloatArray]:
            u, big_l = self.speed(x["t"]), x["length"]
            u_rate = self.speed(x["t"], 1) if self.speed.lag > 0 else x["u1"]
            rate = s.p1e_at(u, big_l, du=1) * u_rate + s.p1e_at(u, big_l, dl=1) * x["reel_rate"]
            return s.p1e_at(u, big_l), rate

        def scale(x: dict[str, FloatArray]) -> tuple[FloatArray, FloatArray]:
            u = self.speed(x["t"])
            u_rate = self.speed(x["t"], 1) if self.speed.lag > 0 else x["u1"]
            return self.damping(u), self.damping.rate(u, u_rate)

        gain = None if self.damping.exponent == 0.0 else hermite_in_time(profile, scale)
        return TimeForm(hermite_in_time(profile, values), True, self.k1, self.k2, gain)


@dataclass(frozen=True)
class ScheduledLength:
    """``l = L(t) (1 + p2(U, L))`` with its exact first and second time derivatives."""

    schedule: EquilibriumSchedule
    profile: InputProfile
    speed: LaggedSpeed

    def __call__(self, t: Any, speed: Any) -> tuple[Any, Any, Any]:
        p, u = self.profile, self.speed
        if u.lag > 0:
            return self.from_inputs(u(t), p.length(t), p.reel_rate(t), p.reel_acceleration(t),
                                    u(t, 1), u(t, 2))
        return self.from_inputs(speed, p.length(t), p.reel_rate(t), p.reel_acceleration(t),
                                p.aircraft_acceleration(t),
                                p.aircraft_acceleration.derivative()(t))

    def from_inputs(self, speed: Any, big_l: Any, big_ld: Any, big_ldd: Any, u1: Any,
                    jerk: Any) -> tuple[Any, Any, Any]:
        """``(l, ldot, lddot)`` from the (lagged) airspeed, its two rates (``u1``,
        ``jerk``), the deployed length and its two rates."""
        s = self.schedule
        p2 = s.p2_at(speed, big_l)
        p2u, p2l = s.p2_at(speed, big_l, du=1), s.p2_at(speed, big_l, dl=1)
        p2uu, p2ll = s.p2_at(speed, big_l, du=2), s.p2_at(speed, big_l, dl=2)
        p2ul = s.p2_at(speed, big_l, du=1, dl=1)
        p2dot = p2u * u1 + p2l * big_ld
        p2ddot = (p2uu * u1**2 + 2 * p2ul * u1 * big_ld + p2ll * big_ld**2
                  + p2u * jerk + p2l * big_ldd)
        length = big_l * (1 + p2)
        rate = big_ld * (1 + p2) + big_l * p2dot
        accel = big_ldd * (1 + p2) + 2 * big_ld * p2dot + big_l * p2ddot
        return length, rate, accel

    def time_form(self, profile: InputProfile) -> Piecewise:
        """The scheduled length along ``profile`` as exact pieces."""
        def values(x: dict[str, FloatArray]) -> tuple[FloatArray, FloatArray]:
            u = self.speed
            speed, u1, jerk = ((u(x["t"]), u(x["t"], 1), u(x["t"], 2)) if u.lag > 0
                               else (x["speed"], x["u1"], x["jerk"]))
            length, rate, _ = self.from_inputs(speed, x["length"], x["reel_rate"],
                                               x["reel_acceleration"], u1, jerk)
            return length, rate

        return hermite_in_time(profile, values)


def scheduled_system(case: Case, schedule: EquilibriumSchedule, k1: float | None = None,
                     k2: float | None = None, lag: float = 0.0,
                     damping: SwingDamping = NO_DAMPING,
                     gust_terms: GustTerms | None = None) -> SingleLinkSystem:
    """The speed-scheduled improved simple model of ``case`` (``lag`` in seconds), with
    the swing-damping schedule and, in turbulence, the gust terms.

    Raises ``ValueError`` if the maneuver's speeds or deployed lengths leave the table
    (a spline is not extrapolated silently).
    """
    profile = case.profile()
    times = np.linspace(0.0, case.maneuver.duration, 2001)
    speeds, lengths = profile.speed(times), profile.length(times)
    problem = schedule.covers((float(speeds.min()), float(speeds.max())),
                              (float(lengths.min()), float(lengths.max())))
    if problem:
        raise InputError(f"the maneuver's {problem}; tabulate a wider range")
    speed = LaggedSpeed(profile, lag)
    law = ScheduledP1(schedule, profile, case.matching.k1 if k1 is None else k1,
                      case.matching.k2 if k2 is None else k2, speed, damping)
    return SingleLinkSystem(case, p1=law, name="calibrated",
                            length_law=ScheduledLength(schedule, profile, speed),
                            gust_terms=gust_terms)
