"""``towcable plan``: solve the plan, fly it on the design model and on the truth, and
write plan.csv, flown.csv, figures, summary.json and plan.json (a warm start)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from towcable import plotting
from towcable.api import make_system
from towcable.case import Case
from towcable.planning import fly as fl
from towcable.planning.dynamics import plan_model
from towcable.planning.ocp import Plan, solve_plan
from towcable.result import Result, Writer, json_text, table_csv, write_outputs

if TYPE_CHECKING:
    from towcable.calibration import Calibration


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
            "flights": {name: {"success": r.success, "message": r.message}
                        for name, r in (("predicted", self.predicted),
                                        ("truth_open_loop", self.open_loop),
                                        ("truth_closed_loop", self.closed_loop))},
        }


def run_plan_study(case: Case, calibration: Calibration | None = None,
                   warm_start: Plan | None = None, design_model: str | None = None) -> PlanStudy:
    """Plan on the design model (the calibrated one with ``calibration``), then fly."""
    case.require_plane("motion planning")
    from towcable.control.state_space import scheduled_state_space

    name = design_model or case.plan.design_model
    model = plan_model(case, name, calibration)
    plan = solve_plan(case, model, warm_start)
    own: Any = (scheduled_state_space(case, calibration) if calibration is not None
                else make_system(case, name))  # type: ignore[arg-type]
    gains = fl.tracking_gains(plan, fl.limits_of(case))
    return PlanStudy(case, plan, fl.fly(plan, own, fl.OpenLoop(plan), case),
                     fl.fly(plan, make_system(case, "multi"), fl.OpenLoop(plan), case),
                     fl.fly(plan, make_system(case, "multi"), fl.TrackingLQR(plan, gains),
                            case), fl.target_tip(case))


def plan_csv(plan: Plan) -> str:
    tip = plan.tip()
    controls = np.hstack([plan.controls, np.zeros((2, 1))])  # none after the plan
    columns = [("t_s", plan.times), ("aircraft_acceleration_m_s2", controls[0]),
               ("reel_acceleration_m_s2", controls[1])]
    units = {"speed": "m_s", "theta": "rad", "theta_rate": "rad_s", "cable_length": "m",
             "reel_rate": "m_s", "lagged_speed": "m_s"}
    columns += [(f"{s}_{units[s]}", plan.states[i]) for i, s in enumerate(plan.model.states)]
    columns += [("tip_behind_m", tip[0]), ("tip_below_m", tip[1])]
    return table_csv(columns)


def _padded(values: Any, size: int) -> np.ndarray:
    """A run's samples on the common grid, NaN after it ended (a failed flight)."""
    v = np.asarray(values, dtype=float)
    return np.pad(v, (0, max(0, size - v.size)), constant_values=np.nan)[:size]


def flown_csv(study: PlanStudy) -> str:
    columns: list[tuple[str, np.ndarray]] = [("t_s", study.closed_loop.t)]
    size = study.closed_loop.t.size
    for name, run in (("predicted", study.predicted), ("truth_open_loop", study.open_loop),
                      ("truth_closed_loop", study.closed_loop)):

        def pad(values: Any, size: int = size) -> np.ndarray:
            return _padded(values, size)

        columns += [(f"{name}_tip_behind_m", pad(run.tip_behind)),
                    (f"{name}_tip_below_m", pad(run.tip_below)),
                    (f"{name}_aircraft_acceleration_m_s2", pad(run["aircraft_acceleration"])),
                    (f"{name}_reel_acceleration_m_s2", pad(run["reel_acceleration"]))]
        if "top_tension" in run.outputs:
            columns.append((f"{name}_top_tension_N", pad(run["top_tension"])))
    return table_csv(columns)


def warm_start_json(plan: Plan) -> str:
    return json.dumps({"format": "towcable-plan", "version": 1, "model": plan.model.name,
                       "solution": plan.solution.tolist(),
                       "multipliers_x": plan.multipliers[0].tolist(),
                       "multipliers_g": plan.multipliers[1].tolist()}) + "\n"


def read_warm_start(path: Path, model_name: str) -> Plan:
    """A previous plan.json as a warm start (only its solution and multipliers are used)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != "towcable-plan" or data.get("model") != model_name:
            raise ValueError
        solution = np.array(data["solution"], dtype=float)
        multipliers = (np.array(data["multipliers_x"], dtype=float),
                       np.array(data["multipliers_g"], dtype=float))
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError,
            AttributeError):
        raise ValueError(f"--warm-start {path}: not a plan.json of a plan on the "
                         f"{model_name} model (towcable plan writes one)") from None
    empty = np.zeros((0, 0))
    return Plan(None, 0.0, empty, empty, 0.0, 0, 0.0, 0.0, "",  # type: ignore[arg-type]
                solution, multipliers)


def write_plan_study(study: PlanStudy, out_dir: str | Path) -> list[Path]:
    runs = [("planned (design model)", study.predicted),
            ("multi-link, open loop", study.open_loop),
            ("multi-link, tracking LQR", study.closed_loop)]
    figures: dict[str, Writer] = {
        "controls.png": lambda p: plotting.save(plotting.plan_controls(
            study.plan.times[:-1], study.plan.controls, study.closed_loop), p),
        "tip_path.png": lambda p: plotting.save(plotting.tip_paths(runs, study.target), p),
    }
    return write_outputs(out_dir, {"plan.csv": plan_csv(study.plan),
                                   "flown.csv": flown_csv(study),
                                   "summary.json": json_text(study.summary()),
                                   "plan.json": warm_start_json(study.plan), **figures})
