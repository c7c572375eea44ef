"""Model matching, eqs. 11-21: make the simple model's tip follow the multi-link tip.

The paper adjusts the simple model's payload drag coefficient, ``C_d (1 + p1)`` (eq. 9),
and its cable length, ``l (1 + p2)`` (eq. 10).  Here:

* :func:`chord` — ``theta_E`` and ``l_E`` of the multi-link tip (eqs. 14-15);
* :func:`p2_from_equilibrium` — eq. 11;
* :func:`chord_rates` — ``thetadot_E``, ``thetaddot_E`` and ``ldot_E`` (eqs. 16-18, with
  ``thetadot_E`` in eq. 17, a typo in the print);
* :func:`exact_p1` — eqs. 12-13 from tip positions, velocities and accelerations taken
  from a multi-link run's state and right-hand side (no finite differences);
* :func:`p1_equilibrium` — eq. 19;
* :class:`~towcable.systems.single.EmpiricalP1` — eq. 21 (the improved model).

The simple model's mass is ``M(l) = m_p + mu l`` with ``mu = w / 2`` as printed
(:attr:`~towcable.case.params.SystemParameters.lumped_mass_per_length`), used consistently in
eqs. 12, 13 and 19.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError, OperatingPointError
from towcable.simulation.result import Result
from towcable.statics.equilibria import Equilibrium, multi_link_equilibrium
from towcable.systems.single import (
    EmpiricalP1,
    PrescribedLength,
    SingleLinkSystem,
    TabulatedP1,
)

FloatArray = NDArray[np.float64]


def chord(tip_behind: FloatArray, tip_below: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Eqs. 14-15: ``(theta_E, l_E)`` of a tip ``tip_behind``, ``tip_below`` [rad, m]."""
    return np.arctan2(tip_behind, tip_below), np.hypot(tip_behind, tip_below)


def p2_from_equilibrium(chord_length: float, cable_length: float) -> float:
    """Eq. 11: ``p2 = l_E / l - 1``."""
    return chord_length / cable_length - 1.0


@dataclass(frozen=True)
class ChordRates:
    """Eqs. 14-18 along a tip history: angle, length and their rates [SI]."""

    theta: FloatArray
    theta_rate: FloatArray
    theta_acceleration: FloatArray
    length: FloatArray
    length_rate: FloatArray


def chord_rates(x: FloatArray, y: FloatArray, xd: FloatArray, yd: FloatArray,
                xdd: FloatArray, ydd: FloatArray) -> ChordRates:
    """Eqs. 14-18 for a tip ``x`` behind and ``y`` below with its rates [m, m/s, m/s^2]."""
    theta, length = chord(x, y)
    tan = x / y
    sec2 = 1.0 + tan**2
    theta_rate = (xd / y - x * yd / y**2) / sec2  # eq. 16
    theta_acc = (xdd / y - 2 * xd * yd / y**2 + 2 * x * yd**2 / y**3 - x * ydd / y**2) / sec2 \
        - 2 * theta_rate**2 * tan  # eq. 17 (thetadot_E, as corrected)
    length_rate = (xd * x + yd * y) / length  # eq. 18
    return ChordRates(theta, theta_rate, theta_acc, length, length_rate)


def _drag_factor(case: Case) -> float:
    """0.5 rho A C_d of the unadjusted payload [kg/m]."""
    return 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient


def exact_p1(case: Case, rates: ChordRates, speed: FloatArray,
             aircraft_acceleration: FloatArray) -> FloatArray:
    """Eqs. 12-13: the p1(t) that makes eq. 4 reproduce the given chord motion exactly."""
    th, thd, thdd = rates.theta, rates.theta_rate, rates.theta_acceleration
    length, ldot = rates.length, rates.length_rate
    g = case.environment.gravity
    mass = case.payload.mass + case.lumped_mass_per_length * length
    s, c = np.sin(th), np.cos(th)
    air_speed = np.hypot(speed - ldot * s - length * thd * c, -ldot * c + length * thd * s)
    a = _drag_factor(case) / (length * mass) * (length * thd - speed * c) * air_speed  # eq. 13
    return (-2 * ldot * thd + aircraft_acceleration * c - g * s) / (a * length) - thdd / a - 1.0


