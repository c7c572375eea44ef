"""Benchmark: what fidelity costs, the reduction chosen against scipy, and the spectral
gust answer against the Monte Carlo it replaces.

1. ``towcable fidelity`` on Table 1: the first call (imports, compiled kernels) and the
   median of warm calls; the 5 x 5 envelope.
2. Balanced truncation of the Table 1 cable (39 states, every input and output): SLICOT's
   AB09AD through slycot against a scipy square-root implementation (Lyapunov gramians,
   Cholesky, SVD) on the same stable part; median time and the largest relative
   difference of their Hankel singular values.
3. The gust table's first row (45 m/s, light Dryden, 3000 m): the spectral answer of the
   three study models (warm) against the 4-seed x 900 s Monte Carlo it replaces, serial
   on one core (its fastest correct configuration here: one worker process has no Dask
   start-up, and the compiled kernels are already warm); and 12 seeds x 600 s against
   the spectral answer for that record, with the standard errors.

    python benchmarks/fidelity.py [fidelity|reduction|gusts]...
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from typing import Any

import numpy as np
from _common import median_time, write_json

from towcable.case.case import Case


def bench_fidelity() -> dict[str, Any]:
    from towcable.analysis.envelope import envelope
    from towcable.analysis.fidelity import fidelity

    case = Case()
    started = time.perf_counter()
    fidelity(case)
    cold = time.perf_counter() - started
    warm, _ = median_time(lambda: fidelity(case), repeats=5)
    started = time.perf_counter()
    envelope(case)
    grid = time.perf_counter() - started
    out = {"fidelity_first_s": cold, "fidelity_warm_s": warm, "envelope_5x5_s": grid}
    print(f"fidelity, Table 1: first {cold:.2f} s, warm {warm:.3f} s (target 5 s); "
          f"envelope 5 x 5: {grid:.1f} s (target 60 s)")
    return out


def _scipy_hsv(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    from scipy.linalg import cholesky, solve_continuous_lyapunov, svdvals

    p = solve_continuous_lyapunov(a, -b @ b.T)
    q = solve_continuous_lyapunov(a.T, -c.T @ c)
    lp = cholesky((p + p.T) / 2, lower=True)
    lq = cholesky((q + q.T) / 2, lower=True)
    return np.asarray(svdvals(lq.T @ lp))


def bench_reduction() -> dict[str, Any]:
    from scipy.linalg import solve_sylvester

    from towcable.api import linearize
    from towcable.control.frequency import integrator_states
    from towcable.control.reduction import reduce

    lm = linearize(Case(), "multi")
    slycot_time, red = median_time(lambda: reduce(lm, 12), repeats=20)

    def scipy_part() -> np.ndarray:
        integ = integrator_states(lm.A)
        s, i = np.flatnonzero(~integ), np.flatnonzero(integ)
        x = solve_sylvester(lm.A[np.ix_(s, s)], -lm.A[np.ix_(i, i)], -lm.A[np.ix_(s, i)])
        assert lm.disturbance is not None
        b = np.hstack([lm.B, *[lm.disturbance.B[j] for j in range(2)]])
        return _scipy_hsv(lm.A[np.ix_(s, s)], b[s] - x @ b[i], lm.C[:, s])

    scipy_time, hsv = median_time(scipy_part, repeats=20)
    got = red.reduction.hankel_singular_values
    diff = float(np.max(np.abs(got - hsv[:got.size]) / got[0]))
    print(f"balanced truncation, 39 states: slycot AB09AD {1e3 * slycot_time:.2f} ms, "
          f"scipy gramians + SVD (singular values only) {1e3 * scipy_time:.2f} ms "
          f"({scipy_time / slycot_time:.1f}x); singular values agree to {diff:.1e} of "
          "the largest")
    return {"slycot_s": slycot_time, "scipy_s": scipy_time, "hsv_difference": diff}


def _gust_case(duration: float) -> Case:
    return Case().updated({"cable": {"elements": 10}, "tow": {"altitude": 3000.0},
                           "maneuver": {"duration": duration, "aircraft_acceleration": []},
                           "environment": {"turbulence": {"model": "dryden",
                                                          "intensity": "light"}}})


def bench_gusts() -> dict[str, Any]:
    from towcable.analysis import spectral_gusts
    from towcable.analysis.spectral_gusts import spectral_study
    from towcable.sweeps.gust_study import run_gust_study

    case = _gust_case(900.0)

    def fresh() -> Any:  # the planes' spectra are cached across models: not across calls
        spectral_gusts.clear_cache()
        return spectral_study(case)

    warm, answer = median_time(fresh, repeats=5)
    cable = statistics.median(spectral_study(case)["multi"].seconds for _ in range(5))
    run_gust_study(_gust_case(60.0), tempfile.mkdtemp() + "/warm", 1, workers=1)
    started = time.perf_counter()
    run_gust_study(case, tempfile.mkdtemp() + "/g", 4, workers=1)
    monte_carlo = time.perf_counter() - started
    print(f"gust row 1: spectral (3 models) {warm:.3f} s warm, the cable's {cable:.3f} s; "
          f"4 seeds x 900 s Monte Carlo, one core, {monte_carlo:.1f} s: ratio "
          f"1/{monte_carlo / warm:.0f} (target 1/100)")
    long_case = _gust_case(600.0)
    study = run_gust_study(long_case, tempfile.mkdtemp() + "/g12", 12, workers=2)
    spec = spectral_study(long_case)
    rows = {}
    for model, r in spec.items():
        s = study.statistics[model]
        rows[model] = {"monte_carlo_below_m": s["tip_below_rms_m"],
                       "monte_carlo_below_error_m": s["tip_below_rms_error_m"],
                       "spectral_below_m": r.record_rms["tip_below"],
                       "spectral_error_12_m": r.record_rms_error("tip_below", 12)}
        print(f"  12 seeds x 600 s, {model}: tip below {s['tip_below_rms_m']:.2f} +- "
              f"{s['tip_below_rms_error_m']:.2f} m (seeds) against "
              f"{r.record_rms['tip_below']:.2f} +- "
              f"{r.record_rms_error('tip_below', 12):.2f} m (spectral)")
    t = study.statistics["multi"]["top_tension_rms_N"]
    print(f"  cable tension {t:.1f} N against {spec['multi'].record_rms['top_tension']:.1f}")
    return {"spectral_s": warm, "spectral_cable_s": cable, "monte_carlo_4x900_s": monte_carlo,
            "ratio": monte_carlo / warm, "twelve_seeds": rows,
            "spectral_answer": {m: r.summary() for m, r in answer.items()}}


def main(which: list[str]) -> None:
    chosen = which or ["fidelity", "reduction", "gusts"]
    out: dict[str, Any] = {}
    for name in chosen:
        out[name] = {"fidelity": bench_fidelity, "reduction": bench_reduction,
                     "gusts": bench_gusts}[name]()
    write_json("fidelity", out)


if __name__ == "__main__":
    main(sys.argv[1:])
