"""Your own system: a 60 kg sonde on 800 m of 3 mm aramid cable, towed at 60 m/s, with a
reel payout of 100 m during a gentle deceleration.

    python examples/own_case.py [OUT_DIR]
"""

from __future__ import annotations

from _common import duration, output_folder

import towcable as tc
from towcable.output import plotting

out = output_folder("own_case")
case = tc.builtin_case().updated({
    "payload": {"mass": 60.0, "drag_area": 0.12, "drag_coefficient": 0.6},
    "cable": {"length": 800.0, "diameter": 0.003, "density": 1440.0,
              "youngs_modulus": 7.0e10, "elements": 20},
    "tow": {"speed": 60.0},
    "maneuver": {"duration": duration(240.0, 60.0),
                 "aircraft_acceleration": [[10.0, 30.0, -0.25]],
                 "reel_acceleration": [[20.0, 30.0, 0.5], [30.0, 40.0, -0.5]]},
})
for model in ("single", "multi"):
    eq = tc.equilibrium(case, model)
    print(f"{model:>6} equilibrium: {eq.theta_deg:.2f} deg, tip {eq.tip_behind:.1f} m behind, "
          f"{eq.tip_below:.1f} m below")
runs = [tc.run(case, m) for m in ("single", "improved", "multi")]
for r in runs:
    print(f"{r.model:>8}: {'ok' if r.success else r.message}, final tip below "
          f"{r.tip_below[-1]:.1f} m")
plotting.save(plotting.tip_component(runs, "tip_below"), out / "tip_below.png")
plotting.save(plotting.tip_trajectory(runs), out / "tip_trajectory.png")
print(f"figures in {out}")
