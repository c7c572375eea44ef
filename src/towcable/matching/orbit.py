"""The paper's matching carried to the turn: the spherical pendulum made to hang where the
cable's tip hangs on a steady orbit.

Straight tow (the paper, eqs. 11, 19, 21): ``p2`` from the chord length and ``p1E`` from
the chord angle; that fixes the in-plane balance only.  On a circle the tip also sits off
to the side, so the orbit match (:func:`orbit_match`) solves, at the multi-link orbit's
chord (length ``l_E``, angles ``theta_E`` in-plane and ``phi_E`` lateral):

* ``p2 = l_E / L - 1`` (eq. 11, unchanged);
* ``p1`` and the turn-drag fraction ``s`` so that the pendulum's steady state in the
  turning frame is exactly ``(theta_E, phi_E)``: two equations (the two tangential
  force balances of :mod:`towcable.kernels.spherical_pendulum`) in two unknowns.

Why ``s``: the lumped drag ``D (1 + p1)`` stands mostly for the cable's drag (``p1E`` is
about 3.9 for Table 1), and the cable's air velocity in a turn, ``V e_x + Omega x r``,
varies along it (``Omega x r`` is zero at the aircraft and largest at the tip); ``s``
is the effective fraction of the tip's turn-induced air velocity that the lumped drag
sees (``s = 1`` for a rigid link with a point payload).  ``p1``'s dynamic term (eq. 21,
``K1``, ``K2``) is kept as in the plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError, OperatingPointError
from towcable.kernels.single_link import eq21_gain
from towcable.matching.plane import match_equilibrium
from towcable.statics.orbit import OrbitEquilibrium, orbit_equilibrium
from towcable.systems.pendulum_3d import (
    PendulumParameters,
    SphericalPendulumSystem,
    steady_balance,
)

FloatArray = NDArray[np.float64]


def straight_match(case: Case, speed: float | None = None) -> PendulumParameters:
    """The paper's improved model (eqs. 11, 19, 21) at the straight tow, ``s = 1``."""
    point = match_equilibrium(case, speed)
    l_e = (1.0 + point.p2) * case.cable.length
    gain = eq21_gain(l_e, case.matching.k1, case.matching.k2)
    return PendulumParameters(p1=point.p1e, p1_gain=gain, p2=point.p2,
                              turn_drag_fraction=1.0)


@dataclass(frozen=True)
class OrbitMatch:
    """The pendulum matched to a steady orbit, and the orbit it was matched to."""

    parameters: PendulumParameters
    orbit: OrbitEquilibrium
    theta: float  # chord angles of the orbit [rad]
    phi: float


def chord_angles(point: FloatArray) -> tuple[float, float, float]:
    """``(theta, phi, l)`` of a tip at ``point`` (heading frame) in the pendulum's angles."""
    length = float(np.linalg.norm(point))
    return (math.atan2(-float(point[0]), -float(point[2])),
            math.asin(float(point[1]) / length), length)


def orbit_match(case: Case, turn_radius: float | None = None, speed: float | None = None,
                branch: int = 0) -> OrbitMatch:
    """``p1``, ``p2`` and ``s`` that put the pendulum's steady orbit on the cable's."""
    from scipy.optimize import fsolve

    orbit = orbit_equilibrium(case, turn_radius, speed, branch)
    theta, phi, l_e = chord_angles(orbit.payload)
    p2 = l_e / case.cable.length - 1.0
    start = straight_match(case, orbit.speed)

    def residual(unknown: FloatArray) -> FloatArray:
        trial = PendulumParameters(p1=float(unknown[0]), p2=p2,
                                   turn_drag_fraction=float(unknown[1]))
        thdd, phdd, _, _ = steady_balance(case, trial, theta, phi, orbit.speed,
                                          orbit.turn_rate)
        return np.array([thdd, phdd])

    # s is weakly determined on wide turns (it scales the small Omega x p), where fsolve
    # from the rigid link's s = 1 can stall; the cable's s lies near 0.8 (Table 1).  A
    # root with a negative lumped drag (1 + p1 <= 0) is no match.
    for s_start in (1.0, 0.8, 0.6):
        root, _, ok, message = fsolve(residual, np.array([start.p1, s_start]),
                                      full_output=True, xtol=1e-13)
        if ok == 1 and float(np.max(np.abs(residual(root)))) <= 1e-9:
            if 1.0 + float(root[0]) > 0.0:
                break
            message = f"the only root found has a negative drag (p1 = {root[0]:.4g})"
    else:
        raise OperatingPointError(f"no pendulum matches the orbit at R = {orbit.turn_radius} m"
                                  f": {message}")
    gain = eq21_gain(l_e, case.matching.k1, case.matching.k2)
    params = PendulumParameters(p1=float(root[0]), p1_gain=gain, p2=p2,
                                turn_drag_fraction=float(root[1]))
    return OrbitMatch(params, orbit, theta, phi)


def matched_system(case: Case, parameters: PendulumParameters, name: str
                   ) -> SphericalPendulumSystem:
    """The pendulum of ``case`` with ``parameters``."""
    return SphericalPendulumSystem(case, parameters, name=name)


def simple_system(case: Case, model: str) -> SphericalPendulumSystem:
    """The 3-D simple model ``single`` (the unadjusted pendulum) or ``improved`` (matched
    to the steady orbit on a circle, to the straight tow otherwise)."""
    if model == "single":
        return SphericalPendulumSystem(case)
    if model != "improved":
        raise InputError(f"model = {model!r}: the 3-D simple models are single, improved")
    params = orbit_match(case).parameters if case.tow.circling else straight_match(case)
    return SphericalPendulumSystem(case, params, name="improved")
