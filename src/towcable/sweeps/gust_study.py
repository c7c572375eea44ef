"""The gust study: a Monte Carlo over turbulence seeds on the sweep engine, pooled, beside
the simple models' linear predictions (:mod:`towcable.analysis.gusts`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.analysis.gusts import EXCEEDANCE_LEVELS, GustPrediction, predict, study_models
from towcable.case.case import Case
from towcable.case.errors import InputError, RunError
from towcable.sweeps.design import SweepSettings
from towcable.sweeps.engine import run_design

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class GustStudy:
    """A Monte Carlo over seeds: every study model's statistics, pooled over seeds, and
    the simple models' linear predictions."""

    seeds: int
    failed: int
    statistics: dict[str, dict[str, float]]
    predictions: dict[str, GustPrediction]
    frequency: FloatArray
    psd: dict[str, FloatArray]

    def summary(self) -> dict[str, Any]:
        """The pooled statistics and predictions for ``summary.json``."""
        return {"seeds": self.seeds, "failed": self.failed, "models": self.statistics,
                "predicted": {m: p.summary() for m, p in self.predictions.items()}}


def rms_error(variances: FloatArray) -> float:
    """The standard error of the RMS pooled over seeds, ``sqrt(mean(var))``, from the
    seeds' scatter (delta method: half the variance's relative error); NaN for one."""
    if variances.size < 2:
        return math.nan
    mean = float(variances.mean())
    return float(0.5 * math.sqrt(mean) * variances.std(ddof=1) / mean
                 / math.sqrt(variances.size))


def run_gust_study(case: Case, out_dir: Any, seeds: int, workers: int | None = None,
                   calibration: Calibration | None = None) -> GustStudy:
    """Seeds ``0 .. seeds - 1`` of the case's turbulence on every study model, on the
    sweep engine (Dask; a folder it began resumes), pooled.  With ``calibration`` the
    calibrated model flies in place of improved."""
    if case.environment.turbulence is None:
        raise InputError("towcable gusts needs [environment.turbulence] (and tow.altitude)")
    if case.spatial:
        case.require_plane("the gust study")
    if calibration is not None:
        calibration.check(case)
    models = study_models(calibration is not None)
    settings = SweepSettings(run="gusts", batch=1,
                             grid={"environment.turbulence.seed": list(range(seeds))})
    context = None if calibration is None else {"calibration": calibration.to_json()}
    outcome = run_design(case, settings, out_dir, workers=workers, context=context)
    rows = [r for r in (outcome.records or {}).values() if r.get("success")]
    if not rows:
        raise RunError("every seed of the gust study failed: "
                           + next(iter((outcome.records or {}).values()))["message"])
    statistics: dict[str, dict[str, float]] = {}
    psd: dict[str, FloatArray] = {}
    for model in models:
        below = np.array([r[f"{model}_tip_below_var_m2"] for r in rows])
        behind = np.array([r[f"{model}_tip_behind_var_m2"] for r in rows])
        stats = {"tip_behind_rms_m": float(np.sqrt(behind.mean())),
                 "tip_below_rms_m": float(np.sqrt(below.mean())),
                 "tip_below_rms_error_m": rms_error(below),
                 "tip_behind_rms_error_m": rms_error(behind)}
        for level in EXCEEDANCE_LEVELS:
            stats[f"exceed_{level:g}m"] = float(np.mean([r[f"{model}_exceed_{level:g}m"]
                                                         for r in rows]))
        if f"{model}_top_tension_var_N2" in rows[0]:
            tension = np.array([r[f"{model}_top_tension_var_N2"] for r in rows])
            stats["top_tension_rms_N"] = float(np.sqrt(tension.mean()))
            stats["top_tension_rms_error_N"] = rms_error(tension)
            stats["top_tension_peak_N"] = float(max(r[f"{model}_top_tension_peak_N"]
                                                    for r in rows))
            stats["top_tension_mean_N"] = float(np.mean(
                [r[f"{model}_top_tension_mean_N"] for r in rows]))
        statistics[model] = stats
        psd[model] = np.mean([r[f"{model}_psd"] for r in rows], axis=0)
    predictions = {m: predict(case, m, calibration) for m in models if m != "multi"}
    return GustStudy(len(outcome.rows), outcome.failed, statistics, predictions,
                     np.asarray(rows[0]["psd_frequency"]), psd)
