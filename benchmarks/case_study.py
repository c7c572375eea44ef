"""Benchmark: the case study (Table 1, n = 9, 300 s) in every integrator, and MoorDyn.

Prints, for each way of running the multi-link model: median wall time after
compilation, real-time factor (simulated seconds per wall second), right-hand-side
evaluations and the tip error against a converged reference (LSODA at 1e-11), then the
ratio of each baseline's wall time to towcable's default at matched accuracy. Baselines
in the same process: plain solve_ivp on a numpy right-hand side, solve_ivp LSODA on the
compiled right-hand side, and (if installed) MoorDyn with its time step chosen for the
same tip accuracy. Figures go to benchmark-output/case_study.json.

    python benchmarks/case_study.py
"""

from __future__ import annotations

import itertools

import numpy as np
from _common import median_time, peak_rss_mb, reference_run, row, tip_error, write_json
from scipy.integrate import solve_ivp

from towcable.case.case import builtin_case
from towcable.kernels import multi_link_numpy
from towcable.output.crosscheck import moordyn_available, run_moordyn
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem


class _Tip:
    def __init__(self, behind: np.ndarray, below: np.ndarray) -> None:
        self.tip_behind, self.tip_below = behind, below


def numpy_baseline(case, rtol: float) -> _Tip:
    """solve_ivp (LSODA, banded) on the plain-numpy right-hand side, cut at breakpoints."""
    system = MultiLinkSystem.from_case(case)
    p = system.profile
    y = system.initial_state()
    behind, below = [-y[-4]], [-y[-3]]
    cuts = [0.0, *p.breakpoints(), case.maneuver.duration]

    def f(t, y):
        return multi_link_numpy.rhs(y, system.unstrained(t), float(p.reel_rate(t)),
                                    float(p.speed(t)), float(p.aircraft_acceleration(t)),
                                    *system.constants.kernel_args())

    for a, b in itertools.pairwise(cuts):
        grid = np.arange(np.floor(a) + 1.0, b + 1e-9, 1.0)
        sol = solve_ivp(f, (a, b), y, method="LSODA", t_eval=grid, rtol=rtol, atol=rtol,
                        lband=7, uband=5)
        behind += list(-sol.y[-4])
        below += list(-sol.y[-3])
        y = sol.y[:, -1]
    return _Tip(np.array(behind), np.array(below))


def main() -> None:
    case = builtin_case()
    duration = case.maneuver.duration
    print(f"case study: Table 1, n = {case.cable.elements}, {duration:g} s simulated")
    reference = reference_run(case)
    system = MultiLinkSystem.from_case(case)
    rows = []
    print(row("method", "wall [s]", "RTF", "RHS", "tip err [m]", ""))
    for method, tol in [("ESDIRK43", 1e-4), ("ESDIRK43", 1e-5), ("ESDIRK43", 1e-7),
                        ("TRBDF2", 1e-5), ("TRBDF2", 1e-6), ("TRBDF2", 1e-8),
                        ("LSODA", 1e-6), ("LSODA", 1e-8), ("BDF", 1e-6), ("Radau", 1e-6)]:
        opts = SimulationOptions(method=method, rtol=tol, atol=tol, output_interval=1.0)
        repeats = 5 if method in ("ESDIRK43", "TRBDF2") else 1
        wall, run = median_time(lambda o=opts: simulate(system, options=o), repeats)
        entry = {"method": f"{method} tol={tol:g}", "wall_s": wall, "rtf": duration / wall,
                 "rhs_evaluations": run.nfev, "tip_error_m": tip_error(run, reference)}
        rows.append(entry)
        print(row(entry["method"], wall, duration / wall, run.nfev, entry["tip_error_m"]))
    wall, tip = median_time(lambda: numpy_baseline(case, 1e-6), 1)
    rows.append({"method": "solve_ivp LSODA + numpy RHS tol=1e-6", "wall_s": wall,
                 "rtf": duration / wall, "tip_error_m": tip_error(tip, reference)})
    print(row(rows[-1]["method"], wall, duration / wall, "-", rows[-1]["tip_error_m"]))

    default = rows[1]  # ESDIRK43 at 1e-5: the point the baseline ratios are taken at
    if moordyn_available():
        md_case = case.updated({"multilink": {"drag_evaluation": "nodes",
                                              "tangential_area": "perimeter"}})
        md_reference = reference_run(md_case)
        md_system = MultiLinkSystem.from_case(md_case)
        print("\nMoorDyn comparison (same cable, drag at nodes on pi d, maneuver only):")
        ours_runs = []
        for tol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9):
            o = SimulationOptions(rtol=tol, atol=tol, output_interval=1.0)
            wall, run = median_time(lambda o=o: simulate(md_system, options=o), 5)
            ours_runs.append((wall, tip_error(run, md_reference), tol))
            print(row(f"  towcable ESDIRK43 tol={tol:g}", wall, duration / wall, run.nfev,
                      ours_runs[-1][1]))
        for dt in (2e-3, 5e-3, 1e-2):
            try:
                md = run_moordyn(md_case, time_step=dt, output_interval=1.0)
                err = tip_error(md, md_reference)
            except Exception:
                err = float("nan")
            if not np.isfinite(err):
                print(f"  MoorDyn RK2 dt={dt:g}: unstable (NaN), beyond its stability limit")
                continue
            matched = [r for r in ours_runs if r[1] <= err]
            entry = {"method": f"MoorDyn RK2 dt={dt:g}", "wall_s": md.wall_time,
                     "rtf": duration / md.wall_time, "tip_error_m": err}
            if matched:
                wall, our_err, tol = min(matched)
                entry["matched_towcable"] = {"tol": tol, "wall_s": wall, "tip_error_m": our_err}
                entry["ratio_at_matched_accuracy"] = md.wall_time / wall
            rows.append(entry)
            print(row(f"  MoorDyn RK2 dt={dt:g}", md.wall_time, duration / md.wall_time, "-",
                      err), end="")
            if matched:
                print(f"   -> {entry['ratio_at_matched_accuracy']:.1f} x towcable at tol "
                      f"{tol:g} (error {our_err:.1e} m)")
            else:
                print("   -> towcable not run that tight")
    print("\nratios of wall time to towcable ESDIRK43 tol=1e-5:")
    for entry in rows:
        if "wall_s" in entry and entry is not default:
            print(f"  {entry['method']:<40} {entry['wall_s'] / default['wall_s']:8.1f} x")
    print(f"peak resident memory of this benchmark process: {peak_rss_mb():.0f} MB")
    path = write_json("case_study", {"rows": rows, "peak_rss_mb": peak_rss_mb()})
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
