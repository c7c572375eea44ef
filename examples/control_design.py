"""Control design on the improved model, proven on the cable: linearise, look at the
modes, design the tip-height LQR and fly it on the multi-link model.

    python examples/control_design.py [OUT_DIR]
"""

from __future__ import annotations

from _common import duration, output_folder

import towcable as tc
from towcable.control.closed_loop import simulate_closed_loop
from towcable.control.linearize import linearize
from towcable.control.lqr import TipHeightLQR, design
from towcable.control.modes import cable_modes
from towcable.output import plotting

out = output_folder("control_design")
case = tc.builtin_case().updated({"control": {"duration": duration(200.0, 60.0)}})

linear = linearize(case, "improved")
print("improved model eigenvalues [1/s]:", [f"{e:.4f}" for e in linear.eigenvalues()])
modes, _ = cable_modes(case)
swing = next(m for m in modes if m.kind == "swing")
print(f"cable swing mode: {swing.eigenvalue:.4f} 1/s, damping ratio {swing.damping_ratio:.2f}")

lqr = design(case, "improved")
c = case.control
runs = []
for model in ("improved", "multi"):
    controller = TipHeightLQR(lqr, c.tip_below_step, c.step_time, c.limits)
    run = simulate_closed_loop(tc.make_system(case, model), controller, c.duration,
                               c.sample_time, c.limits)
    print(f"{model:>9}: tip moved {run.tip_below[-1] - run.tip_below[0]:.1f} m "
          f"(commanded {c.tip_below_step:g} m)")
    runs.append((f"LQR flown on {model}", run))
reference = [controller.reference(t) for t in runs[-1][1].t]
plotting.save(plotting.closed_loop(runs[-1][1].t, reference, runs, "tip_below",
                                   "change of tip below aircraft [m]", c.step_time),
              out / "tip_height.png")
print(f"figures in {out}")
