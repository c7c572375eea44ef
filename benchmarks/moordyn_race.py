"""Benchmark: towcable against MoorDyn at its best, at matched tip accuracy.

The same cable in air (drag at nodes on pi d, MoorDyn's convention), a held-out doublet
(+-5 m/s), maneuver only (MoorDyn's spin-up excluded), n = 9 and n = 50.  For MoorDyn
every time scheme it offers is run on a ladder of time steps; unstable runs (NaN or a
tip error above 1 m) are dropped, so each scheme is timed at its largest stable step and
below.  towcable runs both its compiled integrators (ESDIRK43, the default, and TRBDF2) on
a ladder of tolerances two to two-and-a-half apart.  The reference is towcable ESDIRK43
at rtol 1e-10 (which MoorDyn confirms to 1e-4 m, its coupling floor).  For every MoorDyn
run the ratio is taken against towcable's *fastest* run (any method, any tolerance) that
is at least as accurate, re-timed right after the MoorDyn run (the machine's speed
drifts); the headline is MoorDyn's fastest run that meets 1 cm, and the
best ratio any MoorDyn configuration achieves.

    python benchmarks/moordyn_race.py            # n = 9, 20, 50 and 100
    python benchmarks/moordyn_race.py 9 50       # chosen n
"""

from __future__ import annotations

import sys

import numpy as np
from _common import median_time, row, tip_error, write_json

from towcable.case.case import builtin_case
from towcable.output.crosscheck import MOORDYN_SCHEMES, moordyn_available, run_moordyn
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

DOUBLET = [[10.0, 20.0, 0.5], [20.0, 40.0, -0.5], [40.0, 50.0, 0.5]]
STEPS = (2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 5e-4)
TOLERANCES = (1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7,
              1e-7, 1e-8)
METHODS = ("ESDIRK43", "TRBDF2")
TARGET = 0.01  # m


def race(n: int) -> dict[str, object]:
    case = builtin_case().updated({
        "cable": {"elements": n},
        "multilink": {"drag_evaluation": "nodes", "tangential_area": "perimeter"},
        "maneuver": {"duration": 120.0, "aircraft_acceleration": DOUBLET}})
    duration = case.maneuver.duration
    system = MultiLinkSystem.from_case(case)
    reference = simulate(system, options=SimulationOptions(method="ESDIRK43", rtol=1e-10,
                                                           atol=1e-10, output_interval=1.0))
    print(f"\nn = {n}: doublet +-5 m/s, {duration:g} s, maneuver only")
    ours = []
    for method in METHODS:
        for tol in TOLERANCES:
            if method == "TRBDF2" and tol > 1e-4:
                continue  # errors of centimetres and more
            opts = SimulationOptions(method=method, rtol=tol, atol=tol, output_interval=1.0)
            wall, run = median_time(lambda o=opts: simulate(system, options=o), 5)
            ours.append({"method": method, "tol": tol, "wall_s": wall,
                         "tip_error_m": tip_error(run, reference), "rhs_evaluations": run.nfev})
            print(row(f"towcable {method} tol={tol:g}", wall, duration / wall, run.nfev,
                      ours[-1]["tip_error_m"]))
    theirs = []
    for scheme in MOORDYN_SCHEMES:
        for dt in STEPS:
            try:
                md = run_moordyn(case, time_step=dt, output_interval=1.0, time_scheme=scheme)
                err = tip_error(md, reference)
            except Exception as exc:  # MoorDyn stops on a NaN state: unstable at this dt
                print(f"  MoorDyn {scheme} dt={dt:g}: failed ({type(exc).__name__}: "
                      f"{str(exc)[:60]})")
                continue
            if not np.isfinite(err) or err > 1.0:
                print(f"  MoorDyn {scheme} dt={dt:g}: unstable")
                continue
            matched = [o for o in ours if o["tip_error_m"] <= err]
            entry: dict[str, object] = {"scheme": scheme, "dt": dt, "wall_s": md.wall_time,
                                        "tip_error_m": err}
            text = row(f"  MoorDyn {scheme} dt={dt:g}", md.wall_time, duration / md.wall_time,
                       "-", err)
            if matched:
                best = min(matched, key=lambda o: o["wall_s"])
                # Re-timed right after MoorDyn: this machine's speed drifts by tens of per
                # cent over a minute, so the ratio is taken between neighbouring timings.
                opts = SimulationOptions(method=best["method"], rtol=best["tol"],
                                         atol=best["tol"], output_interval=1.0)
                paired, _ = median_time(lambda o=opts: simulate(system, options=o), 5)
                entry["towcable_wall_s"] = paired
                entry["ratio"] = md.wall_time / paired
                entry["towcable_tol"] = best["tol"]
                entry["towcable_method"] = best["method"]
                text += (f"   {entry['ratio']:.1f}x (towcable {best['method']} "
                         f"tol {best['tol']:g})")
            theirs.append(entry)
            print(text)
    meeting = [e for e in theirs if e["tip_error_m"] <= TARGET and "ratio" in e]
    fastest = min(meeting, key=lambda e: e["wall_s"]) if meeting else None
    best_ratio = min((e for e in theirs if "ratio" in e), key=lambda e: e["ratio"],
                     default=None)
    if fastest is not None:
        print(f"MoorDyn's fastest run within {TARGET} m: {fastest['scheme']} "
              f"dt={fastest['dt']:g}, {fastest['wall_s']:.3g} s -> towcable "
              f"({fastest['towcable_method']}, tol {fastest['towcable_tol']:g}) "
              f"{fastest['ratio']:.1f}x faster at matched accuracy")
    if best_ratio is not None:
        print(f"MoorDyn's best ratio over all its runs: {best_ratio['scheme']} "
              f"dt={best_ratio['dt']:g}: towcable ({best_ratio['towcable_method']}, tol "
              f"{best_ratio['towcable_tol']:g}) {best_ratio['ratio']:.1f}x faster")
    return {"n": n, "towcable": ours, "moordyn": theirs, "fastest_within_1cm": fastest,
            "best_ratio": best_ratio}


def main() -> None:
    if not moordyn_available():
        raise SystemExit("moordyn is not installed: pip install 'towcable[crosscheck]'")
    sizes = [int(a) for a in sys.argv[1:]] or [9, 20, 50, 100]
    results = [race(n) for n in sizes]
    path = write_json("moordyn_race", {"races": results})
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
