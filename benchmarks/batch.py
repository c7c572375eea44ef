"""Benchmark: the simple models in optimisation loops.

Per run, Table 1 case study (300 s): the bare compiled kernels in one call, integration
and the exact outputs at the 601 samples (the floor; integration alone is also shown),
``towcable.run`` through the API, and ``towcable.analysis.batch.run_batch`` over 200 parameter sets
(one compiled loop) and over 50 input histories (one compiled call each).
Overhead is the time per run above the floor, as a share of it: for ``tc.run`` the
kernels with outputs, for ``run_batch`` (which returns states, not accelerations) the
integration alone.

    python benchmarks/batch.py
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from _common import write_json

import towcable as tc
from towcable.analysis.batch import run_batch
from towcable.kernels import single_link_solver as solver


def timed(run, repeats=41):
    run()
    samples = []
    for _ in range(repeats):
        started = time.perf_counter()
        run()
        samples.append(time.perf_counter() - started)
    return statistics.median(samples)


def interleaved(first, second, pairs=300):
    """``first`` and ``second`` called in alternation (this machine's speed drifts by tens
    of per cent over seconds): the median time of each, and the median of the per-pair
    ratio ``second / first``."""
    first(), second()
    a, b, ratios = [], [], []
    for _ in range(pairs):
        t0 = time.perf_counter()
        first()
        t1 = time.perf_counter()
        second()
        t2 = time.perf_counter()
        a.append(t1 - t0)
        b.append(t2 - t1)
        ratios.append((t2 - t1) / (t1 - t0))
    return statistics.median(a), statistics.median(b), statistics.median(ratios)


def main() -> None:
    case = tc.builtin_case()
    results = {}
    for model in ("single", "improved"):
        system = tc.make_system(case, model)
        polys, consts = system.compiled_inputs()
        grid = np.append(np.arange(0.0, 300.0, 0.5), 300.0)
        edges = np.concatenate([[0.0], system.profile.breakpoints(), [300.0]])
        y0, max_step = system.initial_state(), system.max_step()
        # The floor: the compiled work a run needs, integration and the exact output
        # accelerations at every sample (one right-hand side each), in one call.
        # Kernel and API timed in alternation; the overhead is the median per-pair ratio.
        kernel, api, api_ratio = interleaved(
            lambda y0=y0, e=edges, g=grid, m=max_step, p=polys, c=consts:
            solver.integrate_grid_outputs(y0, e, g, 1e-2, 1e-8, 1e-8, m, p, c),
            lambda model=model: tc.run(case, model))
        integration = timed(lambda y0=y0, e=edges, g=grid, m=max_step, p=polys, c=consts:
                            solver.integrate_grid(y0, e, g, 1e-2, 1e-8, 1e-8, m, p, c))
        values = np.linspace(20.0, 40.0, 200)
        key = "k1" if model == "improved" else "payload.mass"
        if model == "single":
            values = np.linspace(150.0, 250.0, 200)
        batch = timed(lambda model=model, key=key, values=values: run_batch(
            case, model, parameters={key: values}), 3) / 200
        maneuvers = [{"aircraft_acceleration": [[10.0, 30.0, a]]}
                     for a in np.linspace(0.2, 0.8, 50)]
        histories = timed(lambda model=model, m=maneuvers: run_batch(
            case, model, maneuvers=m), 3) / 50
        row = {"kernel_ms": 1e3 * kernel, "integration_only_ms": 1e3 * integration,
               "api_ms": 1e3 * api,
               "batch_parameters_ms_per_run": 1e3 * batch,
               "batch_maneuvers_ms_per_run": 1e3 * histories,
               "api_overhead_percent": 100 * (api_ratio - 1.0),
               # A batch returns states (tips), not the output accelerations: its floor
               # is the integration alone.
               "batch_parameters_overhead_percent":
                   100 * (batch - integration) / integration,
               "batch_maneuvers_overhead_percent":
                   100 * (histories - integration) / integration}
        results[model] = row
        print(f"{model:>9}: kernel {row['kernel_ms']:.3f} ms (integration alone "
              f"{row['integration_only_ms']:.3f} ms); tc.run {row['api_ms']:.3f} ms "
              f"(+{row['api_overhead_percent']:.0f} %); batch of parameter sets "
              f"{row['batch_parameters_ms_per_run']:.3f} ms/run "
              f"({row['batch_parameters_overhead_percent']:+.0f} %); batch of maneuvers "
              f"{row['batch_maneuvers_ms_per_run']:.3f} ms/run "
              f"({row['batch_maneuvers_overhead_percent']:+.0f} %)")
    print(f"wrote {write_json('batch', results)}")


if __name__ == "__main__":
    main()
