"""Benchmark: what a reel maneuver costs, on counts and wall time.

Right-hand-side evaluations and steps of a 140 s run with a speed doublet
(``[[100, 110, 0.5], [110, 120, -0.5]]`` m/s^2), alone and with 50 m of cable paid out
(the same pulse on the reel) or reeled in (the opposite pulse), for n = 9 ... 500 at the
default tolerances (the issue's target: at most 2x the run without the reel).  Then the
long run: n = 500, 3600 s, the case study's speed changes plus the payout.

    python benchmarks/reel.py
"""

from __future__ import annotations

import time

from _common import write_json

import towcable as tc
from towcable.case.case import builtin_case

PULSE = [[100.0, 110.0, 0.5], [110.0, 120.0, -0.5]]
REEL_IN = [[100.0, 110.0, -0.5], [110.0, 120.0, 0.5]]


def run(n: int, reel: list[list[float]], duration: float = 140.0,
        speed: list[list[float]] | None = None) -> tuple[int, int, float]:
    base = builtin_case()
    maneuver: dict[str, object] = {"duration": duration, "reel_acceleration": reel}
    if speed is not None:
        maneuver["aircraft_acceleration"] = speed
    case = base.updated({"cable": {"elements": n}, "maneuver": maneuver})
    started = time.perf_counter()
    result = tc.run(case, "multi")
    wall = time.perf_counter() - started
    if not result.success:
        raise SystemExit(f"n = {n}: {result.message}")
    return result.nfev, int(result.outputs["elements"][-1]), wall


def main() -> None:
    rows = []
    print(f"{'n':>4} {'doublet':>9} {'+ payout':>9} {'ratio':>6} {'+ reel-in':>10} "
          f"{'ratio':>6}   (RHS evaluations, 140 s)")
    for n in (9, 36, 144, 500):
        plain, _, _ = run(n, [], speed=PULSE)
        out, elements_out, _ = run(n, PULSE, speed=PULSE)
        back, elements_in, _ = run(n, REEL_IN, speed=PULSE)
        rows.append({"n": n, "doublet_nfev": plain, "payout_nfev": out,
                     "payout_ratio": out / plain, "reel_in_nfev": back,
                     "reel_in_ratio": back / plain, "elements_after_payout": elements_out,
                     "elements_after_reel_in": elements_in})
        print(f"{n:>4} {plain:>9} {out:>9} {out / plain:>6.2f} {back:>10} "
              f"{back / plain:>6.2f}")
    long_plain = run(500, [], duration=3600.0)
    long_reel = run(500, PULSE, duration=3600.0)
    print(f"n = 500, 3600 s, case-study speed changes: {long_plain[2]:.1f} s wall "
          f"({long_plain[0]} RHS); with the payout {long_reel[2]:.1f} s ({long_reel[0]} RHS, "
          f"ratio {long_reel[0] / long_plain[0]:.2f})")
    path = write_json("reel", {"rows": rows, "long_run": {
        "plain_wall_s": long_plain[2], "plain_nfev": long_plain[0],
        "reel_wall_s": long_reel[2], "reel_nfev": long_reel[0]}})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
