"""The tow aircraft as a point mass in level flight: its lift, drag and trimmed thrust
(docs/aircraft.md), as pure functions on floats (compilable inside the kernels, plain
Python outside them).

The aircraft flies level at airspeed ``V`` on a turn of rate ``omega`` (0 straight,
positive left).  The cable pulls on it with ``(P_behind, P_down, P_outward)`` (behind
along the track, down, and away from the turn's centre).  Lift ``L`` acts in the plane
of symmetry, banked by ``phi``:

``L cos phi = m g + P_down``,  ``L sin phi = m V omega + P_outward``

(the centripetal force the turn needs, plus the cable's pull to the outside), so
``L = sqrt((m g + P_down)^2 + (m V |omega| + P_outward)^2)``.  With ``q = rho V^2 / 2``,
``C_L = L / (q S)`` and the parabolic polar ``C_D = C_D0 + k C_L^2``, the drag is
``D = q S C_D`` and the thrust that holds the speed is ``T = D + P_behind``; the power
is ``T V``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba.extending import register_jitable


@register_jitable
def polar_drag(air_density: Any, wing_area: float, cd0: float, induced: float, speed: Any,
               lift: Any) -> Any:
    """``D = q S (C_D0 + k C_L^2)``, ``C_L = L / (q S)`` [N] (plain arithmetic: compiled,
    float and complex-step callers share it)."""
    q = 0.5 * air_density * speed * speed
    cl = lift / (q * wing_area)
    return q * wing_area * (cd0 + induced * cl * cl)


@register_jitable
def level_flight(mass: float, gravity: float, air_density: float, wing_area: float,
                 cd0: float, induced: float, speed: float, pull_behind: float,
                 pull_down: float, pull_outward: float = 0.0, turn_rate: float = 0.0
                 ) -> tuple[float, float, float, float, float]:
    """``(thrust [N], drag [N], lift [N], C_L, bank [rad])`` of the trimmed level flight
    (module docstring); the bank is positive into a left turn."""
    vertical = mass * gravity + pull_down
    sideways = mass * speed * abs(turn_rate) + pull_outward
    lift = math.hypot(vertical, sideways)
    cl = lift / (0.5 * air_density * speed * speed * wing_area)
    drag = polar_drag(air_density, wing_area, cd0, induced, speed, lift)
    bank = math.atan2(sideways, vertical)
    if turn_rate < 0.0:
        bank = -bank
    return drag + pull_behind, drag, lift, cl, bank


@register_jitable
def pulled_acceleration(mass: Any, weight: Any, air_density: Any, wing_area: Any,
                        cd0: Any, induced: Any, speed: Any, thrust: Any, down: Any,
                        down_rate: Any, behind: Any, behind_rate: Any, side: Any = 0.0,
                        side_rate: Any = 0.0) -> Any:
    """``dV/dt`` [m/s^2] of ``m dV/dt = T - D(V, L) - P_behind`` with the cable's pull
    affine in the acceleration ``a`` (a link's tension is, through the payload's radial
    equation; the cable's does not depend on it): ``P_down = down + down_rate a``,
    ``P_behind = behind + behind_rate a`` [N, kg].  The lift's vertical part holds
    ``weight + P_down`` and, in a turn, its horizontal part the sideways force ``side +
    side_rate a`` [N, kg] (the turn's centripetal force and the cable's pull outward), so
    the induced drag makes this the quadratic ``A a^2 + B a + C = 0``; its root near the
    linear one, ``-2 C / (B + sqrt(B^2 - 4 A C))`` (stable in floating point).  Plain
    arithmetic: compiled, float, complex-step and CasADi callers share it."""
    qs = 0.5 * air_density * speed * speed * wing_area
    lift = weight + down
    big_a = induced * (down_rate * down_rate + side_rate * side_rate) / qs
    big_b = (mass + behind_rate
             + 2.0 * induced * (down_rate * lift + side_rate * side) / qs)
    big_c = qs * cd0 + induced * (lift * lift + side * side) / qs + behind - thrust
    return -2.0 * big_c / (big_b + np.sqrt(big_b * big_b - 4.0 * big_a * big_c))


def pulls(force: Any, riding: float, speed: float, omega: float
          ) -> tuple[float, float, float]:
    """``(behind, down, outward)`` [N]: the pull of the cable's ``force`` on the aircraft
    (heading frame: forward, left, up), outward away from the turn's centre with the
    centripetal force of the ``riding`` mass [kg] that turns with it, as the statics'
    trim reports it (:func:`~towcable.statics.trim.orbit_pull`)."""
    outward = math.copysign(1.0, omega) * -float(force[1]) + riding * speed * abs(omega)
    return -float(force[0]), -float(force[2]), outward
