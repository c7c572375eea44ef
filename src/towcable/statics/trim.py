"""The tow aircraft trimmed at a steady tow, straight or on the steady orbit: the cable's
pull on it, its lift, drag, bank, thrust and power (docs/aircraft.md; the point mass of
:mod:`towcable.kernels.aircraft`).

The cable's pull is what the model's cable applies to the aircraft at rest:

* the cable (``multi``): the top element's tension along it, the half of that element's
  mass that rides with the aircraft, and (with drag at element midpoints, the default)
  the half of that element's drag assigned to its upper end;
* a single link (``single``, ``improved``, ``calibrated``): the link's tension, whose
  components are the lumped drag ``M g tan(theta)`` behind and the lumped weight ``M g``
  down (``M = m_p + mu l``), plus the cable's weight the link does not carry,
  ``(w L - mu l) g``, riding with the aircraft (:func:`cable_pull`).  With the aircraft
  on a straight tow a simple model pulls instead with its payload's own tension plus the
  matched pull (:mod:`towcable.matching.pull`), so that it trims the aircraft as the
  cable does (``trim(..., matched=)``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError, OperatingPointError
from towcable.kernels.aircraft import level_flight
from towcable.kernels.drag import cable_drag, crossflow_drag
from towcable.kernels.multi_link import MIDPOINT
from towcable.statics.equilibria import Equilibrium
from towcable.statics.orbit import OrbitEquilibrium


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
    cable_pull_outward: float = 0.0  # [N], away from the turn's centre (0 straight)
    bank_deg: float = 0.0  # positive into a left turn
    #: the matched pull in the cable's pull (a simple model on a straight tow) [N]
    matched_pull_behind: float = 0.0
    matched_pull_down: float = 0.0

    @property
    def power(self) -> float:
        """The thrust's power ``T V`` [W]."""
        return self.thrust * self.speed

    def to_dict(self) -> dict[str, Any]:
        """``equilibrium --json``'s trim keys."""
        return {"thrust_N": self.thrust, "aircraft_drag_N": self.aircraft_drag,
                "cable_pull_behind_N": self.cable_pull_behind,
                "cable_pull_down_N": self.cable_pull_down, "power_W": self.power,
                "lift_N": self.lift, "lift_coefficient": self.lift_coefficient,
                "cable_pull_outward_N": self.cable_pull_outward, "bank_deg": self.bank_deg,
                "matched_pull_behind_N": self.matched_pull_behind,
                "matched_pull_down_N": self.matched_pull_down}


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


def orbit_pull(case: Case, orbit: OrbitEquilibrium) -> tuple[float, float, float]:
    """``(behind, down, outward)`` [N]: the pull on the aircraft of a steady orbit's
    cable (or pendulum), in the heading frame; outward is away from the turn's centre.

    As on the plane, plus the centripetal force of the mass that rides with the aircraft
    (it turns with it): for the cable the top element's tension along it, its half mass
    (weight and centripetal force) and its half drag at the midpoint's velocity in the
    turn, ``omega z x (r - c)``; for a pendulum its link's tension and the cable mass the
    link does not carry."""
    g = case.environment.gravity
    w = case.cable.mass_per_length
    omega, radius = orbit.turn_rate, orbit.turn_radius
    top = orbit.positions[1] - orbit.positions[0]
    stretched = float(np.linalg.norm(top))
    t = top / stretched
    force = orbit.tensions[0] * t
    if orbit.model == "multi":
        c = CableConstants.from_params(case)
        riding = 0.5 * w * orbit.unstrained[0]
        if c.evaluation == MIDPOINT:
            mid = 0.5 * top
            vx, vy = orbit.speed - omega * mid[1], omega * mid[0]  # omega R = V
            drag = cable_drag(vx, vy, 0.0, t[0], t[1], t[2], stretched, c.air_density,
                              c.diameter, c.cn, c.ct, c.magnitude)
            force = force + 0.5 * np.asarray(drag)
    else:
        riding = w * case.cable.length - case.lumped_mass_per_length * stretched
    # its weight, and the inward force that keeps it on the aircraft's circle, reversed
    # (a straight tow is an orbit of infinite radius: no centripetal force)
    inward = omega * omega * radius if math.isfinite(radius) else 0.0
    force = force + riding * np.array([0.0, -inward, -g])
    outward = -math.copysign(1.0, radius)
    return float(-force[0]), float(-force[2]), float(outward * force[1])


#: A simple model's matched pull at a speed [m/s], ``(behind, down)`` [N] added to its
#: payload's tension (:func:`payload_pull`) on a straight tow, or ``(behind, down,
#: outward)`` [N] added to its link's tension on an orbit
#: (:class:`~towcable.matching.pull.TurnPullCorrection`).
Matched = Callable[[float], tuple[float, ...]]


