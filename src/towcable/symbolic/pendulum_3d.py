"""The 3-D simple model as a CasADi function, for planning turns.

State ``x = (V, theta, theta_rate, phi, phi_rate, L, L_rate, omega)``: airspeed, the
pendulum's in-plane and lateral angles and their rates, deployed length and reel speed,
and the turn rate [rad/s]; input ``u = (u1, u2, omegadot)``: aircraft and reel
acceleration [m/s^2] and the turn acceleration [rad/s^2] (a roll-rate proxy).  The
right-hand side is the compiled kernel's own functions
(:func:`~towcable.kernels.spherical_pendulum.specific_force`,
:func:`~towcable.kernels.spherical_pendulum.angular_acceleration`) evaluated on CasADi
symbols, so the equations are written once; the parameters are the pendulum's
(:class:`~towcable.systems.pendulum_3d.PendulumParameters`), e.g. turn-matched to the
target orbit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from towcable.case.case import Case
from towcable.case.wind import initial_wind_up
from towcable.kernels import spherical_pendulum as sp
from towcable.systems.pendulum_3d import PendulumParameters, kernel_constants

try:  # casadi-aware numpy functions on symbols
    ca.GlobalOptions.setNumpyMode(1)
except AttributeError:  # pragma: no cover - older casadi
    pass

STATES = ("speed", "theta", "theta_rate", "phi", "phi_rate", "cable_length", "reel_rate",
          "turn_rate")
INPUTS = ("aircraft_acceleration", "reel_acceleration", "turn_acceleration")


@dataclass(frozen=True)
class TurnModel:
    """``f(x, u)`` and the tip ``(behind, lateral, below)`` as CasADi functions."""

    name: str
    parameters: PendulumParameters
    f: Any  # ca.Function (x, u) -> dx/dt
    tip: Any  # ca.Function x -> (behind, lateral, below) [m]


def turn_model(case: Case, parameters: PendulumParameters, name: str = "improved"
               ) -> TurnModel:
    """The spherical pendulum of ``case`` with ``parameters`` (see the module
    docstring), in still air or the case's vertical wind."""
    constants = kernel_constants(case, parameters)
    wind_up = initial_wind_up(case.environment.wind)
    x = ca.SX.sym("x", len(STATES))
    u = ca.SX.sym("u", len(INPUTS))
    big_u, th, thd, ph, phd, big_l, big_ld, omega = (x[k] for k in range(len(STATES)))
    q = ca.vertcat(th, thd, ph, phd)
    thdd, phdd, _, _, _, _ = sp.tip_accelerations(q, big_u, u[0], big_l, big_ld, omega, u[2],
                                                  0.0, 0.0, wind_up, *constants)
    # the link length (a turn calibration's follows V, L and omega; not u)
    p = parameters
    length = sp.link(p.schedule_array(), p.reference_array(), p.p1, p.p1_gain, p.p2,
                     p.turn_drag_fraction, big_u, 0.0, big_l, big_ld, omega, 0.0)[3]
    dx = ca.vertcat(u[0], thd, thdd, phd, phdd, big_ld, u[1], u[2])
    ux, uy, uz = sp.direction(th, ph)
    tip = ca.vertcat(-length * ux, -length * uy, -length * uz)
    return TurnModel(name, parameters, ca.Function("f", [x, u], [dx]),
                     ca.Function("tip", [x], [tip]))


def evaluate(model: TurnModel, x: Any, u: Any) -> np.ndarray:
    """``f(x, u)`` as a numpy vector (for tests and replays)."""
    return np.array(model.f(x, u)).ravel()
