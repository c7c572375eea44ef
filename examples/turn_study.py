"""Three dimensions: the steady orbits the issue asks for, and the simple models flown
into and out of a turn against the 3-D cable.

    python examples/turn_study.py [OUT_DIR]
"""

from __future__ import annotations

import json

from _common import FAST, output_folder

import towcable as tc
from towcable.matching.turn_study import run_turn_study, turn_errors
from towcable.output import plotting
from towcable.output import plotting_3d as plotting_spatial
from towcable.statics.orbit import orbit_equilibrium


def main() -> None:
    out = output_folder("turn_study")
    table1 = tc.Case()
    orbits = {
        "R = 2000 m, 45 m/s, L = 1500 m": orbit_equilibrium(table1, 2000.0, 45.0),
        "R = 500 m, 50 m/s, L = 3000 m": orbit_equilibrium(
            table1.updated({"cable": {"length": 3000.0}}), 500.0, 50.0),
    }
    print("steady orbits (multi-link, branch 0):")
    for label, o in orbits.items():
        d = o.to_dict()
        print(f"  {label}: payload radius {d['payload_radius_m']:.2f} m, phase "
              f"{d['payload_phase_deg']:.2f} deg, depth {d['payload_depth_m']:.2f} m, top "
              f"tension {d['top_tension_N']:.2f} N (residual {d['residual_N']:.1e} N)")
    radii = (2000.0,) if FAST else (2000.0, 1000.0)
    summary: dict[str, object] = {}
    for radius in radii:
        study = run_turn_study(table1, radius)
        errors = turn_errors(study)
        summary[f"R={radius:g}"] = errors
        print(f"into and out of a {radius:g} m turn at 45 m/s: largest tip error against the "
              "3-D cable, whole maneuver / steady turn [m]")
        for name, row in errors.items():
            print(f"  {name:13s} behind {row['tip_behind_max_m']:7.1f} / "
                  f"{row['tip_behind_steady_turn_m']:6.1f}   right "
                  f"{row['tip_lateral_max_m']:7.1f} / {row['tip_lateral_steady_turn_m']:6.1f}   "
                  f"below {row['tip_below_max_m']:7.1f} / {row['tip_below_steady_turn_m']:6.1f}"
                  f"   (p1 {row['p1']:.3f}, p2 {row['p2']:.4f}, s {row['turn_drag_fraction']:.3f})")
        runs = list(study.runs.values())
        plotting.save(plotting_spatial.tip_components(runs), out / f"turn_{radius:g}_tip.png")
        plotting.save(plotting_spatial.top_view(runs), out / f"turn_{radius:g}_top_view.png")
        plotting.save(plotting_spatial.view_3d(runs[:1]), out / f"turn_{radius:g}_3d.png")
    (out / "turn_study.json").write_text(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
