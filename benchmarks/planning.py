"""Benchmark: the two planning problems of docs/planning.md on each design model.

Minimum-time speed change 45 -> 55 m/s at 1500 m, and minimum-time tip repositioning to
(909, 814) m, both with the default bounds ([plan.bounds]) and 60 intervals; planned on
the calibrated (speed-scheduled) model, the paper's improved model and the unadjusted
model; flown on the multi-link cable open loop and with the tracking LQR.  Prints build
and solve times (median of 3 solves), the plan's duration, IPOPT iterations, the truth's
tip error against the target at the plan's end and after 60 s more, the settle time
(within 1 m, closed loop) and the top tension range.

    python benchmarks/planning.py
"""

from __future__ import annotations

import statistics

from _common import write_json

import towcable as tc
from towcable.matching import calibration as cb
from towcable.planning.ocp import PlanningError, solve_plan
from towcable.studies.plan import run_plan_study
from towcable.symbolic.plane import plan_model

PROBLEMS = {
    "speed 45 -> 55 m/s": {},
    "tip to (909, 814) m": {"target": {"speed": None, "cable_length": None,
                                       "tip_behind": 909.0, "tip_below": 814.0}},
}


def main() -> None:
    base = tc.builtin_case()
    print("calibrating (towcable calibrate) ...")
    cal = cb.calibrate(base)
    rows = []
    header = (f"{'problem':<22}{'design':<11}{'T [s]':>7}{'its':>5}{'build':>8}{'solve':>8}"
              f"{'pred':>7}{'open':>8}{'open+60':>8}{'closed':>8}{'cl+60':>7}{'settle':>8}"
              f"{'tension [N]':>14}")
    print(header)
    for problem, change in PROBLEMS.items():
        case = base.updated({"plan": change}) if change else base
        for design in ("calibrated", "improved", "single"):
            calibration = cal if design == "calibrated" else None
            model = plan_model(case, "improved" if design == "calibrated" else design,
                               calibration)
            try:
                solves = [solve_plan(case, model) for _ in range(3)]
            except PlanningError as exc:
                print(f"{problem:<22}{design:<11} {exc}")
                rows.append({"problem": problem, "design": design, "status": str(exc)})
                continue
            study = run_plan_study(case, calibration, design_model=(
                "improved" if design == "calibrated" else design))
            s = study.summary()
            s.update({"problem": problem, "design": design,
                      "build_time_s": statistics.median(p.build_time for p in solves),
                      "solve_time_s": statistics.median(p.solve_time for p in solves)})
            rows.append(s)
            settle = "-" if s["settle_time_s"] is None else f"{s['settle_time_s']:.1f}"
            print(f"{problem:<22}{design:<11}{s['duration_s']:7.1f}{s['iterations']:5d}"
                  f"{s['build_time_s']:8.3f}{s['solve_time_s']:8.3f}"
                  f"{s['predicted_final_tip_error_m']:7.2f}"
                  f"{s['truth_open_loop_final_tip_error_m']:8.2f}"
                  f"{s['truth_open_loop_settled_tip_error_m']:8.2f}"
                  f"{s['truth_closed_loop_final_tip_error_m']:8.2f}"
                  f"{s['truth_closed_loop_settled_tip_error_m']:7.2f}{settle:>8}"
                  f"{s['truth_min_top_tension_N']:8.0f}..{s['truth_max_top_tension_N']:.0f}")
    print(f"\nwrote {write_json('planning', {'rows': rows})}")


if __name__ == "__main__":
    main()
