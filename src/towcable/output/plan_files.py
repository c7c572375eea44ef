"""The files of ``towcable plan``: plan.csv, flown.csv, figures, summary.json and
plan.json (a warm start), and the warm start read back."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from towcable.case.errors import InputError
from towcable.output import plotting
from towcable.planning.ocp import Plan
from towcable.simulation.result import Writer, json_text, table_csv, write_outputs
from towcable.studies.plan import PlanStudy


def plan_csv(plan: Plan) -> str:
    """``plan.csv``: the planned controls, states and tip."""
    tip = plan.tip()
    controls = np.hstack([plan.controls, np.zeros((2, 1))])  # none after the plan
    first = ("thrust_command_N" if plan.model.flies_aircraft
             else "aircraft_acceleration_m_s2")
    if plan.model.flies_aircraft:  # after the plan, the final trim is held
        controls[0, -1] = plan.control_at(plan.duration + 1.0)[0]
    columns = [("t_s", plan.times), (first, controls[0]),
               ("reel_acceleration_m_s2", controls[1])]
    units = {"speed": "m_s", "theta": "rad", "theta_rate": "rad_s", "cable_length": "m",
             "reel_rate": "m_s", "lagged_speed": "m_s", "thrust": "N"}
    columns += [(f"{s}_{units[s]}", plan.states[i]) for i, s in enumerate(plan.model.states)]
    columns += [("tip_behind_m", tip[0]), ("tip_below_m", tip[1])]
    return table_csv(columns)


def _padded(values: Any, size: int) -> np.ndarray:
    """A run's samples on the common grid, NaN after it ended (a failed flight)."""
    v = np.asarray(values, dtype=float)
    return np.pad(v, (0, max(0, size - v.size)), constant_values=np.nan)[:size]


def flown_csv(study: PlanStudy) -> str:
    """``flown.csv``: the three flights on one time grid (NaN after a failed one ends)."""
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
        for key, unit in (("speed", "m_s"), ("thrust_command", "N"), ("thrust", "N")):
            if key in run.outputs and study.plan.model.flies_aircraft:
                columns.append((f"{name}_{key}_{unit}", pad(run[key])))
    return table_csv(columns)


def warm_start_json(plan: Plan) -> str:
    """``plan.json``: the solution and multipliers, a warm start for the next plan."""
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
        raise InputError(f"--warm-start {path}: not a plan.json of a plan on the "
                         f"{model_name} model (towcable plan writes one)") from None
    empty = np.zeros((0, 0))
    return Plan(None, 0.0, empty, empty, 0.0, 0, 0.0, 0.0, "",  # type: ignore[arg-type]
                solution, multipliers)


def write_plan_study(study: PlanStudy, out_dir: str | Path) -> list[Path]:
    """Write the plan study's files into ``out_dir``, whole or not at all."""
    runs = [("planned (design model)", study.predicted),
            ("multi-link, open loop", study.open_loop),
            ("multi-link, tracking LQR", study.closed_loop)]
    figures: dict[str, Writer] = {
        "controls.png": lambda p: plotting.save(plotting.plan_controls(
            study.plan.times[:-1], study.plan.controls, study.closed_loop,
            study.plan.model.flies_aircraft), p),
        "tip_path.png": lambda p: plotting.save(plotting.tip_paths(runs, study.target), p),
    }
    return write_outputs(out_dir, {"plan.csv": plan_csv(study.plan),
                                   "flown.csv": flown_csv(study),
                                   "summary.json": json_text(study.summary()),
                                   "plan.json": warm_start_json(study.plan), **figures})