def p1_equilibrium(case: Case, theta: float, chord_length: float, speed: float) -> float:
    """Eq. 19: ``p1E = tan(theta_E) g M(l_E) / (0.5 rho A C_d U^2) - 1``."""
    if _drag_factor(case) <= 0.0:
        raise OperatingPointError("p1E (eq. 19) is undefined without payload drag: payload."
                         "drag_coefficient and environment.air_density must be > 0 to match")
    mass = case.payload.mass + case.lumped_mass_per_length * chord_length
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        p1e = float(np.tan(theta) * case.environment.gravity * mass
                    / (_drag_factor(case) * speed**2) - 1.0)
    if not np.isfinite(p1e):
        raise OperatingPointError(
            f"p1E (eq. 19) = {p1e} is not finite: the payload drag 0.5 rho A C_d = "
            f"{_drag_factor(case):.3g} kg/m is too small to match")
    return p1e


@dataclass(frozen=True)
class MatchPoint:
    """The matched operating point: p2 (eq. 11), p1E (eq. 19), and the multi-link
    equilibrium they match (its theta_E, l_E and speed)."""

    p2: float
    p1e: float
    equilibrium: Equilibrium

    @property
    def theta(self) -> float:
        """theta_E, the cable's chord angle from the downward vertical [rad]."""
        return self.equilibrium.theta

    @property
    def chord_length(self) -> float:
        """l_E, the aircraft-to-payload distance [m]."""
        return self.equilibrium.chord_length

    @property
    def speed(self) -> float:
        """The matched tow speed [m/s]."""
        return self.equilibrium.speed


def match_equilibrium(case: Case, speed: float | None = None) -> MatchPoint:
    """p2 and p1E from the multi-link static equilibrium at ``speed``.

    Memoised on the (immutable) case: an optimisation loop running the improved model of
    one case matches it once."""
    return _match_equilibrium(case, None if speed is None else float(speed))


@functools.lru_cache(maxsize=128)
def _match_equilibrium(case: Case, speed: float | None) -> MatchPoint:
    eq = multi_link_equilibrium(case, speed)
    return MatchPoint(
        p2=p2_from_equilibrium(eq.chord_length, case.cable.length),
        p1e=p1_equilibrium(case, eq.theta, eq.chord_length, eq.speed), equilibrium=eq)


def improved_system(case: Case, point: MatchPoint | None = None,
                    k1: float | None = None, k2: float | None = None) -> SingleLinkSystem:
    """The improved simple model: ``l = l_E`` (eq. 11) and p1 from eq. 21, its own thetadot."""
    mp = point or match_equilibrium(case)
    law = EmpiricalP1(mp.p1e, case.matching.k1 if k1 is None else k1,
                      case.matching.k2 if k2 is None else k2)
    return SingleLinkSystem(case, p1=law, p2=mp.p2, name="improved")


def exact_p1_history(case: Case, multi: Result) -> tuple[FloatArray, ChordRates]:
    """Eq. 12 along a multi-link run, from its exact tip velocities and accelerations."""
    rates = chord_rates(multi["tip_behind"], multi["tip_below"], multi["tip_behind_rate"],
                        multi["tip_below_rate"], multi["tip_behind_acceleration"],
                        multi["tip_below_acceleration"])
    p1 = exact_p1(case, rates, multi["speed"], multi["aircraft_acceleration"])
    return p1, rates


def exact_system(case: Case, multi: Result) -> SingleLinkSystem:
    """The exact replay: ``l(t) = l_E(t)`` and ``C_d (1 + p1(t))`` from a multi-link run.

    Raises :class:`~towcable.case.errors.OperatingPointError` where eq. 12 is undefined (its
    drag term A, eq. 13, vanishes: no payload drag, or a chord at rest in still air).
    """
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        p1, rates = exact_p1_history(case, multi)
    bad = np.flatnonzero(~np.isfinite(p1))
    if bad.size:
        raise OperatingPointError(
            f"eq. 12 is undefined at t = {multi.t[bad[0]]:.4g} s (its drag term A, eq. 13, "
            "vanishes); the exact replay needs payload drag")
    length = PrescribedLength(multi.t, rates.length, rates.length_rate)
    p2 = p2_from_equilibrium(float(rates.length[0]), case.cable.length)
    return SingleLinkSystem(case, p1=TabulatedP1(multi.t, p1), p2=p2, name="exact",
                            length_law=length)


def max_errors(model: Result, reference: Result, cable_length: float) -> dict[str, dict[str,
                                                                                     float]]:
    """Largest tip error against ``reference`` on common samples [m and % of length]."""
    if model.t.shape != reference.t.shape or np.max(np.abs(model.t - reference.t)) > 1e-9:
        raise InputError("the two runs were not sampled at the same times")
    dx = float(np.max(np.abs(model.tip_behind - reference.tip_behind)))
    dy = float(np.max(np.abs(model.tip_below - reference.tip_below)))
    return {"m": {"x": dx, "y": dy},
            "percent": {"x": 100 * dx / cable_length, "y": 100 * dy / cable_length}}
