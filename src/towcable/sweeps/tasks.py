"""What a worker does with one sample: build its case, run it, return one row.

Rows are plain dicts of floats, strings and booleans (they cross process boundaries and
go into Parquet).  A sample that fails (no equilibrium, a slack cable, an integrator that
gives up, any error) is a row with ``success = false`` and the message, never an
exception that stops the sweep.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

from towcable.case.errors import RunError

FIGURES = {
    "equilibrium": ("tip_behind_m", "tip_below_m", "theta_deg", "top_tension_N"),
    "simulate": ("final_tip_behind_m", "final_tip_below_m", "initial_tip_behind_m",
                 "initial_tip_below_m", "max_tip_behind_m", "min_tip_below_m",
                 "max_top_tension_N", "wall_time_s"),
    "match": ("p2", "p1E", "improved_max_error_x_percent", "improved_max_error_y_percent",
              "single_max_error_x_percent", "single_max_error_y_percent"),
    "gusts": (*(f"{m}_{q}" for m in ("single", "improved", "multi")
                for q in ("tip_behind_var_m2", "tip_below_var_m2", "exceed_1m", "exceed_2m",
                          "exceed_5m", "exceed_10m")),
              "multi_top_tension_var_N2", "multi_top_tension_peak_N",
              "multi_top_tension_mean_N"),
}


#: A ``match`` sweep on a circle: the turn-matched pendulum's parameters
#: (:func:`towcable.matching.orbit.orbit_match`) and the cable orbit they match.
ORBIT_MATCH_FIGURES = ("p1", "p1_gain", "p2", "turn_drag_fraction", "payload_radius_m",
                       "payload_depth_m", "top_tension_N")


def figure_names(run: str, context: Mapping[str, str] | None = None,
                 circling: bool = False) -> tuple[str, ...]:
    """The figures of ``run``; a gust study with a calibration flies ``calibrated`` in
    place of ``improved``; a match sweep of a circle case (``circling``) matches the
    orbit."""
    if run == "match" and circling:
        return ORBIT_MATCH_FIGURES
    if run == "gusts" and context and "calibration" in context:
        from towcable.analysis.gusts import figures, study_models

        return figures(study_models(calibrated=True))
    return FIGURES[run]


@functools.lru_cache(maxsize=4)
def _calibration(text: str) -> Any:
    from towcable.matching.calibration import calibration_from_json

    return calibration_from_json(text)


def _figures(case: Any, run: str, model: Any, context: Mapping[str, str] | None = None
             ) -> dict[str, Any]:
    from towcable import registry
    from towcable.statics.equilibria import Equilibrium

    if run == "gusts":
        from towcable.analysis.gusts import gust_sample, gust_settle

        text = (context or {}).get("calibration")
        return gust_sample(case, gust_settle(case.maneuver.duration),
                           calibration=None if text is None else _calibration(text))

    if run == "equilibrium":
        eq = registry.equilibrium(case, model)
        if not isinstance(eq, Equilibrium):  # a steady orbit (tow.path = "circle")
            return {"tip_behind_m": eq.tip_behind, "tip_below_m": eq.payload_depth,
                    "tip_lateral_m": eq.tip_lateral, "payload_radius_m": eq.payload_radius,
                    "top_tension_N": eq.top_tension}
        out = {"tip_behind_m": eq.tip_behind, "tip_below_m": eq.tip_below,
               "theta_deg": eq.theta_deg, "top_tension_N": math.nan}
        if eq.shape is not None:
            out["top_tension_N"] = eq.shape.top_tension
        return out
    if run == "simulate":
        result = registry.run(case, model)
        if not result.success:
            raise RunError(result.message)
        summary = result.summary()
        return {k: float(summary.get(k, math.nan)) for k in FIGURES["simulate"]}
    if case.tow.circling:  # the orbit matching (docs/spatial.md)
        from towcable.matching.orbit import orbit_match

        match = orbit_match(case)
        p, orbit = match.parameters, match.orbit
        return {"p1": p.p1, "p1_gain": p.p1_gain, "p2": p.p2,
                "turn_drag_fraction": p.turn_drag_fraction,
                "payload_radius_m": orbit.payload_radius,
                "payload_depth_m": orbit.payload_depth, "top_tension_N": orbit.top_tension}
    from towcable.studies.case_study import run_case_study

    study = run_case_study(case)
    s = study.summary()
    pct = s["max_error_percent_of_length"]
    return {"p2": s["p2"], "p1E": s["p1E"],
            "improved_max_error_x_percent": pct["improved"]["x"],
            "improved_max_error_y_percent": pct["improved"]["y"],
            "single_max_error_x_percent": pct["single"]["x"],
            "single_max_error_y_percent": pct["single"]["y"]}


def run_sample(sample_id: int, case_data: dict[str, Any], run: str, model: str,
               context: Mapping[str, str] | None = None) -> dict[str, Any]:
    """One row: ``sample_id``, the figures of ``run``, ``success``, ``message``
    (``context``: what the run needs beside the case, e.g. a gust study's calibration
    as JSON text)."""
    from towcable.case.case import validate_case

    started = time.perf_counter()
    row: dict[str, Any] = {"sample_id": sample_id}
    try:
        case = validate_case(case_data)
        row.update(_figures(case, run, model, context))
        row.update(success=True, message="")
    except Exception as exc:  # recorded, the sweep goes on
        circling = (case_data.get("tow") or {}).get("path") == "circle"
        row.update({k: math.nan for k in figure_names(run, context, circling)})
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        row.update(success=False, message=f"{type(exc).__name__}: {text}")
    row["task_time_s"] = time.perf_counter() - started
    return row


def run_batch(batch: Sequence[tuple[int, dict[str, Any]]], run: str, model: str,
              context: Mapping[str, str] | None = None) -> list[dict[str, Any]]:
    """Several samples in one task (keeps the scheduler's overhead per sample small)."""
    return [run_sample(sample_id, data, run, model, context) for sample_id, data in batch]
