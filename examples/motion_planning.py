"""Plan a minimum-time speed change on the improved model, fly it on the multi-link cable
open loop and with the tracking LQR.

    python examples/motion_planning.py [OUT_DIR]
"""

from __future__ import annotations

from _common import FAST, output_folder

import towcable as tc
from towcable.output import plotting
from towcable.studies.plan import run_plan_study

out = output_folder("motion_planning")
case = tc.builtin_case().updated({"plan": {"intervals": 20 if FAST else 60,
                                           "settle": 20.0 if FAST else 60.0,
                                           "target": {"speed": 52.0}}})
study = run_plan_study(case)
s = study.summary()
print(f"planned {s['duration_s']:.1f} s in {s['solve_time_s']:.2f} s ({s['iterations']} "
      f"IPOPT iterations)")
print(f"tip error at the end: plan {s['predicted_final_tip_error_m']:.1f} m, cable open "
      f"loop {s['truth_open_loop_final_tip_error_m']:.1f} m, tracked "
      f"{s['truth_closed_loop_final_tip_error_m']:.1f} m")
runs = [("plan on the improved model", study.predicted),
        ("multi-link, open loop", study.open_loop),
        ("multi-link, tracking LQR", study.closed_loop)]
plotting.save(plotting.tip_paths(runs, study.target), out / "tip_paths.png")
print(f"figures in {out}")
