"""``towcable gusts``: the gust response, predicted on the simple models and proved on
the cable by a Monte Carlo over seeds (on the sweep engine: Dask, resumable)."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from towcable.cli.common import CaseArg, app, guard, load_calibration_option, load_case_arg, out


class GustMethod(StrEnum):
    """``--method``: the Monte Carlo over seeds, or the spectral (linear) answer."""
    montecarlo = "montecarlo"
    spectral = "spectral"


def _spectral(case_file: Path | None, out_dir: Path, calibration: Path | None) -> None:
    from towcable.analysis.spectral_gusts import spectral_study
    from towcable.output import plotting
    from towcable.simulation.result import json_text, write_outputs

    case = load_case_arg(case_file)
    study = spectral_study(case, load_calibration_option(calibration, turns_allowed=False))
    psd = {m: (r.frequency, r.psd["tip_below"]) for m, r in study.items()}
    figure = plotting.gust_psd_spectral(psd)
    summary = {"method": "spectral", "models": {m: r.summary() for m, r in study.items()}}
    write_outputs(out_dir, {"summary.json": json_text(summary),
                            "gusts.png": lambda p: plotting.save(figure, p)},
                  run_folder=False)
    table = Table(title="gust response, spectral (linearised at the steady tow)")
    for name in ("model", "tip behind rms [m]", "tip below rms [m]", "tension rms [N]",
                 "time [s]"):
        table.add_column(escape(name), justify="left" if name == "model" else "right")
    for model, r in study.items():
        table.add_row(model, f"{r.rms['tip_behind']:.2f}", f"{r.rms['tip_below']:.2f}",
                      f"{r.rms['top_tension']:.1f}", f"{r.seconds:.2f}")
    out.print(table)
    out.print(f"wrote {out_dir}", markup=False)


@app.command()
def gusts(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="results folder")] = Path(
        "towcable-output/gusts"),
    seeds: Annotated[int, typer.Option(min=1, max=10_000, help="seeds 0..N-1")] = 8,
    workers: Annotated[int | None, typer.Option(
        min=1, help="local worker processes (default: one per core; 1: serial, here)")
    ] = None,
    calibration: Annotated[Path | None, typer.Option(
        help="fly this calibration's model (calibrated) in place of improved")] = None,
    method: Annotated[GustMethod, typer.Option(
        help="montecarlo: fly every seed; spectral: the linearised models' response in "
             "closed form (no runs)")] = GustMethod.montecarlo,
) -> None:
    """Fly the case's turbulence on single, improved (or calibrated) and multi for every
    seed; write summary.json (tip RMS behind and below, tension RMS and peak, exceedance)
    and gusts.png (tip PSDs), beside the sweep's results.csv.  With --method spectral,
    the same models linearised at the steady tow, driven by the case's field in closed
    form: summary.json (stationary RMS, and over a record of the maneuver's duration
    less its settling, as a seed measures it) and gusts.png."""
    with guard():
        if method is GustMethod.spectral:
            _spectral(case_file, out_dir, calibration)
            return
        from towcable.output import plotting
        from towcable.simulation.result import json_text, write_outputs
        from towcable.sweeps.gust_study import run_gust_study

        case = load_case_arg(case_file)
        study = run_gust_study(case, out_dir, seeds, workers,
                               load_calibration_option(calibration, turns_allowed=False))
        predicted = {m: (p.frequency, p.tip_below_psd) for m, p in study.predictions.items()}
        figure = plotting.gust_psd(study.frequency, study.psd, predicted)
        write_outputs(out_dir, {"summary.json": json_text(study.summary()),
                                "gusts.png": lambda p: plotting.save(figure, p)},
                      run_folder=False)
        table = Table(title=f"gust response over {study.seeds} seeds "
                            f"({study.failed} failed)")
        for name in ("model", "tip behind rms [m]", "tip below rms [m]",
                     "P(|dtip| > 5 m)", "predicted below [m]"):
            table.add_column(escape(name), justify="left" if name == "model" else "right")
        for model, stats in study.statistics.items():
            prediction = study.predictions.get(model)
            table.add_row(model, f"{stats['tip_behind_rms_m']:.2f}",
                          f"{stats['tip_below_rms_m']:.2f}", f"{stats['exceed_5m']:.3f}",
                          f"{prediction.tip_below_rms:.2f}" if prediction else "-")
        out.print(table)
        multi = study.statistics["multi"]
        out.print(f"multi top tension {multi['top_tension_mean_N']:.0f} N mean, "
                  f"{multi['top_tension_rms_N']:.0f} N rms, {multi['top_tension_peak_N']:.0f}"
                  f" N peak; wrote {out_dir}")
