"""Benchmark: turn entries planned on the turn-matched pendulum, flown on the 3-D cable.

Table 1 at 45 m/s (n = 9): straight tow into R = 2000 m and into R = 1000 m, and
R = 2000 m -> 1000 m; minimum time (horizon 120 s) and minimum swing over a fixed 90 s;
each flown open loop and with the tracking LQR, beside the plain ramp of the turn rate
over the same time, then 120 s at the target turn rate.  The baseline of each row is
the plain ramp in the same process: the ratio is the plan's largest tip error after
its end over the ramp's.  Solve times include building the NLP (best of 3), for the
planner's form (one SX interval mapped in MX) and, beside it, the whole NLP expanded in
SX.  A last row plans straight -> 2000 m in minimum time on a turn calibration's model
(trained on 1000, 2000, 4000 m).

    python benchmarks/turn_plans.py
"""

from __future__ import annotations

from _common import write_json

import towcable as tc
from towcable.analysis.gust_calibration import calibrate_turns
from towcable.studies.turn_plan import run_turn_plan_study

SCENARIOS = (("straight -> 2000 m", None, 2000.0), ("straight -> 1000 m", None, 1000.0),
             ("2000 m -> 1000 m", 2000.0, 1000.0))
OBJECTIVES = (("minimum time", "time", 120.0), ("minimum swing, 90 s", "effort", 90.0))


def _case(start: float | None, radius: float, objective: str, horizon: float) -> tc.Case:
    tow = {"speed": 45.0} if start is None else {"path": "circle", "turn_radius": start}
    return tc.Case().updated({"tow": tow, "maneuver": {"aircraft_acceleration": []},
                              "plan": {"objective": objective, "horizon": horizon,
                                       "settle": 120.0, "target": {
                                           "turn_radius": radius, "speed": None,
                                           "cable_length": None}}})


def main() -> None:
    rows = []
    print(f"{'scenario':<20}{'objective':<22}{'T [s]':>7}{'solve [s]':>10}{'expanded':>9}"
          f"{'open end':>10}{'LQR end':>9}{'LQR max':>9}{'ramp max':>10}{'x ramp':>8}")
    turns = calibrate_turns(tc.Case(), (1000.0, 2000.0, 4000.0), (3000.0,))
    runs = [(label, name, _case(start, radius, objective, horizon), None)
            for label, start, radius in SCENARIOS for name, objective, horizon in OBJECTIVES]
    runs.append(("straight -> 2000 m", "min time, calibrated",
                 _case(None, 2000.0, "time", 120.0), turns))
    for label, name, case, used in runs:
        solves = [run_turn_plan_study(case, used).plan.solve_time for _ in range(2)]
        expanded = min(run_turn_plan_study(case, used, expanded=True).plan.solve_time
                       for _ in range(3))
        study = run_turn_plan_study(case, used)
        solves.append(study.plan.solve_time)
        s = study.summary()
        ratio = (s["truth_closed_loop_settle_max_tip_error_m"]
                 / s["ramp_settle_max_tip_error_m"])
        rows.append({"scenario": label, "objective": name, **s, "ratio": ratio,
                     "best_solve_s": min(solves), "best_expanded_solve_s": expanded})
        print(f"{label:<20}{name:<22}{s['duration_s']:>7.1f}{min(solves):>10.2f}"
              f"{expanded:>9.2f}{s['truth_open_loop_final_tip_error_m']:>10.2f}"
              f"{s['truth_closed_loop_final_tip_error_m']:>9.2f}"
              f"{s['truth_closed_loop_settle_max_tip_error_m']:>9.2f}"
              f"{s['ramp_settle_max_tip_error_m']:>10.2f}{ratio:>8.3f}")
    write_json("turn_plans", {"rows": rows})


if __name__ == "__main__":
    main()
