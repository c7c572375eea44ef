"""The tow aircraft trimmed at a steady straight tow: the cable's pull on it, its lift,
drag, thrust and power (docs/aircraft.md; the point mass of
:mod:`towcable.kernels.aircraft`).

The cable's pull is what the model's cable applies to the aircraft at rest:

* the cable (``multi``): the top element's tension along it, the half of that element's
  mass that rides with the aircraft, and (with drag at element midpoints, the default)
  the half of that element's drag assigned to its upper end;
* a single link (``single``, ``improved``, ``calibrated``): the link's tension, whose
  components are the lumped drag ``M g tan(theta)`` behind and the lumped weight ``M g``
  down (``M = m_p + mu l``), plus the cable's weight the link does not carry,
  ``(w L - mu l) g``, riding with the aircraft.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError
from towcable.kernels.aircraft import level_flight
from towcable.kernels.drag import crossflow_drag
from towcable.kernels.multi_link import MIDPOINT
from towcable.statics.equilibria import Equilibrium


@dataclass(frozen=True)
class Trim:
    """The aircraft's trimmed level flight at a steady tow [SI]."""

    speed: float  # [m/s]
    thrust: float  # [N]
    aircraft_drag: float  # [N]
    lift: float  # [N]
    lift_coefficient: float
    cable_pull_behind: float  # [N], the cable's pull on the aircraft along the track
    cable_pull_down: float  # [N]

    @property
    def power(self) -> float:
        """The thrust's power ``T V`` [W]."""
        return self.thrust * self.speed

    def to_dict(self) -> dict[str, Any]:
        """``equilibrium --json``'s trim keys."""
        return {"thrust_N": self.thrust, "aircraft_drag_N": self.aircraft_drag,
                "cable_pull_behind_N": self.cable_pull_behind,
                "cable_pull_down_N": self.cable_pull_down, "power_W": self.power,
                "lift_N": self.lift, "lift_coefficient": self.lift_coefficient}


def cable_pull(case: Case, eq: Equilibrium) -> tuple[float, float]:
    """``(behind, down)`` [N]: the pull of ``eq``'s cable on the aircraft (module
    docstring)."""
    g = case.environment.gravity
    w = case.cable.mass_per_length
    if eq.shape is not None:
        shape = eq.shape
        c = CableConstants.from_params(case)
        dx, dz = shape.node_x[1] - shape.node_x[0], shape.node_z[1] - shape.node_z[0]
        stretched = math.hypot(dx, dz)
        tx, tz = dx / stretched, dz / stretched
        fx = shape.tensions[0] * tx
        fz = shape.tensions[0] * tz - 0.5 * w * shape.unstrained[0] * g
        if c.evaluation == MIDPOINT:
            drag_x, drag_z = crossflow_drag(eq.speed, 0.0, tx, tz, stretched,
                                            c.air_density, c.diameter, c.cn, c.ct,
                                            c.magnitude)
            fx += 0.5 * drag_x
            fz += 0.5 * drag_z
        return -fx, -fz
    mu = case.lumped_mass_per_length
    lumped = case.payload.mass + mu * eq.chord_length
    behind = lumped * g * math.tan(eq.theta)
    down = lumped * g + (w * case.cable.length - mu * eq.chord_length) * g
    return behind, down


def trim(case: Case, eq: Equilibrium,
         holdable: Callable[[], tuple[float, float] | None] | None = None) -> Trim:
    """The aircraft of ``case.aircraft`` trimmed at ``eq``'s steady straight tow.

    Raises
    ------
    InputError
        When the thrust it needs is outside ``aircraft.thrust``; ``holdable()``, if given,
        names the speeds the aircraft can hold with this cable.
    """
    a = case.aircraft
    if a is None:
        raise InputError("the trim needs an [aircraft] section")
    behind, down = cable_pull(case, eq)
    thrust, drag, lift, cl, _ = level_flight(
        a.mass, case.environment.gravity, case.environment.air_density, a.wing_area,
        a.zero_lift_drag_coefficient, a.induced_drag_factor, eq.speed, behind, down)
    low, high = a.thrust
    if not low <= thrust <= high:
        where = holdable() if holdable is not None else None
        hold = ("it can hold no steady tow with this cable" if where is None else
                f"with this cable it can hold {where[0]:.1f}-{where[1]:.1f} m/s")
        raise InputError(f"aircraft.thrust = [{low:g}, {high:g}] N: the steady tow at "
                         f"{eq.speed:g} m/s needs {thrust:.0f} N; {hold}")
    return Trim(eq.speed, thrust, drag, lift, cl, behind, down)


def holdable_speeds(case: Case, at: Callable[[float], Equilibrium],
                    speeds: tuple[float, ...]) -> tuple[float, float] | None:
    """The lowest and highest of ``speeds`` at which the trimmed thrust is within
    ``aircraft.thrust`` (``at(speed)``: the model's equilibrium there; a speed where it
    has none is skipped)."""
    a = case.aircraft
    assert a is not None
    inside = []
    for v in speeds:
        try:
            eq = at(v)
        except (InputError, ValueError):
            continue
        behind, down = cable_pull(case, eq)
        thrust = level_flight(a.mass, case.environment.gravity,
                              case.environment.air_density, a.wing_area,
                              a.zero_lift_drag_coefficient, a.induced_drag_factor, v,
                              behind, down)[0]
        if a.thrust[0] <= thrust <= a.thrust[1]:
            inside.append(v)
    return (min(inside), max(inside)) if inside else None
