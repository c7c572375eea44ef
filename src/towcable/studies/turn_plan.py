"""``towcable plan`` with a turn target: the entry planned on the turn-matched pendulum
(:mod:`towcable.planning.turn_plan`), flown on the 3-D cable open loop and with the
tracking LQR, beside the plain ramp of the turn rate over the same time.

The tip error is the distance of the cable's tip (behind, lateral, below the aircraft)
from the tip of the cable's steady target orbit; ``settle`` is ``plan.settle`` seconds
flown on at the target turn rate after the plan (the tracker then holds the orbit with
its terminal gain).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.control.closed_loop import simulate_closed_loop
from towcable.planning.turn_plan import TurnPlan, TurnTracker, plan_turn
from towcable.simulation.result import Result
from towcable.statics.orbit import orbit_equilibrium
from towcable.systems.multi_3d import SpatialMultiLinkSystem

if TYPE_CHECKING:
    from towcable.matching.turn_calibration import TurnCalibration

FloatArray = NDArray[np.float64]
#: The closed loop's sample time [s].
SAMPLE_TIME = 0.1


@dataclass(frozen=True)
class TurnPlanStudy:
    """A turn plan and its three flights on the cable."""

    case: Case
    plan: TurnPlan
    turn_radius: float  # the target's [m]
    goal: FloatArray  # the target orbit's tip: behind, lateral, below [m]
    runs: dict[str, Result]  # "open_loop", "closed_loop", "ramp"

    def errors(self, name: str) -> FloatArray:
        """The tip's distance from the target orbit over each flight [m]."""
        r = self.runs[name]
        tip = np.stack([r.tip_behind, r["tip_lateral"], r.tip_below], axis=1)
        return np.asarray(np.linalg.norm(tip - self.goal, axis=1))

    def summary(self) -> dict[str, Any]:
        """The plan and its flights' figures for ``summary.json``."""
        p = self.plan
        predicted = np.array(p.model.tip(p.states[:, -1])).ravel()
        out: dict[str, Any] = {
            "status": "solved", "ipopt_status": p.status, "design_model": p.model.name,
            "objective": self.case.plan.objective, "solve_time_s": p.solve_time,
            "iterations": p.iterations, "duration_s": p.duration,
            "target_turn_radius_m": self.turn_radius,
            "start_turn_radius_m": self.case.tow.turn_radius if self.case.tow.circling
            else None,
            "target_tip_behind_m": float(self.goal[0]),
            "target_tip_lateral_m": float(self.goal[1]),
            "target_tip_below_m": float(self.goal[2]),
            "predicted_final_tip_error_m": float(np.linalg.norm(predicted - self.goal)),
        }
        for name, label in (("open_loop", "truth_open_loop"),
                            ("closed_loop", "truth_closed_loop"), ("ramp", "ramp")):
            run, errors = self.runs[name], self.errors(name)
            end = int(np.argmin(np.abs(run.t - p.duration)))
            out[f"{label}_final_tip_error_m"] = float(errors[end])
            out[f"{label}_settle_max_tip_error_m"] = float(errors[end:].max())
            out[f"{label}_min_top_tension_N"] = float(run["top_tension"].min())
            out[f"{label}_max_top_tension_N"] = float(run["top_tension"].max())
        return out


def target_radius(case: Case) -> float:
    """The plan's target turn radius [m]: given, or the first orbit design solution of
    ``plan.target.payload_radius`` (:func:`towcable.analysis.orbit_design.design_orbit`)."""
    target = case.plan.target
    if target.turn_radius is not None:
        return float(target.turn_radius)
    from towcable.analysis.orbit_design import design_orbit

    at = case.updated({"tow": {"path": "circle", "turn_radius": None,
                               "payload_radius": target.payload_radius}})
    return float(design_orbit(at)[0].orbit.turn_radius)


def run_turn_plan_study(case: Case, calibration: TurnCalibration | None = None,
                        expanded: bool = False) -> TurnPlanStudy:
    """Plan ``case.plan`` (a turn target) and fly it (see the module docstring); with a
    turn ``calibration`` the plan is made on its scheduled model (``calibrated``);
    ``expanded``: as :func:`~towcable.planning.turn_plan.plan_turn`'s."""

    settings = case.plan
    if settings.design_model != "improved":
        raise InputError(f"plan.design_model = {settings.design_model!r}: a turn is "
                         "planned on the turn-matched pendulum (improved) or a turn "
                         "calibration's model")
    radius = target_radius(case)
    start = case.tow.turn_radius if case.tow.circling else None
    # "effort" over a fixed horizon is, for a turn, the least swing (turn_plan.py)
    objective: Literal["time", "swing"] = "time" if settings.objective == "time" else "swing"
    plan = plan_turn(case, radius, objective, settings.horizon, settings.intervals,
                     settings.degree, settings.bounds, start,
                     None if calibration is None else calibration.parameters,
                     "improved" if calibration is None else "calibrated", expanded)
    length = plan.duration + settings.settle
    flown = case.updated({"maneuver": {"duration": length, "aircraft_acceleration": [],
                                       "reel_acceleration": [], "turn_rate": []}})
    target = flown.updated({"tow": {"path": "circle", "turn_radius": radius,
                                    "payload_radius": None}})
    orbit = orbit_equilibrium(target)
    goal = np.array([orbit.tip_behind, orbit.tip_lateral, orbit.payload_depth])
    omega0, omega = float(plan.states[7, 0]), case.tow.speed / radius

    def ramp(m: Any) -> tuple[float, float, float]:
        fraction = min(m.t + 0.5 * SAMPLE_TIME, plan.duration) / plan.duration
        return 0.0, 0.0, omega0 + fraction * (omega - omega0)

    runs = {}
    for name, controller in (("open_loop", TurnTracker(plan, SAMPLE_TIME, settings.bounds,
                                                       closed=False)),
                             ("closed_loop", TurnTracker(plan, SAMPLE_TIME, settings.bounds)),
                             ("ramp", ramp)):
        runs[name] = simulate_closed_loop(SpatialMultiLinkSystem.from_case(flown),
                                          controller, length, SAMPLE_TIME,
                                          case.control.limits)
    return TurnPlanStudy(case, plan, radius, goal, runs)
