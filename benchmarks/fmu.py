"""Benchmark: FMU export (target under 5 s) and the exported models run in FMPy.

For single, improved and calibrated (Table 1): the export's wall time with the C compile
and without it (``--sources-only``, the baseline), each the median of 3; then the case
study flown by FMPy (Model Exchange with CVode at rtol 1e-10, Co-Simulation at a 0.01 s
step) against towcable's own run of the same model: wall times, their ratio, and the
largest tip difference.

    python benchmarks/fmu.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from _common import median_time, write_json
from fmpy import simulate_fmu

import towcable as tc
from towcable.matching import calibration as cb
from towcable.output.fmu import export_fmu

STEPS = np.array([(0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (10.0, 0.5, 0.0), (30.0, 0.5, 0.0),
                  (30.0, 0.0, 0.0), (300.0, 0.0, 0.0)],
                 dtype=[("time", float), ("aircraft_acceleration", float),
                        ("reel_acceleration", float)])


def median_wall(run, repeats: int = 3) -> float:
    return median_time(run, repeats)[0]


def main() -> None:
    case = tc.builtin_case()
    cal = cb.calibrate(case)
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, model, calibration in (("single", "single", None),
                                         ("improved", "improved", None),
                                         ("calibrated", "calibrated", cal)):
            path = Path(folder) / f"{name}.fmu"
            compiled = median_wall(lambda m=model, p=path, c=calibration: export_fmu(
                case, m, p, calibration=c))
            sources = median_wall(lambda m=model, c=calibration: export_fmu(
                case, m, Path(folder) / "s.fmu", calibration=c, sources_only=True))
            ours_wall = median_wall(lambda m=model, c=calibration: tc.run(
                case, m, calibration=c))
            reference = tc.run(case, model, calibration=calibration,
                               options=tc.SimulationOptions(rtol=1e-11, atol=1e-11,
                                                            output_interval=0.5))
            row = {"export_s": compiled, "export_sources_only_s": sources,
                   "towcable_run_s": ours_wall}
            for kind, options in (("ModelExchange", {"solver": "CVode",
                                                     "relative_tolerance": 1e-10,
                                                     "output_interval": 0.5}),
                                  ("CoSimulation", {"output_interval": 0.01})):
                started = time.perf_counter()
                run = simulate_fmu(str(path), fmi_type=kind, stop_time=300.0, input=STEPS,
                                   output=["tip_behind", "tip_below"], **options)
                wall = time.perf_counter() - started
                error = max(float(np.max(np.abs(np.interp(reference.t, run["time"],
                                                          run[k]) - reference[k])))
                            for k in ("tip_behind", "tip_below"))
                row[kind] = {"wall_s": wall, "tip_error_m": error}
            rows[name] = row
            print(f"{name:>10}: export {compiled:.2f} s (sources only {sources:.2f} s, "
                  f"compile {compiled - sources:.2f} s); towcable run {1e3 * ours_wall:.2f} ms;"
                  f" FMPy ME {row['ModelExchange']['wall_s']:.3f} s "
                  f"({row['ModelExchange']['wall_s'] / ours_wall:.0f}x, tip "
                  f"{row['ModelExchange']['tip_error_m']:.1e} m), CS 0.01 s "
                  f"{row['CoSimulation']['wall_s']:.3f} s "
                  f"({row['CoSimulation']['wall_s'] / ours_wall:.0f}x, tip "
                  f"{row['CoSimulation']['tip_error_m']:.1e} m)")
    print(f"wrote {write_json('fmu', rows)}")


if __name__ == "__main__":
    main()
