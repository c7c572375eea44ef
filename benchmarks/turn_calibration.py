"""Benchmark: the turn calibration and the cost of its scheduled pendulum.

Table 1 (n = 9) trained on 1000, 2000 and 4000 m, held out 3000 m.  Printed:

* the calibration's wall time (one call, kernels already compiled);
* the turn into and out of R = 3000 m flown on the 3-D cable (the baseline), on the
  turn-matched pendulum and on the calibrated one: median wall times, the ratio to the
  cable's and each model's largest tip error against it;
* the pendulum kernel's cost per right-hand side, scheduled against constant.

    python benchmarks/turn_calibration.py
"""

from __future__ import annotations

import time

import numpy as np
from _common import median_time, write_json

from towcable.analysis.gust_calibration import calibrate_turns
from towcable.case.case import builtin_case
from towcable.kernels import spherical_pendulum as sp
from towcable.matching.orbit import orbit_match
from towcable.matching.turn_study import turn_case
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi_3d import SpatialMultiLinkSystem
from towcable.systems.pendulum_3d import SphericalPendulumSystem

KEYS = ("tip_behind", "tip_lateral", "tip_below")


def _per_call(system: SphericalPendulumSystem, calls: int = 200_000) -> float:
    coef, lefts = system.profile.pieces(30.0, 30.0)
    constants = system.kernel_constants()
    q = system.initial_state()
    sp.pendulum_rhs(30.0, q, coef, lefts, *constants)
    started = time.perf_counter()
    for _ in range(calls):
        sp.pendulum_rhs(30.0, q, coef, lefts, *constants)
    return (time.perf_counter() - started) / calls


def main() -> None:
    case = builtin_case()
    calibrate_turns(case, (1000.0, 2000.0, 4000.0), (3000.0,))  # compile
    started = time.perf_counter()
    turns = calibrate_turns(case, (1000.0, 2000.0, 4000.0), (3000.0,))
    calibration_s = time.perf_counter() - started
    flown = turn_case(case, 3000.0)
    matched = orbit_match(case.updated({"tow": {"path": "circle", "turn_radius": 3000.0}}))
    systems = {"multi": SpatialMultiLinkSystem.from_case(flown),
               "turn_matched": SphericalPendulumSystem(flown, matched.parameters,
                                                       name="turn_matched"),
               "calibrated": SphericalPendulumSystem(flown, turns.parameters,
                                                     name="calibrated")}
    options = {"multi": None, "turn_matched": SimulationOptions(method="DOP853"),
               "calibrated": SimulationOptions(method="DOP853")}
    rows = {}
    truth = None
    for name, system in systems.items():
        wall, run = median_time(lambda s=system, n=name: simulate(s, options=options[n]))
        truth = run if truth is None else truth
        error = max(float(np.max(np.abs(run[k] - truth[k]))) for k in KEYS)
        rows[name] = {"wall_s": wall, "max_tip_error_m": error}
    base = rows["multi"]["wall_s"]
    print(f"turn calibration (3 radii, 3 x 3 grid): {calibration_s:.2f} s")
    print(f"{'model':<14}{'wall [s]':>10}{'x cable':>9}{'max tip error [m]':>19}")
    for name, row in rows.items():
        row["ratio_to_cable"] = row["wall_s"] / base
        print(f"{name:<14}{row['wall_s']:>10.4f}{row['ratio_to_cable']:>9.3f}"
              f"{row['max_tip_error_m']:>19.2f}")
    constant = _per_call(systems["turn_matched"])
    scheduled = _per_call(systems["calibrated"])
    print(f"pendulum right-hand side: constant {constant * 1e6:.2f} us, scheduled "
          f"{scheduled * 1e6:.2f} us ({scheduled / constant:.2f}x)")
    write_json("turn_calibration", {"calibration_s": calibration_s, "runs": rows,
                                    "rhs_constant_s": constant, "rhs_scheduled_s": scheduled})


if __name__ == "__main__":
    main()
