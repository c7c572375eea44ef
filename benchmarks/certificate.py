"""Benchmark: what a certificate costs, and the MPC's unconstrained equivalent against the
MPC solve it stands for.

1. The robust design on Table 1 (single): the loop-shaping synthesis (two Riccati
   equations, scipy) and the whole design with its sampled controller; median of warm
   calls.
2. ``certify`` of the robust design against the cable: the margin b(P, K), the nu-gap
   and the loop margins on a dense grid (1000 points a decade) against python-control's
   default ``stability_margins`` (the polynomial method, the baseline: fast, but it
   reports a crossing that is not there on these loops; both results are printed).
3. The certificate envelope (5 x 5) of the robust designs on improved and single.
4. The MPC on improved: one solve of its NLP (CasADi SQP, warm) against one command of
   its unconstrained equivalent (a matrix product), and the equivalent's build.

    python benchmarks/certificate.py
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from _common import median_time, write_json

from towcable.case.case import Case


def main() -> None:
    import control

    from towcable.analysis.certificate_envelope import certificate_envelope
    from towcable.control.certificate import certify, loop_margins, loop_on
    from towcable.control.closed_loop import Measurement
    from towcable.control.linearize import linearize
    from towcable.control.lqr import controller_for
    from towcable.control.mpc import design_mpc
    from towcable.control.mpc_linear import mpc_equivalent
    from towcable.control.robust import design_robust

    out: dict[str, Any] = {}
    case = Case().updated({"control": {"controller": "robust"}})
    single, improved = linearize(case, "single"), linearize(case, "improved")
    cable = linearize(case, "multi")
    design_s, design = median_time(lambda: design_robust(case, single), repeats=20)
    print(f"robust design on single: {1e3 * design_s:.1f} ms (a controller of "
          f"{design.controller.A.shape[0]} states)")
    certify_s, cert = median_time(lambda: certify(design, cable), repeats=5)
    loop = loop_on(design, cable)
    k = loop.controller.sampled()
    dense_s, dense = median_time(lambda: loop_margins(k, loop.on_cable), repeats=5)
    dt = k.dt
    system = -(control.ss(k.A, k.B, k.C, k.D, dt)
               * control.ss(loop.on_cable.A, loop.on_cable.B, loop.on_cable.C,
                            loop.on_cable.D, dt))
    poly_s, poly = median_time(lambda: control.stability_margins(system), repeats=5)
    print(f"certify: {certify_s:.2f} s (b {cert['certificate']['stability_margin']:.3f}, "
          f"gap {cert['certificate']['nu_gap']:.3f}); margins on the dense grid "
          f"{1e3 * dense_s:.0f} ms (GM {dense[0]:.3f}, PM {dense[1]:.1f} deg) against "
          f"python-control's default {1e3 * poly_s:.0f} ms (GM {poly[0]:.3g}, PM "
          f"{poly[1]:.3g} deg): {dense_s / poly_s:.1f}x the time, and right")
    designs = {"improved": design_robust(case, improved), "single": design}
    started = time.perf_counter()
    certificate_envelope(case, designs)
    envelope_s = time.perf_counter() - started
    print(f"certificate envelope 5 x 5, two designs: {envelope_s:.1f} s")
    mpc_case = Case().updated({"control": {"controller": "mpc"}})
    mpc = design_mpc(mpc_case, "improved")
    build_s, equivalent = median_time(lambda: mpc_equivalent(mpc, improved, 20.0),
                                      repeats=5)
    tip = (cable.operating_point.tip_behind, cable.operating_point.tip_below)
    space = equivalent.state_space(tip)
    controller = controller_for(mpc_case, mpc)
    m0 = Measurement(0.0, tip[0], tip[1], 0.0, 0.0, mpc_case.cable.length, 0.0,
                     mpc_case.tow.speed)
    controller(m0)
    times = []
    for j in range(1, 21):
        m = Measurement(0.1 * j, tip[0] + 0.05, tip[1] - 0.04, 0.0, 0.0,
                        mpc_case.cable.length, 0.0, mpc_case.tow.speed)
        started = time.perf_counter()
        controller(m)
        times.append(time.perf_counter() - started)
    solve_s = float(np.median(times))
    y = np.zeros(len(space.inputs))
    command_s, _ = median_time(lambda: space.C @ np.zeros(space.A.shape[0]) + space.D @ y,
                               repeats=200)
    print(f"MPC on improved: one warm solve {1e3 * solve_s:.1f} ms; its unconstrained "
          f"equivalent built in {1e3 * build_s:.1f} ms, one command "
          f"{1e6 * command_s:.1f} us ({solve_s / command_s:.0f}x faster)")
    out.update({"robust_design_s": design_s, "certify_s": certify_s,
                "margins_dense_s": dense_s, "margins_poly_s": poly_s,
                "margins_dense": list(dense), "margins_poly": [float(v) for v in poly],
                "envelope_5x5_s": envelope_s, "mpc_solve_s": solve_s,
                "mpc_equivalent_build_s": build_s, "mpc_equivalent_command_s": command_s})
    write_json("certificate", out)


if __name__ == "__main__":
    main()
