"""Benchmark: cost per simulated second against the number of elements, n = 9 .. 500.

The explicit-integrator cost grows like n^2 for a fixed cable (the axial step shrinks like
1/n); TR-BDF2 with the block-tridiagonal Jacobian is not limited by those modes, so the
cost should grow about linearly. Prints wall time per simulated second for each n, the
fitted exponent, and the tip against the finest mesh; figures to
benchmark-output/scaling.json.

    python benchmarks/scaling.py
"""

from __future__ import annotations

import numpy as np
from _common import median_time, peak_rss_mb, row, tip_error, write_json

from towcable.case.case import builtin_case
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

ELEMENTS = (9, 36, 144, 500)


def main() -> None:
    case = builtin_case()
    duration = case.maneuver.duration
    opts = SimulationOptions(rtol=1e-6, atol=1e-6, output_interval=1.0)
    print(f"case-study maneuver, {duration:g} s simulated, ESDIRK43 (default) tol 1e-6")
    widths = (10, 12, 12, 10, 14, 14)
    print(row("elements", "wall [s]", "s per sim s", "RHS", "tip err [m]", "final tip x",
              widths=widths))
    rows = []
    tight = SimulationOptions(rtol=1e-8, atol=1e-8, output_interval=1.0)  # ~2e-5 m
    for n in ELEMENTS:
        system = MultiLinkSystem.from_case(case.updated({"cable": {"elements": n}}))
        wall, run = median_time(lambda s=system: simulate(s, options=opts),
                                3 if n < 500 else 1)
        error = tip_error(run, simulate(system, options=tight))  # same n, converged in time
        rows.append({"elements": n, "wall_s": wall, "wall_per_simulated_s": wall / duration,
                     "rhs_evaluations": run.nfev, "tip_error_m": error,
                     "final_tip_behind_m": float(run.tip_behind[-1]),
                     "final_tip_below_m": float(run.tip_below[-1])})
        print(row(n, wall, wall / duration, run.nfev, error, float(run.tip_behind[-1]),
                  widths=widths))
    n = np.array([r["elements"] for r in rows], dtype=float)
    cost = np.array([r["wall_s"] for r in rows])
    exponent = float(np.polyfit(np.log(n), np.log(cost), 1)[0])
    pairwise = np.diff(np.log(cost)) / np.diff(np.log(n))
    print(f"fitted cost exponent (cost ~ n^k), n = {ELEMENTS[0]}..{ELEMENTS[-1]}: "
          f"k = {exponent:.2f}; between successive n: "
          + ", ".join(f"{k:.2f}" for k in pairwise))
    print(f"peak resident memory of this benchmark process: {peak_rss_mb():.0f} MB")
    path = write_json("scaling", {"rows": rows, "exponent": exponent,
                                  "pairwise_exponents": pairwise.tolist(),
                                  "peak_rss_mb": peak_rss_mb()})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
