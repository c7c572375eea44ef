"""Calibrate the improved model (K1, K2, the speed/length schedule) and fly it through a
maneuver it was not trained on, beside the paper's model and the multi-link cable.

    python examples/calibration.py [OUT_DIR]
"""

from __future__ import annotations

from _common import FAST, duration, output_folder

import towcable as tc
from towcable.matching import calibration as cb
from towcable.matching.plane import max_errors
from towcable.output import plotting

out = output_folder("calibration")
case = tc.builtin_case()
if FAST:  # one training maneuver at two lengths: a coarse but real fit
    cal = cb.calibrate(case, training_lengths=(1000.0, 2000.0),
                       maneuvers={"step": cb.TRAINING_MANEUVERS["step +10 m/s"]})
else:
    cal = cb.calibrate(case)
print(cal.fit.message)
(out / "calibration.json").write_text(cal.to_json())

held_out = case.updated({"maneuver": {"duration": duration(300.0, 90.0),
                                      "aircraft_acceleration": [[10.0, 20.0, 0.5],
                                                                [20.0, 40.0, -0.5],
                                                                [40.0, 50.0, 0.5]]}})
multi = tc.run(held_out, "multi")
paper = tc.run(held_out, "improved")  # eq. 21 with the paper's K1 = 29, K2 = 3e4
scheduled = tc.run(held_out, "improved", calibration=cal)
for label, r in (("paper's model", paper), ("calibrated", scheduled)):
    err = max_errors(r, multi, held_out.cable.length)["m"]
    print(f"{label:>14}: max tip error {err['x']:.2f} m behind, {err['y']:.2f} m below")
plotting.save(plotting.tip_component([paper, scheduled, multi], "tip_below"),
              out / "doublet_tip_below.png")
print(f"figures and calibration.json in {out}")
