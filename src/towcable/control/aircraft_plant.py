"""The tow aircraft in a linear model: thrust in place of the aircraft's acceleration
(``linearize --aircraft``, docs/aircraft.md).

A model's pieces (:class:`~towcable.control.linearize.ModelPieces`) give the cable's pull
on the aircraft from the state.  With the aircraft a point mass in level flight
(:mod:`towcable.kernels.aircraft`) and its thrust behind a first-order engine lag, the
coupled model is

``(m + m_r) dV/dt = T - D(V, P_down) - P_behind``,
``dT/dt = (T_trim + dT_c - T) / tau``,

with ``m_r`` the cable mass that rides with the aircraft, ``D = q S (C_D0 + k C_L^2)``,
``C_L = (m g + P_down) / (q S)``, and the cable's own equations driven by that ``dV/dt``.
The link's tension of a simple model depends on the aircraft's acceleration (the
payload's radial equation), so ``dV/dt`` is the fixed point of that equation, reached by
iteration (a contraction by the lumped mass over the aircraft's: twelve steps take it to
round-off, in complex arithmetic too).  The inputs are the thrust command's deviation
from the trim ``dT_c`` [N] and the reel acceleration; the states gain ``thrust`` [N].  The
aircraft's own drag does not see the gusts (they reach it through the cable).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.control.linearize import ModelPieces

#: The inputs of a linear model with the aircraft.
AIRCRAFT_INPUTS = ("thrust", "reel_acceleration")
#: Fixed-point steps for the aircraft's acceleration.
FIXED_POINT_STEPS = 12


def with_aircraft(pieces: ModelPieces, case: Case) -> ModelPieces:
    """``pieces`` with the tow aircraft of ``case.aircraft`` in the loop (module
    docstring), trimmed at the pieces' steady tow.

    Raises
    ------
    InputError
        Without ``[aircraft]``, or for pieces that give no pull.
    """
    a = case.aircraft
    if a is None:
        raise InputError("linearize --aircraft needs an [aircraft] section")
    pull = pieces.pull
    if pull is None:
        raise InputError("this model gives no cable pull on the aircraft")
    g, rho = case.environment.gravity, case.environment.air_density
    speed = pieces.states.index("speed")
    mass = a.mass + pieces.riding_mass

    def drag(v: Any, down: Any) -> Any:
        q = 0.5 * rho * v * v
        cl = (a.mass * g + down) / (q * a.wing_area)
        return q * a.wing_area * (a.zero_lift_drag_coefficient + a.induced_drag_factor * cl * cl)

    def acceleration(x: Any, thrust: Any, reel: Any) -> Any:
        u1 = 0.0 * thrust
        for _ in range(FIXED_POINT_STEPS):
            behind, down = pull(x, np.array([u1, reel]))
            u1 = (thrust - drag(x[speed], down) - behind) / mass
        return u1

    x0 = pieces.x0
    zero = np.zeros(2)
    behind0, down0 = pull(x0, zero)
    trim = float(np.real(drag(x0[speed], down0) + behind0))
    tau = a.thrust_time_constant

    def field(xc: Any, w: Any, gust: Any = None) -> Any:
        x, thrust = xc[:-1], xc[-1]
        u1 = acceleration(x, thrust, w[1])
        rates = pieces.field(x, np.array([u1, w[1]]), gust)  # type: ignore[call-arg]
        return np.concatenate([rates, [(trim + w[0] - thrust) / tau]])

    def tension(xc: Any, w: Any, gust: Any) -> Any:
        x = xc[:-1]
        return pieces.tension(x, np.array([acceleration(x, xc[-1], w[1]), w[1]]), gust)

    x0_c = np.append(x0, trim)
    return replace(
        pieces, field=field, positions=lambda xc: pieces.positions(xc[:-1]),
        gusts=lambda xc, gust: field(xc, np.zeros(2, dtype=xc.dtype), gust),
        tension=tension, x0=x0_c, point=replace(pieces.point, state=x0_c),
        states=(*pieces.states, "thrust"), pull=None)
