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
A simple model's pull depends on the aircraft's acceleration (the payload's radial
equation), affinely, and the induced drag on the pull down quadratically, so ``dV/dt``
solves a quadratic, in closed form
(:func:`~towcable.kernels.aircraft.pulled_acceleration`, complex arithmetic too).  The
inputs are the thrust command's deviation from the trim ``dT_c`` [N] and the reel
acceleration; the states gain ``thrust`` [N].  The aircraft's own drag does not see the
gusts (they reach it through the cable).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.control.linearize import ModelPieces
from towcable.kernels.aircraft import polar_drag, pulled_acceleration
from towcable.matching.pull import PullCorrection

#: The inputs of a linear model with the aircraft.
AIRCRAFT_INPUTS = ("thrust", "reel_acceleration")


@dataclass(frozen=True)
class AircraftDynamics:
    """The aircraft's point mass on a model's pieces: its drag, its acceleration from
    the thrust and the cable's pull (the fixed point of module docstring), its trim."""

    pieces: ModelPieces
    case: Case
    #: a simple model's matched pull (:mod:`towcable.matching.pull`), added to its link's
    correction: PullCorrection | None = None
    speed_index: int = field(init=False)
    mass: float = field(init=False)  # the aircraft and the cable mass riding with it [kg]
    trim: float = field(init=False)  # the trimmed thrust at the pieces' steady tow [N]

    def __post_init__(self) -> None:
        a = self.case.aircraft
        if a is None:
            raise InputError("the aircraft in the loop needs an [aircraft] section")
        if self.pieces.pull is None:
            raise InputError("this model gives no cable pull on the aircraft")
        object.__setattr__(self, "speed_index", self.pieces.states.index("speed"))
        object.__setattr__(self, "mass", a.mass + self.pieces.riding_mass)
        x0 = self.pieces.x0
        behind, down = self.pull(x0, np.zeros(2))
        object.__setattr__(self, "trim", float(np.real(self.drag(x0[self.speed_index],
                                                                 down) + behind)))

    def drag(self, speed: Any, down: Any) -> Any:
        """The aircraft's drag [N] at ``speed`` with the cable pulling ``down`` [N]."""
        a = self.case.aircraft
        assert a is not None
        env = self.case.environment
        return polar_drag(env.air_density, a.wing_area, a.zero_lift_drag_coefficient,
                          a.induced_drag_factor, speed, a.mass * env.gravity + down)

    def pull(self, x: Any, u: Any) -> Any:
        """The cable's pull ``(behind, down)`` [N] on the aircraft at ``(x, u)``: the
        model's, with the matched pull at the state's speed and deployed length."""
        assert self.pieces.pull is not None
        fast = self.pieces.fast_pull
        behind, down = (fast(x, u) if fast is not None and not np.iscomplexobj(x)
                        else self.pieces.pull(x, u))
        if self.correction is None:
            return np.array([behind, down])
        extra = self.correction(x[self.speed_index], self.pieces.positions(x)[2])
        return np.array([behind + extra[0], down + extra[1]])

    def acceleration(self, x: Any, thrust: Any, reel: Any) -> Any:
        """``dV/dt`` [m/s^2]: the aircraft's momentum balance solved in closed form
        (:func:`~towcable.kernels.aircraft.pulled_acceleration`; the pull is affine in the
        acceleration, so two evaluations give it exactly)."""
        a = self.case.aircraft
        assert a is not None
        env = self.case.environment
        behind, down = self.pull(x, np.array([0.0 * thrust, reel]))
        behind_rate = down_rate = 0.0 * thrust
        if self.pieces.pull_reads_acceleration:
            moved = self.pull(x, np.array([1.0 + 0.0 * thrust, reel]))
            behind_rate, down_rate = moved[0] - behind, moved[1] - down
        return pulled_acceleration(self.mass, a.mass * env.gravity, env.air_density,
                                   a.wing_area, a.zero_lift_drag_coefficient,
                                   a.induced_drag_factor, x[self.speed_index], thrust, down,
                                   down_rate, behind, behind_rate)

    def forces(self, x: Any, thrust: Any, reel: Any) -> tuple[Any, Any, Any, Any]:
        """``(dV/dt, aircraft drag, cable pull behind, cable pull down)`` at the state."""
        u1 = self.acceleration(x, thrust, reel)
        behind, down = self.pull(x, np.array([u1, reel]))
        return u1, self.drag(x[self.speed_index], down), behind, down


def with_aircraft(pieces: ModelPieces, case: Case,
                  correction: PullCorrection | None = None) -> ModelPieces:
    """``pieces`` with the tow aircraft of ``case.aircraft`` in the loop (module
    docstring), trimmed at the pieces' steady tow; ``correction``: a simple model's
    matched pull.

    Raises
    ------
    InputError
        Without ``[aircraft]``, or for pieces that give no pull.
    """
    dynamics = AircraftDynamics(pieces, case, correction)
    assert case.aircraft is not None
    trim, tau = dynamics.trim, case.aircraft.thrust_time_constant

    def field(xc: Any, w: Any, gust: Any = None) -> Any:
        x, thrust = xc[:-1], xc[-1]
        u1 = dynamics.acceleration(x, thrust, w[1])
        rates = pieces.field(x, np.array([u1, w[1]]), gust)  # type: ignore[call-arg]
        return np.concatenate([rates, [(trim + w[0] - thrust) / tau]])

    def tension(xc: Any, w: Any, gust: Any) -> Any:
        x = xc[:-1]
        return pieces.tension(x, np.array([dynamics.acceleration(x, xc[-1], w[1]), w[1]]),
                              gust)

    x0 = pieces.x0
    x0_c = np.append(x0, trim)
    return replace(
        pieces, field=field, positions=lambda xc: pieces.positions(xc[:-1]),
        gusts=lambda xc, gust: field(xc, np.zeros(2, dtype=xc.dtype), gust),
        tension=tension, x0=x0_c, point=replace(pieces.point, state=x0_c),
        states=(*pieces.states, "thrust"), pull=None)
