"""Benchmark: a sweep of 40 multi-link case-study runs on 2 Dask workers against 1.

The samples are the case study (Table 1, n = 9, 300 s) with the payload drag coefficient
drawn by LHS.  Timed in one process, after warm-up (the cluster started, every worker
has loaded the numba cache): the serial in-process engine (``--workers 1``) against a
2-worker ``LocalCluster``.  Per-sample overhead: wall time times workers, minus the
samples' own compute time, per sample.

    python benchmarks/sweeps.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from _common import write_json

SWEEP = """
[sweep]
run = "simulate"
model = "multi"
batch = {batch}
[sweep.random]
samples = 40
seed = 1
"payload.drag_coefficient" = {{ distribution = "uniform", low = 0.4, high = 0.55 }}
"""


def main() -> None:
    from distributed import Client, LocalCluster

    from towcable.sweeps.engine import run_sweep
    from towcable.sweeps.tasks import run_sample

    folder = Path(tempfile.mkdtemp())
    results = {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, host="127.0.0.1", silence_logs=50,
                      env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}) as cluster, \
            Client(cluster) as client:
        from towcable.case.case import builtin_case

        data = builtin_case().model_dump(mode="json")
        run_sample(0, data, "simulate", "multi")  # warm this process
        client.run(run_sample, 0, data, "simulate", "multi")  # and every worker
        for batch in (1, 4):
            path = folder / f"sweep{batch}.toml"
            path.write_text(SWEEP.format(batch=batch))
            started = time.perf_counter()
            serial = run_sweep(path, folder / f"serial{batch}", workers=1)
            wall_serial = time.perf_counter() - started
            started = time.perf_counter()
            parallel = run_sweep(path, folder / f"dask{batch}", client=client)
            wall_dask = time.perf_counter() - started
            compute = sum(r.get("wall_time_s", 0.0) for r in serial.rows)
            overhead_serial = (wall_serial - compute) / 40
            overhead_dask = (2 * wall_dask - compute) / 40
            results[f"batch {batch}"] = {
                "serial_s": wall_serial, "dask_2_workers_s": wall_dask,
                "speed_up": wall_serial / wall_dask, "compute_s": compute,
                "overhead_per_sample_serial_ms": 1e3 * overhead_serial,
                "overhead_per_sample_dask_ms": 1e3 * overhead_dask,
                "failed": parallel.failed}
            print(f"batch {batch}: serial {wall_serial:.2f} s, 2 workers {wall_dask:.2f} s, "
                  f"speed-up {wall_serial / wall_dask:.2f}x; runs themselves {compute:.2f} s;"
                  f" overhead per sample {1e3 * overhead_serial:.1f} ms serial, "
                  f"{1e3 * overhead_dask:.1f} ms on Dask")
    print(f"wrote {write_json('sweeps', results)}")


if __name__ == "__main__":
    main()
