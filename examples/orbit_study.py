"""Orbits you can design around: stability of the steady orbits, branch diagrams, and
the aerial-recovery design chart (docs/orbits.md).

    python examples/orbit_study.py [OUT_DIR]
"""

from __future__ import annotations

import json

from _common import FAST, output_folder

import towcable as tc
from towcable.analysis.branches import PARAMETERS, branch_diagram, by_branch
from towcable.analysis.orbit_design import recovery_chart
from towcable.api import orbit_report
from towcable.output import plotting
from towcable.output.plotting_3d import branch_diagram as diagram_figure

#: The design chart's bank-angle limit: the tightest turn is V^2 / (g tan 45 deg).
BANK_DEG = 45.0


def main() -> None:
    out = output_folder("orbit_study")
    elements = 6 if FAST else 30
    issue = tc.Case().updated({"tow": {"path": "circle", "turn_radius": 500.0,
                                       "speed": 50.0},
                               "cable": {"length": 3000.0, "elements": elements}})
    summary: dict[str, object] = {}
    report = {m: orbit_report(issue, m) for m in ("multi", "single")}
    summary["R=500 m, 50 m/s, L=3000 m"] = {
        m: {k: r[k] for k in ("stable", "leading_eigenvalue", "payload_radius_m")}
        for m, r in report.items()}
    print("R = 500 m, 50 m/s, L = 3000 m:")
    for row in report["multi"]["branches"]:
        print(f"  multi branch {row['branch']}: stable {row['stable']}, leading "
              f"{row['leading_eigenvalue'][0]:.5f} {row['leading_eigenvalue'][1]:+.5f}i 1/s")
    lengths = (1500.0,) if FAST else (1500.0, 3000.0)
    for length in lengths:
        case = tc.Case().updated({"tow": {"path": "circle", "turn_radius": 1000.0},
                                  "cable": {"length": length, "elements": elements}})
        diagram = branch_diagram(case, "turn_radius", 0.1 * length, 3.0 * length,
                                 20 if FAST else 60)
        figure = diagram_figure("turn radius [m]", PARAMETERS["turn_radius"][2],
                                by_branch(diagram.points), [f.value for f in diagram.folds],
                                log_x=True)
        plotting.save(figure, out / f"orbits_L{length:g}.png")
        summary[f"diagram L={length:g}"] = diagram.summary()
        print(f"Table 1 at 45 m/s, L = {length:g} m: {diagram.summary()['orbits']} orbits, "
              f"{len(diagram.folds)} folds, {diagram.summary()['unstable_orbits']} unstable")
    thin = tc.Case().updated({"tow": {"path": "circle", "turn_radius": 500.0},
                              "cable": {"length": 3000.0, "elements": elements},
                              "environment": {"air_density": 0.01}})
    diagram = branch_diagram(thin, "turn_radius", 300.0, 800.0, 20 if FAST else 40)
    figure = diagram_figure("turn radius [m]", "turn_radius_m", by_branch(diagram.points),
                            [f.value for f in diagram.folds], log_x=True)
    plotting.save(figure, out / "orbits_thin_air.png")
    summary["thin air folds"] = [f.value for f in diagram.folds]
    print("thin air (0.01 kg/m^3) folds at R =", [round(f.value, 1) for f in diagram.folds])
    chart = recovery_chart(tc.Case().updated({"cable": {"elements": elements}}),
                           (45.0,) if FAST else (40.0, 45.0, 60.0),
                           (1500.0,) if FAST else (1500.0, 3000.0, 4500.0), BANK_DEG)
    summary["design chart"] = chart
    print(f"design chart (bank {BANK_DEG:g} deg): V, L, R, payload radius, payload speed, "
          "depth, top tension, stable")
    for row in chart:
        print("  " + ", ".join(f"{v:.4g}" if isinstance(v, float) else str(v)
                               for v in row.values()))
    (out / "orbit_study.json").write_text(json.dumps(summary, indent=1) + "\n")


if __name__ == "__main__":
    main()
