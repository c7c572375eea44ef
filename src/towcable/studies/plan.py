"""``towcable plan``: solve the plan, fly it on the design model and on the truth, and
write plan.csv, flown.csv, figures, summary.json and plan.json (a warm start)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from towcable.case.case import Case
from towcable.planning import fly as fl
from towcable.planning.ocp import Plan, solve_plan
from towcable.registry import make_system
from towcable.simulation.result import Result
from towcable.symbolic.plane import plan_model

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration


@dataclass(frozen=True)
class PlanStudy:
    """A plan and its three flights: predicted (design model), truth open and closed."""

    case: Case
    plan: Plan
    predicted: Result
    open_loop: Result
    closed_loop: Result
    target: np.ndarray  # tip (behind, below) [m]

    def summary(self) -> dict[str, Any]:
        """The plan and its three flights' figures for ``summary.json``."""
        p = self.plan
        at_end = int(np.searchsorted(self.closed_loop.t, p.duration - 1e-9))

        def error(run: Result, k: int) -> float:
            return float(fl.tip_errors(run, self.target)[min(k, run.t.size - 1)])

        return {
            "status": "solved", "ipopt_status": p.status, "design_model": p.model.name,
            "objective": self.case.plan.objective,
            "build_time_s": p.build_time, "solve_time_s": p.solve_time,
            "iterations": p.iterations, "duration_s": p.duration,
            "objective_value": p.objective_value,
            "target_tip_behind_m": float(self.target[0]),
            "target_tip_below_m": float(self.target[1]),
            "predicted_final_tip_error_m": float(np.hypot(*(p.tip()[:, -1] - self.target))),
            "truth_open_loop_final_tip_error_m": error(self.open_loop, at_end),
            "truth_closed_loop_final_tip_error_m": error(self.closed_loop, at_end),
            "truth_open_loop_settled_tip_error_m": error(self.open_loop, 10**9),
            "truth_closed_loop_settled_tip_error_m": error(self.closed_loop, 10**9),
            "settle_time_s": fl.settle_time(self.closed_loop, self.target),
            "truth_min_top_tension_N": float(min(self.open_loop["top_tension"].min(),
                                                 self.closed_loop["top_tension"].min())),
            "truth_max_top_tension_N": float(max(self.open_loop["top_tension"].max(),
                                                 self.closed_loop["top_tension"].max())),
            **self._aircraft_figures(),
            "flights": {name: {"success": r.success, "message": r.message}
                        for name, r in (("predicted", self.predicted),
                                        ("truth_open_loop", self.open_loop),
                                        ("truth_closed_loop", self.closed_loop))},
        }


    def _aircraft_figures(self) -> dict[str, float]:
        """With the aircraft: its speed at the end of both flights on the cable and the
        thrust commanded on the closed loop (the open loop's is the plan's own)."""
        run = self.closed_loop
        if not self.plan.model.flies_aircraft or "thrust_command" not in run.outputs:
            return {}
        return {"truth_open_loop_final_speed_m_s": float(self.open_loop["speed"][-1]),
                "truth_closed_loop_final_speed_m_s": float(run["speed"][-1]),
                "truth_closed_loop_max_thrust_N": float(run["thrust_command"].max()),
                "truth_closed_loop_min_thrust_N": float(run["thrust_command"].min())}


def run_plan_study(case: Case, calibration: Calibration | None = None,
                   warm_start: Plan | None = None, design_model: str | None = None) -> PlanStudy:
    """Plan on the design model (the calibrated one with ``calibration``), then fly."""
    case.require_plane("motion planning")
    from towcable.control.state_space import scheduled_state_space

    name = design_model or case.plan.design_model
    thrust = case.plan.bounds.thrust
    model = plan_model(case, name, calibration, aircraft=thrust is not None)
    plan = solve_plan(case, model, warm_start)
    gains = fl.tracking_gains(plan, fl.input_scales(case, plan))
    if thrust is not None:
        return _aircraft_study(case, plan, gains, name, calibration, thrust)
    own: Any = (scheduled_state_space(case, calibration) if calibration is not None
                else make_system(case, name))
    return PlanStudy(case, plan, fl.fly(plan, own, fl.OpenLoop(plan), case),
                     fl.fly(plan, make_system(case, "multi"), fl.OpenLoop(plan), case),
                     fl.fly(plan, make_system(case, "multi"), fl.TrackingLQR(plan, gains),
                            case), fl.target_tip(case))


def _aircraft_study(case: Case, plan: Plan, gains: np.ndarray, name: str,
                    calibration: Calibration | None, thrust: tuple[float, float]
                    ) -> PlanStudy:
    """The plan's thrust flown on the plants (:mod:`towcable.control.aircraft_loop`):
    the design model's own and the cable's, open loop and tracked."""
    from towcable.control.aircraft_loop import fly_aircraft
    from towcable.control.aircraft_tow import AircraftTow

    duration = plan.duration + case.plan.settle
    limits = fl.limits_of(case)
    own = AircraftTow(case, name, calibration,
                      name="calibrated" if calibration is not None else name)
    cable = AircraftTow(case, "multi")

    def flown(tow: AircraftTow, controller: Any) -> Result:
        return fly_aircraft(tow, controller, duration, plan.step, thrust, limits)

    return PlanStudy(case, plan, flown(own, fl.OpenLoop(plan)),
                     flown(cable, fl.OpenLoop(plan)),
                     flown(cable, fl.TrackingLQR(plan, gains, thrust)), fl.target_tip(case))
