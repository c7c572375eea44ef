"""Into and out of a turn: how well each simple model follows the 3-D cable.

The aircraft flies straight, rolls into a turn of radius ``R`` (turn rate ramped to
``V / R`` over ``ramp`` seconds), holds it, and rolls out.  Four models fly it:

* ``multi`` — the 3-D lumped-mass cable (the truth);
* ``single`` — the spherical pendulum, unadjusted;
* ``improved`` — the paper's matching at the straight tow (p1E, p2, eq. 21; ``s = 1``);
* ``turn-matched`` — matched to the steady orbit at ``R`` (p1, p2 and ``s``,
  :func:`towcable.matching.orbit.orbit_match`).

:func:`turn_errors` reports each simple model's largest tip error against the cable,
behind, sideways and below, over the whole maneuver and on the steady part of the turn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from towcable.case.case import Case
from towcable.case.maneuver import Table
from towcable.matching.orbit import orbit_match, straight_match
from towcable.simulation.result import Result
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi_3d import SpatialMultiLinkSystem
from towcable.systems.pendulum_3d import PendulumParameters, SphericalPendulumSystem


@dataclass(frozen=True)
class TurnStudy:
    """The runs of a turn study and the parameters the simple models used."""

    case: Case
    turn_radius: float
    runs: dict[str, Result]
    parameters: dict[str, PendulumParameters]
    steady: tuple[float, float]  # the span of the held turn, after it settled [s]


def turn_case(case: Case, turn_radius: float = 2000.0, start: float = 20.0,
              ramp: float = 10.0, hold: float = 200.0, after: float = 150.0) -> Case:
    """The case flying straight at its speed, into a turn of ``turn_radius`` and out."""
    rate = math.degrees(case.tow.speed / turn_radius)
    t = [0.0, start, start + ramp, start + ramp + hold, start + 2 * ramp + hold,
         start + 2 * ramp + hold + after]
    return case.updated({"tow": {"path": "straight", "turn_radius": None},
                         "maneuver": {"duration": t[-1], "aircraft_acceleration": [],
                                      "reel_acceleration": [],
                                      "turn_rate": Table(time=tuple(t), value=(
                                          0.0, 0.0, rate, rate, 0.0, 0.0))}})


def run_turn_study(case: Case, turn_radius: float = 2000.0,
                   options: SimulationOptions | None = None) -> TurnStudy:
    """Fly :func:`turn_case` on the four models."""
    flown = turn_case(case, turn_radius)
    params = {"single": PendulumParameters(), "improved": straight_match(case),
              "turn_matched": orbit_match(case.updated(
                  {"tow": {"path": "circle", "turn_radius": turn_radius},
                   "maneuver": {"aircraft_acceleration": [], "reel_acceleration": []}})
              ).parameters}
    runs = {"multi": simulate(SpatialMultiLinkSystem.from_case(flown), options=options)}
    for name, p in params.items():
        runs[name] = simulate(SphericalPendulumSystem(flown, p, name=name),
                              options=SimulationOptions(method="DOP853"))
    times = flown.maneuver.turn_rate.time  # type: ignore[union-attr]
    steady = (float(times[2]) + 100.0, float(times[3]))
    return TurnStudy(flown, turn_radius, runs, params, steady)


def turn_errors(study: TurnStudy) -> dict[str, dict[str, Any]]:
    """Largest tip errors of each simple model against the cable [m]."""
    truth = study.runs["multi"]
    out: dict[str, dict[str, Any]] = {}
    on = (truth.t >= study.steady[0]) & (truth.t <= study.steady[1])
    for name, run in study.runs.items():
        if name == "multi":
            continue
        row: dict[str, Any] = {"success": run.success}
        for key in ("tip_behind", "tip_lateral", "tip_below"):
            diff = np.abs(run[key] - truth[key])
            row[f"{key}_max_m"] = float(np.max(diff))
            row[f"{key}_steady_turn_m"] = float(np.max(diff[on]))
        p = study.parameters[name]
        row.update(p1=p.p1, p2=p.p2, turn_drag_fraction=p.turn_drag_fraction)
        out[name] = row
    return out
