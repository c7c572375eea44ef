"""Benchmark: the tip-height LQR flown on the multi-link cable (closed loop, 300 s).

The ``[control]`` task of the built-in case (a 100 m step of ``tip_below`` at 10 s, the
LQR designed on the improved model, 0.1 s samples: 3000 commands) flown on the cable at
n = 9 and 50.  For each: wall time (median of 3), real-time factor, right-hand sides,
and how the wall time splits between the compiled integration and the Python around it
(the controller, the measurement, the inputs of each hold).  Baseline in the same
process: the open-loop run of the same length (the case's maneuver, a handful of input
breakpoints instead of 3000).

    python benchmarks/closed_loop.py
"""

from __future__ import annotations

import statistics
import time
from typing import Any

from _common import write_json

import towcable as tc
import towcable.control.closed_loop as loop
from towcable.case.case import builtin_case
from towcable.control.lqr import TipHeightLQR, design
from towcable.systems.multi import MultiLinkSystem

DURATION = 300.0


def fly(case: Any) -> tuple[float, float, tc.Result]:
    """One closed-loop flight: (wall, seconds inside integrate_compiled, result)."""
    c = case.control
    law = TipHeightLQR(design(case), c.tip_below_step, c.step_time, c.limits)
    inside = [0.0]
    original = MultiLinkSystem.integrate_compiled

    def timed(self: MultiLinkSystem, *args: Any, **kwargs: Any) -> Any:
        started = time.perf_counter()
        try:
            return original(self, *args, **kwargs)
        finally:
            inside[0] += time.perf_counter() - started

    MultiLinkSystem.integrate_compiled = timed  # type: ignore[method-assign]
    try:
        started = time.perf_counter()
        result = loop.simulate_closed_loop(tc.make_system(case, "multi"), law, DURATION,
                                           c.sample_time, c.limits)
        wall = time.perf_counter() - started
    finally:
        MultiLinkSystem.integrate_compiled = original  # type: ignore[method-assign]
    if not result.success:
        raise SystemExit(f"closed loop failed: {result.message}")
    return wall, inside[0], result


def median_flight(case: Any) -> tuple[float, float, tc.Result]:
    fly(case)  # compile
    runs = [fly(case) for _ in range(3)]
    runs.sort(key=lambda r: r[0])
    return runs[1]


def main() -> None:
    rows: dict[str, Any] = {}
    for n in (9, 50):
        case = builtin_case().updated({"cable": {"elements": n},
                                       "maneuver": {"duration": DURATION}})
        wall, inside, result = median_flight(case)
        tc.run(case, "multi")
        open_walls = []
        for _ in range(3):
            started = time.perf_counter()
            open_loop = tc.run(case, "multi")
            open_walls.append(time.perf_counter() - started)
        rows[str(n)] = {
            "wall_s": wall, "real_time_factor": DURATION / wall, "nfev": result.nfev,
            "integration_s": inside, "python_share": 1.0 - inside / wall,
            "open_loop_wall_s": statistics.median(open_walls),
            "open_loop_nfev": open_loop.nfev,
        }
        r = rows[str(n)]
        print(f"n = {n}: {wall:.3f} s ({r['real_time_factor']:.0f}x real time), "
              f"{result.nfev} RHS; integration {inside:.3f} s, Python around it "
              f"{100 * r['python_share']:.0f} %")
        print(f"    open loop, same {DURATION:g} s: {r['open_loop_wall_s'] * 1e3:.1f} ms, "
              f"{open_loop.nfev} RHS (closed / open: {result.nfev / open_loop.nfev:.1f}x "
              "RHS)")
    path = write_json("closed_loop", {"duration_s": DURATION, "runs": rows})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
