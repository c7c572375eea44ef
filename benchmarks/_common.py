"""Helpers shared by the benchmark scripts: timing, memory, reference runs, JSON."""

from __future__ import annotations

import json
import os
import platform
import resource
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from towcable.case.case import Case
from towcable.simulation.result import Result
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

HERE = Path(__file__).parent
#: Where results go: not a tracked folder (``TOWCABLE_BENCHMARK_OUT`` overrides it).
OUT = Path(os.environ.get("TOWCABLE_BENCHMARK_OUT", HERE.parent / "benchmark-output"))
REFERENCE = SimulationOptions(method="LSODA", rtol=1e-11, atol=1e-11, output_interval=1.0)


def median_time(run: Callable[[], Any], repeats: int = 5) -> tuple[float, Any]:
    """Median wall time of ``repeats`` calls after one warm-up call (compilation)."""
    value = run()
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        value = run()
        times.append(time.perf_counter() - started)
    return statistics.median(times), value


def tip_error(run: Result | Any, reference: Result) -> float:
    """Largest tip distance from the reference over common samples [m]."""
    return float(np.max(np.hypot(np.asarray(run.tip_behind) - reference.tip_behind,
                                 np.asarray(run.tip_below) - reference.tip_below)))


def reference_run(case: Case) -> Result:
    return simulate(MultiLinkSystem.from_case(case), options=REFERENCE)


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far [MB] (Linux reports kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def write_json(name: str, data: dict[str, Any]) -> Path:
    data = {"machine": platform.platform(), "python": platform.python_version(),
            "date": time.strftime("%Y-%m-%d %H:%M:%S"), **data}
    path = OUT / f"{name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2) + "\n")
    return path


def row(*cells: object, widths: tuple[int, ...] = (34, 12, 12, 10, 12, 12)) -> str:
    out = []
    for cell, width in zip(cells, widths, strict=False):
        text = f"{cell:.4g}" if isinstance(cell, float) else str(cell)
        out.append(text.rjust(width) if out else text.ljust(width))
    return " ".join(out)
