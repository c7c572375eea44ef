"""Benchmark: what an orbit's stability and a branch diagram cost.

The issue's targets: one orbit's stability at n = 50 under a second, and the branch
diagram over a decade of turn radius at n = 30 under a minute.  Baseline, in the same
process: the orbit solve itself (continuation from the straight tow and Newton), which
the stability needs first.  Each figure is the best of three.

    python benchmarks/orbits.py
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from _common import write_json

import towcable as tc
from towcable.analysis.branches import branch_diagram
from towcable.control.stability import orbit_stability
from towcable.statics.orbit import orbit_equilibrium


def best(job: Callable[[], Any], repeats: int = 3) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(repeats):
        started = time.perf_counter()
        out = job()
        times.append(time.perf_counter() - started)
    return min(times), out


def main() -> None:
    case = tc.Case().updated({"tow": {"path": "circle", "turn_radius": 500.0, "speed": 50.0},
                              "cable": {"length": 3000.0, "elements": 50}})
    orbit_stability(case.updated({"cable": {"elements": 4}}))  # compile the kernels
    solve, orbit = best(lambda: orbit_equilibrium(case))
    verdict_time, verdict = best(lambda: orbit_stability(case, orbit=orbit))
    diagram_case = tc.Case().updated({"tow": {"path": "circle", "turn_radius": 2000.0},
                                      "cable": {"elements": 30}})
    diagram_time, diagram = best(lambda: branch_diagram(diagram_case, "turn_radius", 600.0,
                                                        6000.0, 40), repeats=1)
    rows = {
        "orbit solve, n = 50 (baseline)": (solve, 1.0),
        "stability of that orbit, n = 50": (verdict_time, verdict_time / solve),
        f"branch diagram 600-6000 m, n = 30 ({len(diagram.points)} orbits)":
            (diagram_time, diagram_time / solve),
    }
    print(f"{'job':<58}{'wall [s]':>10}{'x solve':>9}")
    for name, (wall, ratio) in rows.items():
        print(f"{name:<58}{wall:>10.3f}{ratio:>9.2f}")
    print(f"leading eigenvalue {verdict.leading_eigenvalue:.5f} 1/s, stable {verdict.stable}")
    write_json("orbits", {name: {"wall_s": w, "ratio": r} for name, (w, r) in rows.items()})


if __name__ == "__main__":
    main()
