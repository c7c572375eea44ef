"""The tow aircraft in the loop of a circle's linear model (``linearize --aircraft`` on a
circle, docs/aircraft.md).

The plant of :mod:`towcable.control.aircraft_turn` under held commands, linearised about
its trimmed steady orbit in the turning frame: the model's states (as
:func:`~towcable.control.turning.linearize_orbit`'s), then the thrust [N] and the bank
[rad].  The inputs are the thrust command's and the bank command's deviations from the
trim [N, rad] and the reel acceleration [m/s^2]; the turn rate is no longer an input but
the lateral balance's at the bank.  The outputs are the orbit's (the tip behind, below
and to the right, the deployed length, the top tension) and the airspeed and turn rate.
The heading and the ground track, which feed nothing back, are left out.  Derivatives by
central differences of the plant's right-hand side
(:func:`~towcable.control.linear_model.central_jacobian`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.control.aircraft_turn import BANK, EXTRA_STATES, THRUST, AircraftTurn
from towcable.control.linear_model import LinearModel, OperatingPoint, central_jacobian

FloatArray = NDArray[np.float64]

#: The inputs of a circle's linear model with the aircraft.
ORBIT_AIRCRAFT_INPUTS = ("thrust", "reel_acceleration", "bank")
#: Its outputs.
ORBIT_AIRCRAFT_OUTPUTS = ("tip_behind", "tip_below", "cable_length", "tip_lateral",
                          "top_tension", "speed", "turn_rate")


def linearize_aircraft_orbit(case: Case, model: str = "multi", parameters: Any = None,
                             name: str | None = None) -> LinearModel:
    """The linear model of ``model`` with the case's aircraft about its trimmed orbit
    (module docstring); ``parameters``: a turn calibration's pendulum.

    Raises
    ------
    InputError
        Without ``[aircraft]``, off a circle, or with wind or turbulence.
    """
    plant = AircraftTurn(case, model, parameters, name=name or model)
    y0 = plant.initial_state()
    n = y0.size - EXTRA_STATES
    kept = [*range(n), y0.size + THRUST, y0.size + BANK]
    rest = np.array([plant.trim, 0.0, plant.trim_bank])

    def full(x: FloatArray) -> FloatArray:
        y = y0.copy()
        y[kept] = x
        return y

    def field(x: Any, v: Any) -> Any:
        u = rest + np.asarray(v, dtype=float)
        return plant.rates(full(np.asarray(x, dtype=float)), u[0], u[1], u[2])[kept]

    def outputs(x: Any, v: Any = None) -> Any:
        y = full(np.asarray(x, dtype=float))
        forces = plant.balance(y, 0.0 if v is None else float(v[1]))
        state = y[:n]
        behind, below, length, lateral = plant.positions(state, forces.turn_rate)
        tension = plant.pieces.tension(state, np.array(
            [forces.acceleration, 0.0 if v is None else float(v[1]),
             forces.turn_rate - plant.orbit.turn_rate, 0.0]), None)
        return np.array([behind, below, length, lateral, float(tension),
                         state[plant.speed_index], forces.turn_rate])

    x0, u0 = y0[kept], np.zeros(3)
    a = central_jacobian(lambda x: field(x, u0), x0)
    b = central_jacobian(lambda v: field(x0, v), u0)
    c = central_jacobian(lambda x: outputs(x, u0), x0)
    d = central_jacobian(lambda v: outputs(x0, v), u0)
    states = (*plant.pieces.states, "thrust", "bank")
    eq = plant.orbit
    p = eq.payload
    point = OperatingPoint(eq.speed, case.cable.length, x0,
                           math.atan2(math.hypot(float(p[0]), float(p[1])), -float(p[2])),
                           eq.tip_behind, eq.payload_depth, eq.top_tension)
    return LinearModel(plant.name, a, b, c, d, states, ORBIT_AIRCRAFT_INPUTS,
                       ORBIT_AIRCRAFT_OUTPUTS, point, field, lambda x: outputs(x)[:4],
                       frame="turning", turn_radius=eq.turn_radius, orbit=eq)

