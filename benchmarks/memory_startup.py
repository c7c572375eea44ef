"""Benchmark: memory of a long fine run, and start-up of the command line.

1. n = 500, 3600 s simulated, sampled at 10 Hz, in a fresh process: peak resident memory
   (target < 500 MB; outputs are reduced piece by piece, node positions not kept).
2. `towcable simulate --model multi` twice in new processes: the second reuses numba's
   on-disk cache (target < 2 s end to end).

    python benchmarks/memory_startup.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

from _common import write_json

LONG_RUN = """
import json, resource, time
from towcable.case import builtin_case
from towcable.simulation import SimulationOptions, simulate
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
    startups = []
    with tempfile.TemporaryDirectory() as folder:
        # A fresh numba cache folder: the first run compiles and caches, the second
        # loads the cached kernels (as every run after an install does).
        env = {**os.environ, "NUMBA_CACHE_DIR": f"{folder}/numba-cache"}
        for attempt in (1, 2):
            started = time.perf_counter()
            subprocess.run(["towcable", "simulate", "--model", "multi", "--out",
                            f"{folder}/run{attempt}"], check=True, capture_output=True,
                           env=env)
            startups.append(time.perf_counter() - started)
            print(f"towcable simulate --model multi, run {attempt} in a new process: "
                  f"{startups[-1]:.2f} s end to end")
    path = write_json("memory_startup", {"long_run": long_run, "startup_s": startups})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
