"""Benchmark: memory of a long fine run, and start-up of the command line.

1. n = 500, 3600 s simulated, sampled at 10 Hz, in a fresh process: peak resident memory
   (target < 500 MB; outputs are reduced piece by piece, node positions not kept).
2. Warm start (numba's on-disk cache filled): `towcable simulate --model multi` with and
   without its PNG, `towcable --help` and bare Python, each the median of 7 new
   processes (target < 1 s); and the phases of a warm run timed inside one process.
   The baseline in the same run is numba's floor: a process that only imports numpy and
   numba and initialises numba's CPU target (which every cached kernel's first call does,
   and which imports scipy.linalg for numba's BLAS check); what a command takes beyond it
   is towcable's.

    python benchmarks/memory_startup.py
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from _common import write_json

LONG_RUN = """
import json, resource, time
from towcable.case.case import builtin_case
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem
case = builtin_case().updated({"cable": {"elements": 500}, "maneuver": {"duration": 3600.0}})
started = time.perf_counter()
run = simulate(MultiLinkSystem.from_case(case),
               options=SimulationOptions(rtol=1e-6, atol=1e-6, output_interval=0.1))
wall = time.perf_counter() - started
print(json.dumps({"success": run.success, "samples": int(run.t.size), "wall_s": wall,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def main() -> None:
    proc = subprocess.run([sys.executable, "-c", LONG_RUN], capture_output=True, text=True,
                          check=True)
    long_run = json.loads(proc.stdout.strip().splitlines()[-1])
    print(f"n = 500, 3600 s at 10 Hz: {long_run['samples']} samples, "
          f"{long_run['wall_s']:.1f} s wall, peak RSS {long_run['peak_rss_mb']:.0f} MB "
          f"(real-time factor {3600 / long_run['wall_s']:.0f})")
    # Start-up: medians of 7 new processes each, after one run that fills numba's cache.
    # Bytecode is cached as on a user's machine, but in a folder of this run's own
    # (PYTHONPYCACHEPREFIX), so nothing is written beside the sources; the caller's
    # environment is not changed.
    cache = tempfile.mkdtemp(prefix="towcable-pycache-")
    atexit.register(shutil.rmtree, cache, True)
    env = {**{k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"},
           "PYTHONPYCACHEPREFIX": cache}
    script = shutil.which("towcable") or "towcable"
    real = os.path.join(os.path.dirname(sys.executable), "towcable")
    if os.path.exists(real):
        script = real  # not a pyenv shim (which adds its own start-up)
    floor = ("import numpy, numba; from numba.core.registry import cpu_target; "
             "cpu_target.target_context.refresh()")
    phases = ("import time; t0 = time.perf_counter(); import numpy, numba; "
              "t1 = time.perf_counter(); from numba.core.registry import cpu_target; "
              "cpu_target.target_context.refresh(); t2 = time.perf_counter(); "
              "import towcable as tc; case = tc.builtin_case(); t3 = time.perf_counter(); "
              "tc.run(case, 'multi'); t4 = time.perf_counter(); tc.run(case, 'multi'); "
              "t5 = time.perf_counter(); "
              "import matplotlib.figure, matplotlib.backends.backend_agg; "
              "t6 = time.perf_counter(); import json; print(json.dumps({"
              "'numpy_numba_import_s': t1 - t0, 'numba_target_init_s': t2 - t1, "
              "'towcable_import_and_case_s': t3 - t2, 'multi_first_run_s': t4 - t3, "
              "'multi_second_run_s': t5 - t4, 'matplotlib_import_s': t6 - t5}))")
    startup: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as folder:
        # A fresh numba cache: the first run compiles and caches the kernels (as the first
        # run after an install does); every later run loads them.
        env["NUMBA_CACHE_DIR"] = f"{folder}/numba-cache"
        commands = {
            "simulate_multi": [script, "simulate", "--model", "multi", "--out", f"{folder}/r"],
            "simulate_multi_no_plot": [script, "simulate", "--model", "multi", "--no-plot",
                                       "--out", f"{folder}/q"],
            "help": [script, "--help"],
            "numba_floor": [sys.executable, "-c", floor],
            "python_only": [sys.executable, "-c", "pass"],
        }
        started = time.perf_counter()
        subprocess.run(commands["simulate_multi"], check=True, capture_output=True, env=env)
        startup["first_run_fresh_cache"] = time.perf_counter() - started
        print(f"first run, fresh numba cache (compiles): {startup['first_run_fresh_cache']:.1f} s")
        # Interleaved rounds, so that a drift of the machine hits every command alike.
        times: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(7):
            for name, command in commands.items():
                started = time.perf_counter()
                subprocess.run(command, check=True, capture_output=True, env=env)
                times[name].append(time.perf_counter() - started)
        for name, command in commands.items():
            startup[name] = statistics.median(times[name])
            label = name if name in ("numba_floor", "python_only") else " ".join(command[1:])
            print(f"{label.replace(folder, '.'):>52}: "
                  f"{startup[name]:.2f} s end to end (median of 7)")
        for name in ("simulate_multi", "simulate_multi_no_plot"):
            print(f"{name} beyond numba's floor: "
                  f"{startup[name] - startup['numba_floor']:.2f} s")
        parts = [json.loads(subprocess.run([sys.executable, "-c", phases], check=True,
                                           capture_output=True, text=True, env=env
                                           ).stdout) for _ in range(5)]
    breakdown = {key: statistics.median(p[key] for p in parts) for key in parts[0]}
    print("phases of a warm run in one process (median of 5): " + ", ".join(
        f"{key} {value:.3f} s" for key, value in breakdown.items()))
    path = write_json("memory_startup", {"long_run": long_run, "startup_s": startup,
                                          "phases_s": breakdown})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
