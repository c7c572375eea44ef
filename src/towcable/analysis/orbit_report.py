"""Orbit reports: a circle's steady orbits with their stability, and orbit designs.

``equilibrium --json`` on a circle: every branch of the cable's orbit with its verdict
(:mod:`towcable.control.stability`), or every solution of an orbit design
(:mod:`towcable.analysis.orbit_design`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from towcable.case.errors import InputError
from towcable.registry import equilibrium, linearize

if TYPE_CHECKING:
    from towcable.case.case import Case


def orbit_report(case: Case, model: str = "multi", branch: int = 0,
                 calibration: Any = None) -> dict[str, Any]:
    """The steady orbit of ``model`` with its stability (``equilibrium --json`` on a
    circle): the orbit's keys, ``stable``, ``leading_eigenvalue`` (re, im) [1/s] and
    ``neutral_states`` (:mod:`towcable.control.stability`); for ``multi`` also
    ``branches``, every orbit at this radius with its own verdict; ``calibrated`` with a
    turn ``calibration``: its scheduled pendulum's orbit."""
    from towcable.control.stability import orbit_stability, verdict
    from towcable.statics.orbit import missing_branch, orbit_branches

    if case.tow.designing:
        return _design_report(case, model)
    if model != "multi":
        eq = equilibrium(case, model, branch=branch, calibration=calibration)
        linear = linearize(case, model, calibration=calibration)
        return {**eq.to_dict(), **verdict(linear).to_dict()}
    # one continuation gives every branch; each orbit's verdict is computed once
    branches = orbit_branches(case)
    if branch >= len(branches):
        raise missing_branch(branch, len(branches))
    verdicts = [orbit_stability(case, "multi", orbit=other).to_dict() for other in branches]
    rows = [{"branch": other.branch, "payload_radius_m": other.payload_radius,
             "payload_phase_deg": math.degrees(other.payload_phase),
             "payload_depth_m": other.payload_depth, "top_tension_N": other.top_tension,
             **verdict} for other, verdict in zip(branches, verdicts, strict=True)]
    return {**branches[branch].to_dict(), **verdicts[branch], "branches": rows}


def _design_report(case: Case, model: str) -> dict[str, Any]:
    """``equilibrium --json`` of an orbit-design case: every solution
    (:func:`towcable.analysis.orbit_design.design_orbit`)."""
    from towcable.analysis.orbit_design import design_orbit, design_with_depth, search_range

    if model != "multi":
        raise InputError(f"model = {model!r}: an orbit design (tow.payload_radius) is "
                         "solved on the cable, model multi")
    depth = case.tow.payload_depth
    solutions = design_orbit(case) if depth is None else design_with_depth(case)
    low, high = search_range(case)
    return {"model": model, "payload_radius_target_m": case.tow.payload_radius,
            **({"payload_depth_target_m": depth, "design_unknown": case.tow.design_unknown}
               if depth is not None else {}),
            "speed_m_s": case.tow.speed, "cable_length_m": case.cable.length,
            "turn_radius_searched_m": [low, high],
            "solutions": [s.to_dict() for s in solutions]}
