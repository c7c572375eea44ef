"""The tow aircraft's autopilots (docs/aircraft.md): pure functions of the aircraft's
state and its references, shared by the plants of :mod:`towcable.control.aircraft_tow`
(straight tows) and :mod:`towcable.control.aircraft_turn` (turns).

* The speed hold (:func:`thrust_command`): ``T_c = T_trim + m a_ref + K_p (V_ref - V) +
  K_i z`` with ``z' = V_ref - V`` (held while the command is clipped), ``K_p = 2 omega
  m`` and ``K_i = omega^2 m``, ``omega`` the ``speed_hold_bandwidth``: a critically damped
  speed loop on the aircraft's mass; or, with ``autopilot = "none"``, the trimmed thrust
  plus ``[maneuver] thrust``.  Either is clipped to ``aircraft.thrust``.
* The turn holds, each a turn rate for the bank to fly (:func:`bank_for`): the circle
  hold (:func:`circle_turn_rate`: ``V / R`` plus a critically damped correction of the
  track's distance from the circle) and the heading hold (:func:`heading_turn_rate`: the
  schedule's turn rate plus a correction of the heading's lag behind the schedule's),
  both at :data:`HOLD_BANDWIDTH`.
"""

from __future__ import annotations

import math

import numpy as np

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.case.piecewise import Piecewise
from towcable.case.profile import InputProfile

#: The turn holds' bandwidth [rad/s] (slower than the bank's lag).
HOLD_BANDWIDTH = 0.1


def thrust_command(case: Case, profile: InputProfile, schedule: Piecewise, trim: float,
                   mass: float, t: float, speed: float, integral: float
                   ) -> tuple[float, float]:
    """``(unclipped, clipped)`` thrust command [N] at ``t`` (module docstring): the speed
    hold on ``profile``'s speed and acceleration, or the ``trim`` plus the ``schedule``
    (``autopilot = "none"``); ``mass`` [kg] is what the thrust accelerates, ``integral``
    [m] the speed hold's error integral."""
    a = case.aircraft
    assert a is not None
    if a.autopilot == "none":
        raw = trim + float(schedule(t))
    else:
        omega = a.speed_hold_bandwidth
        error = float(profile.speed(t)) - speed
        raw = (trim + mass * float(profile.aircraft_acceleration(t))
               + 2.0 * omega * mass * error + omega * omega * mass * integral)
    return raw, min(max(raw, a.thrust[0]), a.thrust[1])


def check_thrust_schedule(case: Case) -> None:
    """Refuse ``[maneuver] thrust`` under the speed hold (one line, :class:`InputError`):
    the speed hold sets the thrust."""
    a = case.aircraft
    if a is not None and a.autopilot == "speed" and case.maneuver.thrust.segments:
        raise InputError("maneuver.thrust: with aircraft.autopilot = \"speed\" the speed "
                         "hold sets the thrust; set autopilot = \"none\" to schedule it")


def circle_turn_rate(radius: float, speed: float, heading: float, east: float,
                     north: float) -> float:
    """The circle hold's turn rate [rad/s] on the circle of signed ``radius`` [m] (centre
    at ``(0, radius)`` east and north of the start, which heads east): ``V / R`` plus a
    critically damped correction of the track's distance ``e`` outside the circle and
    its rate ``V (r_hat . heading)``."""
    out = np.array([east, north - radius])
    distance = float(np.linalg.norm(out))
    error = distance - abs(radius)
    rate = speed * float(out @ np.array([math.cos(heading), math.sin(heading)])) / distance
    w = HOLD_BANDWIDTH
    return math.copysign(1.0, radius) * (speed / abs(radius)
                                          + (w * w * error + 2.0 * w * rate) / speed)


def heading_turn_rate(turn_rate: float, reference_heading: float, heading: float) -> float:
    """The heading hold's turn rate [rad/s]: the schedule's ``turn_rate`` plus ``2 w``
    times the heading's lag behind ``reference_heading`` [rad]."""
    return turn_rate + 2.0 * HOLD_BANDWIDTH * (reference_heading - heading)


def bank_for(turn_rate: float, mass: float, speed: float, weight: float,
             force: np.ndarray) -> float:
    """The bank [rad] whose lift turns ``mass`` [kg] at ``turn_rate`` [rad/s] and
    ``speed`` against the cable's ``force`` (heading frame: forward, left, up [N]) while
    holding the aircraft's ``weight`` [N] and the pull down."""
    return math.atan2(mass * speed * turn_rate - float(force[1]), weight - float(force[2]))
