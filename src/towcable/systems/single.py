"""The single-link model of a case (eqs. 1-6) with the adjustments of eqs. 9-10.

``p1`` may be a constant or vary with time and state (a :class:`P1Law`); ``p2`` scales
the cable length, ``l = L (1 + p2)``, and with it the reel acceleration, so that eq. 10
holds at all times.  The run starts from the analytic equilibrium (eq. 7) of the adjusted
model at the initial speed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicHermiteSpline
from scipy.sparse import csr_matrix

from towcable.case import Case
from towcable.maneuver import InputProfile
from towcable.models import single_link as sl

FloatArray = NDArray[np.float64]

STATE_NAMES = ("x", "xdot", "theta", "thetadot", "l", "ldot")


class P1Law(Protocol):
    """The payload drag adjustment p1 (eq. 9) as a function of time and state."""

    def __call__(self, t: float, q: FloatArray) -> float: ...


@dataclass(frozen=True)
class ConstantP1:
    """p1 held constant (0 for the unadjusted model)."""

    value: float = 0.0

    def __call__(self, t: float, q: FloatArray) -> float:
        return self.value


@dataclass(frozen=True)
class EmpiricalP1:
    """Eq. 21: ``p1 = p1E + l / (K1 + K2 / l) * thetadot`` with the model's own state."""

    p1e: float
    k1: float
    k2: float

    def __call__(self, t: float, q: FloatArray) -> float:
        length = q[4]
        return self.p1e + length / (self.k1 + self.k2 / length) * q[3]


@dataclass(frozen=True)
class TabulatedP1:
    """p1(t) replayed from samples (linear interpolation), e.g. eq. 12 on a multi-link run."""

    t: FloatArray
    p1: FloatArray

    def __call__(self, t: float, q: FloatArray) -> float:
        return float(np.interp(t, self.t, self.p1))


@dataclass(frozen=True)
class PrescribedLength:
    """A cable length imposed over time (the exact replay's ``l_E(t)``), as a C1 cubic
    Hermite spline through samples of ``l`` and ``ldot`` [s, m, m/s]."""

    t: FloatArray
    length: FloatArray
    length_rate: FloatArray
    spline: CubicHermiteSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "spline", CubicHermiteSpline(self.t, self.length,
                                                              self.length_rate))

    def __call__(self, t: float | FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(l, ldot, lddot)`` at ``t``."""
        s = self.spline
        return s(t), s(t, 1), s(t, 2)


@dataclass(frozen=True)
class SingleLinkSystem:
    """The paper's simple model for one case."""

    case: Case
    p1: P1Law = field(default_factory=ConstantP1)
    p2: float = 0.0
    name: str = "single"
    default_method: str = "DOP853"
    prescribed_length: PrescribedLength | None = None  # overrides L (1 + p2) and the reel
    theta0: float | None = None  # start here instead of at the equilibrium [rad]
    thetadot0: float = 0.0  # [rad/s]

    # Derived once; not part of the identity.
    profile: InputProfile = field(init=False, repr=False, compare=False)
    _base_drag: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = self.case
        object.__setattr__(self, "profile", c.profile())
        drag = 0.5 * c.environment.air_density * c.payload.drag_area * c.payload.drag_coefficient
        object.__setattr__(self, "_base_drag", drag)

    @property
    def length_scale(self) -> float:
        return 1.0 + self.p2

    def initial_state(self) -> FloatArray:
        c = self.case
        length = c.cable.length * self.length_scale
        q = np.array([0.0, c.tow.speed, 0.0, 0.0, length, 0.0])
        if self.prescribed_length is not None:
            q[4], q[5], _ = (float(v) for v in self.prescribed_length(0.0))
        q[3] = self.thetadot0
        if self.theta0 is not None:
            q[2] = self.theta0
            return q
        p1 = self.p1(0.0, q)
        q[2] = sl.equilibrium_angle(
            c.tow.speed, length, c.environment.gravity, self._base_drag * (1.0 + p1),
            c.payload.mass, c.cable.mass_per_length,
        )
        return q

    def max_step(self) -> float:
        # An explicit method stepping past its stability bound on the swing mode lets
        # round-off grow until the error estimate notices; 1/20 of the pendulum period
        # keeps h * omega < 0.32.
        c = self.case
        period = 2 * math.pi * math.sqrt(c.cable.length * self.length_scale
                                         / max(c.environment.gravity, 1e-9))
        return period / 20.0

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        c = self.case
        u1 = float(self.profile.aircraft_acceleration(t))
        if self.prescribed_length is None:
            u2 = float(self.profile.reel_acceleration(t)) * self.length_scale
        else:
            length, rate, accel = self.prescribed_length(t)
            y = y.copy()
            y[4], y[5], u2 = float(length), float(rate), float(accel)
        drag = self._base_drag * (1.0 + self.p1(t, y))
        return sl.rhs(y, u1, u2, c.environment.gravity, drag, c.payload.mass,
                      c.cable.mass_per_length)

    def jacobian_sparsity(self) -> csr_matrix | None:
        return None

    def banded(self) -> tuple[int, int] | None:
        return None

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        if self.prescribed_length is not None:
            y = y.copy()
            y[4], y[5], _ = self.prescribed_length(t)
        theta, thetadot, length, ldot = y[2], y[3], y[4], y[5]
        dy = np.column_stack([self.rhs(float(ti), y[:, i]) for i, ti in enumerate(t)])
        thetadd, lddot = dy[3], dy[5]
        s, c = np.sin(theta), np.cos(theta)
        behind, below = sl.tip_position(theta, length)
        p1 = np.array([self.p1(float(ti), y[:, i]) for i, ti in enumerate(t)])
        return {
            "tip_behind": behind,
            "tip_below": below,
            "tip_behind_rate": ldot * s + length * thetadot * c,
            "tip_below_rate": ldot * c - length * thetadot * s,
            "tip_behind_acceleration": lddot * s + 2 * ldot * thetadot * c
            + length * (thetadd * c - thetadot**2 * s),
            "tip_below_acceleration": lddot * c - 2 * ldot * thetadot * s
            - length * (thetadd * s + thetadot**2 * c),
            "theta": theta,
            "theta_rate": thetadot,
            "chord_length": length,
            "cable_length": length,
            "speed": y[1],
            "aircraft_acceleration": self.profile.aircraft_acceleration(t),
            "reel_acceleration": self.profile.reel_acceleration(t),
            "p1": p1,
        }

    def next_rebuild(self, t: float) -> float:
        return math.inf

    def rebuild(self, t: float, y: FloatArray) -> tuple[SingleLinkSystem, FloatArray]:
        return self, y

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        return ""
