"""Benchmark: what the calibration's dynamic fits cost, and the calibrated model's gust
response against the cable's over many seeds.

1. ``towcable calibrate`` on Table 1 (warm kernels): the whole calibration against the
   step fit alone (the baseline, the same training runs, in this process), and the two
   dynamic fits on their own (the swing modes' grid start, the gust terms).
2. The gust table's moderate rows (n = 10, 3000 m, Dryden) over 24 seeds x 600 s, flown
   on the calibrated model and on the cable, serial on one core: the ratio of their
   pooled tip RMS behind and below (docs/calibration.md quotes it), beside the ratio of
   their spectral answers for a record that long, which the Monte Carlo converges to.

    python benchmarks/gust_calibration.py [cost|seeds]...
"""

from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from _common import write_json

from towcable.case.case import Case

SEEDS = 24


def bench_cost() -> dict[str, Any]:
    from towcable.analysis import gust_calibration as gc
    from towcable.matching import calibration as steps

    case = Case()
    steps.calibrate(case)  # warm the kernels
    started = time.perf_counter()
    plain = steps.calibrate(case)
    baseline = time.perf_counter() - started
    started = time.perf_counter()
    whole = gc.calibrate(case)
    total = time.perf_counter() - started
    started = time.perf_counter()
    gc.CableSwing(case).start(plain)
    swing = time.perf_counter() - started
    started = time.perf_counter()
    gc.fit_gust_terms(case, replace(whole, gust=None))
    gust = time.perf_counter() - started
    print(f"calibrate, Table 1: step fit alone {baseline:.1f} s; with the swing damping and "
          f"the gust terms {total:.1f} s ({total / baseline:.1f}x); the swing modes' grid "
          f"start {swing:.2f} s, the gust terms {gust:.2f} s")
    return {"step_fit_s": baseline, "calibrate_s": total, "ratio": total / baseline,
            "swing_start_s": swing, "gust_terms_s": gust}


def bench_seeds() -> dict[str, Any]:
    from towcable.analysis import gust_calibration as gc
    from towcable.analysis.spectral_gusts import spectral_study
    from towcable.sweeps.gust_study import run_gust_study

    base = Case().updated({"cable": {"elements": 10}})
    calibration = gc.calibrate(base)
    out: dict[str, Any] = {}
    for speed in (45.0, 60.0):
        case = base.updated({"tow": {"altitude": 3000.0, "speed": speed},
                             "maneuver": {"duration": 600.0, "aircraft_acceleration": []},
                             "environment": {"turbulence": {"model": "dryden",
                                                            "intensity": "moderate"}}})
        started = time.perf_counter()
        with tempfile.TemporaryDirectory() as folder:
            study = run_gust_study(case, Path(folder) / "gusts", SEEDS, workers=1,
                                   calibration=calibration)
        wall = time.perf_counter() - started
        spectral = spectral_study(case, calibration)
        row: dict[str, Any] = {"seconds": wall}
        for output in ("tip_behind", "tip_below"):
            mc = (study.statistics["calibrated"][f"{output}_rms_m"]
                  / study.statistics["multi"][f"{output}_rms_m"])
            closed = (spectral["calibrated"].record_rms[output]
                      / spectral["multi"].record_rms[output])
            row[output] = {"monte_carlo_ratio": mc, "spectral_ratio": closed}
            print(f"{speed:g} m/s moderate, {output}: calibrated / cable {mc - 1:+.1%} over "
                  f"{SEEDS} seeds x 600 s, {closed - 1:+.1%} in closed form ({wall:.0f} s)")
        out[f"{speed:g}"] = row
    return out


def main(which: list[str]) -> None:
    chosen = which or ["cost", "seeds"]
    out: dict[str, Any] = {}
    for name in chosen:
        out[name] = {"cost": bench_cost, "seeds": bench_seeds}[name]()
    write_json("gust_calibration", out)


if __name__ == "__main__":
    main(sys.argv[1:])
