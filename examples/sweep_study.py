"""A design study on Dask: p2 and p1E over tow speed x payload mass, and a Monte Carlo of
the improved model's error under drag-coefficient uncertainty.

    python examples/sweep_study.py [OUT_DIR]
"""

from __future__ import annotations

import csv

from _common import FAST, output_folder

from towcable.output import plotting
from towcable.sweeps.design import quantity_label
from towcable.sweeps.engine import run_sweep


def main() -> None:
    out = output_folder("sweep_study")
    speeds = [35.0, 45.0, 55.0] if FAST else [35.0, 40.0, 45.0, 50.0, 55.0, 60.0]
    masses = [100.0, 300.0] if FAST else [100.0, 200.0, 300.0, 400.0]
    (out / "grid.toml").write_text(f"""
    [maneuver]                                  # the case study's speed step
    duration = {60.0 if FAST else 300.0}
    aircraft_acceleration = [[10.0, 30.0, 0.5]]
    [sweep]
    run = "match"
    [sweep.grid]
    "tow.speed" = {speeds}
    "payload.mass" = {masses}
    """)
    (out / "monte_carlo.toml").write_text(f"""
    [maneuver]                                  # the case study's speed step
    duration = {60.0 if FAST else 300.0}
    aircraft_acceleration = [[10.0, 30.0, 0.5]]
    [sweep]
    run = "match"
    batch = 5
    [sweep.random]
    samples = {8 if FAST else 100}
    seed = 7
    method = "lhs"
    "payload.drag_coefficient" = {{ distribution = "normal", mean = 0.47, std = 0.05 }}
    "cable.normal_drag_coefficient" = {{ distribution = "uniform", low = 1.0, high = 1.3 }}
    """)
    workers = 1 if FAST else None  # the test suite runs it serially; here, every core
    for name in ("grid", "monte_carlo"):
        outcome = run_sweep(out / f"{name}.toml", out / name, workers=workers)
        labels = {k: quantity_label(k) for k in (*outcome.keys, *outcome.figures)}
        plotting.save(plotting.sweep_figure(outcome.rows, outcome.keys, outcome.figures,
                                            labels), out / f"{name}.png")
        print(f"{name}: {len(outcome.rows)} samples, {outcome.failed} failed")

    with (out / "grid" / "results.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    print("p2 over speed (rows) x payload mass (columns):")
    for speed in speeds:
        cells = [float(r["p2"]) for r in rows if float(r["tow.speed"]) == speed]
        print(f"  {speed:5.1f} m/s: " + "  ".join(f"{v:+.4f}" for v in cells))
    print(f"figures in {out}")


if __name__ == "__main__":  # Dask's worker processes import this file: guard the work
    main()
