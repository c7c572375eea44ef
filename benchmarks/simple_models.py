"""Benchmark: the simple models through the case study (300 s), compiled and not.

For the single (unadjusted), improved (eq. 21), exact (eq. 12 replay) and calibrated
(speed-scheduled) models: median wall time of a run once compiled (target < 5 ms), with
and without building the model, against scipy's DOP853 on the same laws in the same
process, and the tip error against a DOP853 run at 1e-12. Figures to
benchmark-output/simple_models.json.

    python benchmarks/simple_models.py
"""

from __future__ import annotations

from _common import median_time, peak_rss_mb, row, tip_error, write_json

from towcable.case.case import builtin_case
from towcable.matching import plane as matching
from towcable.matching.schedule import scheduled_system, tabulate
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem
from towcable.systems.single import SingleLinkSystem


def main() -> None:
    case = builtin_case()
    duration = case.maneuver.duration
    multi = simulate(MultiLinkSystem.from_case(case), options=SimulationOptions())
    schedule = tabulate(case)
    point = matching.match_equilibrium(case)
    builders = {
        "single": lambda: SingleLinkSystem(case),
        "improved": lambda: matching.improved_system(case, point),
        "exact": lambda: matching.exact_system(case, multi),
        "calibrated": lambda: scheduled_system(case, schedule),
    }
    tight = SimulationOptions(method="DOP853", rtol=1e-12, atol=1e-12)
    scipy = SimulationOptions(method="DOP853")
    print(f"simple models, case study ({duration:g} s, 601 samples), default DOPRI5 rtol 1e-8")
    print(row("model", "run [ms]", "build+run", "DOP853 [ms]", "ratio", "tip err [m]"))
    rows = []
    for name, build in builders.items():
        system = build()
        run_wall, run = median_time(lambda s=system: simulate(s), 20)
        both_wall, _ = median_time(lambda b=build: simulate(b()), 10)
        scipy_wall, _ = median_time(lambda s=system: simulate(s, options=scipy), 3)
        error = tip_error(run, simulate(system, options=tight))
        rows.append({"model": name, "run_ms": 1e3 * run_wall, "build_and_run_ms": 1e3 * both_wall,
                     "scipy_dop853_ms": 1e3 * scipy_wall, "ratio": scipy_wall / run_wall,
                     "rtf": duration / run_wall, "rhs_evaluations": run.nfev,
                     "tip_error_m": error})
        print(row(name, 1e3 * run_wall, 1e3 * both_wall, 1e3 * scipy_wall,
                  scipy_wall / run_wall, error))
    worst = max(r["run_ms"] for r in rows)
    print(f"slowest compiled run: {worst:.2f} ms (target < 5 ms)")
    print(f"peak resident memory of this benchmark process: {peak_rss_mb():.0f} MB")
    path = write_json("simple_models", {"rows": rows, "target_ms": 5.0,
                                        "peak_rss_mb": peak_rss_mb()})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