def _pull_and_turn(case: Case, eq: Equilibrium | OrbitEquilibrium,
                   matched: Matched | None = None) -> tuple[float, float, float, float]:
    """``(behind, down, outward, turn rate)``: the pull of ``eq``'s cable (with the
    ``matched`` pull on a straight tow) and the turn the aircraft flies (0 outward and 0
    turn on a straight tow)."""
    if isinstance(eq, OrbitEquilibrium):
        behind, down, outward = orbit_pull(case, eq)
        if matched is not None:
            extra = matched(eq.speed)
            behind, down, outward = behind + extra[0], down + extra[1], outward + extra[2]
        return behind, down, outward, eq.turn_rate
    if matched is None:
        behind, down = cable_pull(case, eq)
        return behind, down, 0.0, 0.0
    behind, down = payload_pull(case, eq.speed, eq.theta, eq.chord_length)
    extra = matched(eq.speed)
    return behind + extra[0], down + extra[1], 0.0, 0.0


def payload_pull(case: Case, speed: float, theta: float, model_length: float
                 ) -> tuple[float, float]:
    """``S_p (sin(theta), cos(theta))`` [N]: the payload's own tension along a link at
    rest at ``theta`` [rad] with the model's length ``model_length`` [m], ``S_p = D V^2
    sin(theta) + M g cos(theta)`` with the payload's drag ``D`` alone and ``M = m_p + mu
    l`` (what a simple model's link carries of the pull, :mod:`towcable.matching.pull`)."""
    g, mu = case.environment.gravity, case.lumped_mass_per_length
    drag = CableConstants.from_params(case).payload_drag  # 0.5 rho A C_d
    lumped = case.payload.mass + mu * model_length
    tension = drag * speed * speed * math.sin(theta) + lumped * g * math.cos(theta)
    return tension * math.sin(theta), tension * math.cos(theta)


def trim(case: Case, eq: Equilibrium | OrbitEquilibrium,
         holdable: Callable[[], tuple[float, float] | None] | None = None,
         matched: Matched | None = None) -> Trim:
    """The aircraft of ``case.aircraft`` trimmed at ``eq``'s steady tow: straight, or the
    steady orbit (banked into the turn); ``matched``: a simple model's matched pull.

    Raises
    ------
    InputError
        When the thrust it needs is outside ``aircraft.thrust`` or the lift coefficient
        above ``aircraft.max_lift_coefficient`` (``holdable()``, if given, names the
        speeds the aircraft can hold with this cable), or the bank is beyond
        ``aircraft.bank_limit``.
    """
    a = case.aircraft
    if a is None:
        raise InputError("the trim needs an [aircraft] section")
    behind, down, outward, turn = _pull_and_turn(case, eq, matched)
    thrust, drag, lift, cl, bank = level_flight(
        a.mass, case.environment.gravity, case.environment.air_density, a.wing_area,
        a.zero_lift_drag_coefficient, a.induced_drag_factor, eq.speed, behind, down,
        outward, turn)
    if cl > a.max_lift_coefficient:
        where = holdable() if holdable is not None else None
        hold = ("it can hold no steady tow with this cable" if where is None else
                f"with this cable it can hold {where[0]:.1f}-{where[1]:.1f} m/s")
        raise InputError(f"aircraft.max_lift_coefficient = {a.max_lift_coefficient:g}: the "
                         f"steady tow at {eq.speed:g} m/s needs C_L = {cl:.3g}, so the wing "
                         f"stalls; {hold}")
    if abs(math.degrees(bank)) > a.bank_limit:
        raise InputError(f"aircraft.bank_limit = {a.bank_limit:g} deg: the steady orbit "
                         f"at {eq.speed:g} m/s needs a bank of "
                         f"{abs(math.degrees(bank)):.1f} deg")
    low, high = a.thrust
    if not low <= thrust <= high:
        where = holdable() if holdable is not None else None
        hold = ("it can hold no steady tow with this cable" if where is None else
                f"with this cable it can hold {where[0]:.1f}-{where[1]:.1f} m/s")
        raise InputError(f"aircraft.thrust = [{low:g}, {high:g}] N: the steady tow at "
                         f"{eq.speed:g} m/s needs {thrust:.0f} N; {hold}")
    extra = matched(eq.speed) if matched is not None else (0.0, 0.0)
    return Trim(eq.speed, thrust, drag, lift, cl, behind, down, outward, math.degrees(bank),
                extra[0], extra[1])


def holdable_speeds(case: Case, at: Callable[[float], Equilibrium | OrbitEquilibrium],
                    speeds: tuple[float, ...], matched: Matched | None = None
                    ) -> tuple[float, float] | None:
    """The lowest and highest of ``speeds`` at which the trimmed thrust is within
    ``aircraft.thrust`` and the wing does not stall (``at(speed)``: the model's
    equilibrium there; a speed where it has none is skipped)."""
    a = case.aircraft
    assert a is not None
    inside = []
    for v in speeds:
        try:
            eq = at(v)
        except (InputError, ValueError, OperatingPointError):
            continue
        behind, down, outward, turn = _pull_and_turn(case, eq, matched)
        thrust, _, _, cl, _ = level_flight(a.mass, case.environment.gravity,
                                           case.environment.air_density, a.wing_area,
                                           a.zero_lift_drag_coefficient,
                                           a.induced_drag_factor, v, behind, down, outward,
                                           turn)
        if a.thrust[0] <= thrust <= a.thrust[1] and cl <= a.max_lift_coefficient:
            inside.append(v)
    return (min(inside), max(inside)) if inside else None
