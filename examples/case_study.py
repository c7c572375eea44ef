"""The paper's case study from Python: Table 1, the speed step, every model's tip.

    python examples/case_study.py [OUT_DIR]
"""

from __future__ import annotations

from _common import duration, output_folder

import towcable as tc
from towcable.output import plotting

out = output_folder("case_study")
case = tc.builtin_case().updated({"maneuver": {"duration": duration(300.0, 60.0)}})
study = tc.run_case_study(case)

summary = study.summary()
print(f"p2 = {summary['p2']:.4f} (paper -0.0451), p1E = {summary['p1E']:.3f}")
for model, err in summary["max_error_percent_of_length"].items():
    print(f"{model:>9}: max tip error x {err['x']:.2f} %, y {err['y']:.2f} % of L")

runs = [study.results[m] for m in ("single", "improved", "multi")]
plotting.save(plotting.tip_component(runs, "tip_below"), out / "tip_below.png")
plotting.save(plotting.tip_trajectory(runs), out / "tip_trajectory.png")
print(f"figures in {out}")
