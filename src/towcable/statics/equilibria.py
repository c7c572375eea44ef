"""Steady tow at constant speed: the operating point of each model.

* single-link: eqs. 7-8, analytic;
* multi-link: the exact discrete static shape (:mod:`towcable.statics.shape`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.kernels import single_link as sl
from towcable.statics.shape import StaticShape, static_shape

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Equilibrium:
    """Where the tip sits at a steady tow speed [SI].

    ``chord_length`` is the aircraft-to-tip distance (``l_e`` of eq. 8, ``l_E`` of
    eq. 15) and ``theta`` its angle from the downward vertical [rad].
    """

    model: str
    speed: float
    theta: float
    tip_behind: float
    tip_below: float
    chord_length: float
    shape: StaticShape | None = None

    @property
    def theta_deg(self) -> float:
        """The cable angle from the vertical [deg]."""
        return math.degrees(self.theta)

    def to_dict(self) -> dict[str, Any]:
        """The CLI's JSON keys."""
        out: dict[str, Any] = {
            "model": self.model,
            "speed_m_s": self.speed,
            "theta_deg": self.theta_deg,
            "tip_behind_m": self.tip_behind,
            "tip_below_m": self.tip_below,
            "chord_length_m": self.chord_length,
        }
        if self.shape is not None:
            out["top_tension_N"] = self.shape.top_tension
            out["nodes_behind_m"] = [float(v) + 0.0 for v in -self.shape.node_x]
            out["nodes_below_m"] = [float(v) + 0.0 for v in -self.shape.node_z]
        return out


def single_link_equilibrium(case: Case, speed: float | None = None, p1: float = 0.0,
                            p2: float = 0.0, model: str = "single") -> Equilibrium:
    """Eqs. 7-8 for the (possibly adjusted) single-link model."""
    u = case.tow.speed if speed is None else speed
    length = case.cable.length * (1.0 + p2)
    drag = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient * (1.0 + p1)
    theta = sl.equilibrium_angle(u, length, case.environment.gravity, drag, case.payload.mass,
                                 case.lumped_mass_per_length)
    return Equilibrium(model, u, theta, length * math.sin(theta), length * math.cos(theta),
                       length)


def multi_link_equilibrium(case: Case, speed: float | None = None) -> Equilibrium:
    """The exact static shape of the discrete cable with equal elements ``L / n``."""
    u = case.tow.speed if speed is None else speed
    n = case.cable.elements
    shape = static_shape(CableConstants.from_params(case), np.full(n, case.cable.length / n), u)
    return Equilibrium("multi", u, shape.theta, shape.tip_behind, shape.tip_below,
                       shape.chord_length, shape)
