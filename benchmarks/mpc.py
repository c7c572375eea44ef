"""Benchmark: MPC against the LQR on the default task, flown on the multi-link cable.

The [control] task (raise the tip 100 m with the reel at 10 s, 200 s at 0.1 s samples)
with ``[control.mpc] max_overshoot = 5``: the LQR and the MPC, each designed on the
improved, the calibrated and the single model, flown on the 9-element cable.  Prints the final
error, overshoot, settling time (2 m band), the top tension range, the MPC's solve times
(median and largest) and failed solves, and the wall time of the whole 200 s loop.

Then the MPC's solvers raced on the improved design in one process: CasADi's SQP with
the PIQP QP solver (the default) and with qrqp, against IPOPT warm-started from the
shifted solution
(mu_init 1e-3, bound pushes 1e-9, multipliers carried over) and IPOPT with the shifted
primal guess only (no multipliers).

    python benchmarks/mpc.py
"""

from __future__ import annotations

import time

import numpy as np
from _common import write_json

import towcable as tc
from towcable.control.closed_loop import simulate_closed_loop
from towcable.control.lqr import controller_for, design
from towcable.control.mpc import TipHeightMPC, design_mpc
from towcable.matching import calibration as cb
from towcable.studies.control import metrics


def fly(case: tc.Case, designed) -> dict:
    c = case.control
    controller = controller_for(case, designed)
    started = time.perf_counter()
    run = simulate_closed_loop(tc.make_system(case, "multi"), controller, c.duration,
                               c.sample_time, c.limits)
    wall = time.perf_counter() - started
    reference = np.array([controller.reference(t) for t in run.t])
    out = metrics(run, reference, c.tip_below_step, c.step_time, True)
    out["wall_s"] = wall
    if hasattr(controller, "statistics"):
        out.update(controller.statistics())
    return out


def main() -> None:
    base = tc.builtin_case()
    cal = cb.calibrate(base)
    case = base.updated({"control": {"controller": "mpc", "mpc": {"max_overshoot": 5.0}}})
    rows = {}
    print(f"{'controller':<11}{'design':<11}{'final':>7}{'over':>7}{'settle':>8}"
          f"{'tension [N]':>14}{'median':>9}{'max':>8}{'failed':>7}{'wall':>7}")
    for design_name, calibration in (("improved", None), ("calibrated", cal),
                                     ("single", None)):
        model = "single" if design_name == "single" else "improved"
        started = time.perf_counter()
        built = {"lqr": design(case, model, calibration),
                 "mpc": design_mpc(case, model, calibration)}
        build = time.perf_counter() - started
        for kind, designed in built.items():
            m = fly(case, designed)
            m["design_s"] = build
            rows[f"{kind} {design_name}"] = m
            settle = "-" if m["settling_time_s"] is None else f"{m['settling_time_s']:.1f}"
            solve = (f"{1e3 * m['solve_time_median_s']:8.1f}ms{1e3 * m['solve_time_max_s']:6.0f}"
                     f"ms{m['failed_solves']:7d}" if kind == "mpc" else f"{'-':>9}{'-':>8}"
                     f"{'-':>7}")
            print(f"{kind:<11}{design_name:<11}{m['final_error_m']:7.2f}"
                  f"{m['max_overshoot_m']:7.1f}{settle:>8}"
                  f"{m['min_top_tension_N']:8.0f}..{m['max_top_tension_N']:.0f}{solve}"
                  f"{m['wall_s']:7.1f}")
    print("\nsolvers on the improved design (the same task, flown on the cable):")
    races = {}
    for label, solver, warm in (("sqp (piqp)", "sqp", True), ("sqp (qrqp)", "qrqp", True),
                                ("ipopt warm", "ipopt", True),
                                ("ipopt, primal only", "ipopt", False)):
        chosen = case.updated({"control": {"mpc": {"solver": solver}}})
        c = chosen.control
        controller = TipHeightMPC(design_mpc(chosen, "improved"), c.tip_below_step,
                                  c.step_time, c.limits, samples=2000,
                                  warm_multipliers=warm)
        started = time.perf_counter()
        run = simulate_closed_loop(tc.make_system(chosen, "multi"), controller,
                                   c.duration, c.sample_time, c.limits)
        wall = time.perf_counter() - started
        stats = controller.statistics()
        races[label] = {**stats, "wall_s": wall, "success": run.success,
                        "final_tip_below_m": float(run.tip_below[-1])}
    reference = races["sqp (piqp)"]
    for label, r in races.items():
        print(f"  {label:<19} median {1e3 * r['solve_time_median_s']:6.1f} ms, max "
              f"{1e3 * r['solve_time_max_s']:6.0f} ms, failed {r['failed_solves']:4d}, "
              f"loop {r['wall_s']:5.1f} s ({r['wall_s'] / reference['wall_s']:.1f}x sqp); "
              f"final tip_below {r['final_tip_below_m']:.3f} m")
    print(f"wrote {write_json('mpc', {'task': rows, 'solvers': races})}")


if __name__ == "__main__":
    main()
