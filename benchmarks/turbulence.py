"""Benchmark: what turbulence costs the multi-link cable, and what its field costs.

A 600 s run of the Table 1 cable (n = 50) under a doublet train (+-0.2 m/s^2 for 5 s
each, every 40 s, so that the still-air cable keeps moving the whole time), in still
air and in moderate Dryden and von Kármán turbulence (tow.altitude = 3000 m, default
resolution 10 m), at the default tolerance (rtol = atol = 1e-8), each the best of three
in this process; then the time to generate a 3600 s field.  The issue's target: at most
3 times the still-air run.

    python benchmarks/turbulence.py
"""

from __future__ import annotations

import time

from _common import write_json

import towcable as tc
from towcable.case.case import builtin_case
from towcable.case.params import Turbulence
from towcable.case.turbulence import generate

DURATION = 600.0


def doublets(duration: float) -> list[list[float]]:
    out = []
    for k in range(int(duration // 40)):
        t0 = 40.0 * k + 5.0
        out += [[t0, t0 + 5.0, 0.2], [t0 + 5.0, t0 + 10.0, -0.2]]
    return out


def best(case: tc.Case, repeats: int = 3) -> tuple[float, int]:
    times, nfev = [], 0
    for _ in range(repeats):
        started = time.perf_counter()
        result = tc.run(case, "multi")
        times.append(time.perf_counter() - started)
        assert result.success, result.message
        nfev = result.nfev
    return min(times), nfev


def main() -> None:
    base = builtin_case().updated({
        "cable": {"elements": 50}, "tow": {"altitude": 3000.0},
        "maneuver": {"duration": DURATION, "aircraft_acceleration": doublets(DURATION)}})
    tc.run(base.updated({"maneuver": {"duration": 20.0, "aircraft_acceleration": []}}), "multi")
    still_time, still_nfev = best(base)
    results = {"still": {"wall_s": still_time, "rhs": still_nfev}}
    print(f"{'run':<28}{'wall [s]':>10}{'RHS':>10}{'x still':>9}")
    print(f"{'still air':<28}{still_time:>10.2f}{still_nfev:>10}{1.0:>9.2f}")
    for model in ("dryden", "von_karman"):
        case = base.updated({"environment": {"turbulence": {
            "model": model, "intensity": "moderate", "seed": 1}}})
        wall, nfev = best(case)
        results[model] = {"wall_s": wall, "rhs": nfev, "ratio": wall / still_time}
        print(f"{'moderate ' + model:<28}{wall:>10.2f}{nfev:>10}{wall / still_time:>9.2f}")
    settings = Turbulence(model="dryden", intensity="moderate", seed=99)
    generate(settings, 3000.0, 1600.0, 100.0)  # scipy.fft loaded
    started = time.perf_counter()
    field = generate(settings, 3000.0, 1600.0, 3600 * 45.0 * 1.5, behind=1600.0)
    gen = time.perf_counter() - started
    results["field_3600s"] = {"wall_s": gen, "layers": int(field.unit.shape[0]),
                              "samples": int(field.unit.shape[1])}
    print(f"3600 s field ({field.unit.shape[0]} layers x {field.unit.shape[1]} samples): "
          f"{gen * 1e3:.0f} ms")
    print(f"wrote {write_json('turbulence', results)}")


if __name__ == "__main__":
    main()
