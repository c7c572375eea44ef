"""Commands of the paper's matching: reproduce (the case study) and calibrate."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from towcable.cli.common import (
    CaseArg,
    CaseFileError,
    RunFailed,
    app,
    err,
    guard,
    load_case_arg,
    out,
)


@app.command()
def reproduce(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path(
        "towcable-output"
    ),
    duration: Annotated[float | None, typer.Option(
        help="override the maneuver duration [s] (a short run for a quick look)")] = None,
    with_sensitivity: Annotated[bool, typer.Option(
        "--sensitivity/--no-sensitivity", help="also vary drag law and maneuver size")] = True,
) -> None:
    """The paper's case study: Figures 4-7, timeseries.csv, summary.json and report.md."""
    with guard():
        import time

        from towcable.output import report
        from towcable.studies.case_study import (
            CaseStudyFailed,
            alternative_readings,
            other_drag_law,
            run_case_study,
            sensitivity,
        )

        started = time.perf_counter()

        case = load_case_arg(case_file, duration=duration)
        with err.status("running the case study...") as status:
            def say(message: str) -> None:
                status.update(message)

            try:
                study = run_case_study(case, progress=say)
                say("the case study under the other drag law")
                other = run_case_study(other_drag_law(case), progress=say)
                rows = sensitivity(case, progress=say) if with_sensitivity else []
                readings = alternative_readings(case) if with_sensitivity else []
            except CaseStudyFailed as exc:
                raise RunFailed(f"{exc} (nothing was written)") from None
        report.write_case_study(study, out_dir, rows, readings, other)
        _print_study([study.summary(), other.summary()], out_dir,
                     time.perf_counter() - started)


def _error_cell(metres: float, percent: float) -> str:
    """``25.3 (1.69%)``; a percentage under 0.005 % (the exact replay) is left out."""
    return f"{metres:.3g}" + (f" ({percent:.2f}%)" if abs(percent) >= 0.005 else "")


def _print_study(summaries: list[dict[str, Any]], out_dir: Path, wall: float) -> None:
    """The case study in 80 columns; the paper's column only for the paper's case."""
    from rich import box

    with_paper = all(s["paper_case"] for s in summaries)
    table = Table(title="Case study under each drag law" + (", against the paper"
                                                            if with_paper else ""),
                  caption="max tip error x (behind), y (below): m (% of L)",
                  box=box.SIMPLE_HEAD, padding=(0, 1))
    table.add_column("quantity", no_wrap=True)
    for s in summaries:
        table.add_column(escape(f"drag: {s['multilink']['drag_magnitude']}"), justify="right")
    if with_paper:
        table.add_column("paper", justify="right")
    paper = summaries[0].get("paper", {})

    def row(label: str, cells: list[str], ref: str = "-") -> None:
        table.add_row(escape(label), *cells, *([ref] if with_paper else []))

    row("p2", [f"{s['p2']:.4f}" for s in summaries], f"{paper.get('p2', 0):.4f}")
    row("p1E", [f"{s['p1E']:.3f}" for s in summaries])
    row("theta_E [deg]", [f"{s['theta_E_deg']:.2f}" for s in summaries])
    for axis in ("x", "y"):
        for key in ("single", "improved", "exact"):
            cells = [_error_cell(s["max_error_m"][key][axis],
                                 s["max_error_percent_of_length"][key][axis])
                     for s in summaries]
            ref = "-"
            if key == "improved" and with_paper:
                ref = (f"{paper['max_error_m']['improved'][axis]:.2f} "
                       f"({paper['max_error_percent_of_length']['improved'][axis]:.2f}%)")
            row(f"{key} max error {axis}", cells, ref)
    out.print(table)
    if not with_paper:
        out.print("not the paper's Table 1 case: the paper's figures are not compared",
                  highlight=False)
    out.print(f"wrote figures, timeseries.csv, summary.json and report.md to {out_dir} "
              f"in {wall:.1f} s")


@app.command()
def calibrate(
    case_file: CaseArg = None,
    out_file: Annotated[Path, typer.Option("--out", "-o", help="calibration file (JSON)")] = Path(
        "towcable-output/calibration.json"),
    report: Annotated[bool, typer.Option(
        "--report", help="print the held-out validation table")] = False,
    turn_radii: Annotated[str | None, typer.Option(
        help="turns: training radii [m], comma-separated (default on a circle case: "
             "1000,2000,4000,8000)")] = None,
    held_out: Annotated[str | None, typer.Option(
        help="turns: held-out radii [m], comma-separated (default 1500,3000)")] = None,
    turn_speeds: Annotated[str | None, typer.Option(
        help="turns: the schedule's speeds [m/s], comma-separated (default 0.8, 1 and "
             "1.25 times the case's)")] = None,
    turn_lengths: Annotated[str | None, typer.Option(
        help="turns: the schedule's cable lengths [m], comma-separated (default 0.75, 1 "
             "and 1.25 times the case's)")] = None,
) -> None:
    """Fit K1, K2 and the speed schedule against multi-link runs; write a calibration file.
    On a circle case (or with --turn-radii): the turn calibration, p1, its gain, p2 and
    the turn-drag fraction scheduled over speed, length and turn radius with a fitted
    gain factor and swing-drag fraction, validated on held-out turns."""
    with guard():
        from towcable.analysis import gust_calibration as calib
        from towcable.simulation.result import write_file

        case = load_case_arg(case_file)
        if case.tow.circling or turn_radii is not None:
            _turn_calibration(case, out_file, turn_radii, held_out, turn_speeds,
                              turn_lengths)
            return
        if turn_speeds is not None or turn_lengths is not None:
            raise CaseFileError("--turn-speeds and --turn-lengths set a turn calibration's "
                                "grid: give a circle case or --turn-radii")
        with err.status("calibrating...") as status:
            result = calib.calibrate(case, progress=lambda m: status.update(m))
        write_file(out_file, result.to_json())
        fit = result.fit
        out.print(f"{fit.message}", highlight=False)
        out.print(f"paper: K1 = {fit.paper[0]:g}, K2 = {fit.paper[1]:g}; fit rms tip residual "
                  f"{fit.rms_m:.3g} m over {fit.residuals} residuals", highlight=False)
        _print_dynamics(result)
        if report:
            _print_validation(result.validation)
        out.print(f"wrote {out_file}")


def _print_dynamics(result: Any) -> None:
    """The swing-damping schedule and the gust terms, with the gust fit's RMS errors."""
    d, g = result.damping, result.gust
    out.print(f"swing damping: (U_ref / U_f)^n on eq. 21's gain, n = {d.exponent:.3g}, "
              f"U_ref = {d.reference_speed:g} m/s", highlight=False)
    if g is None or result.gust_fit is None:
        return
    out.print(f"gust terms: admittance u {g.admittance_u:.3g}, w {g.admittance_w:.3g}; "
              f"breathing {g.breathing_u:.3g} s/m (u), {g.breathing_w:.3g} s/m (w) at "
              f"{g.breathing_frequency:.3g} rad/s", highlight=False)
    for speed, row in result.gust_fit["speeds_m_s"].items():
        errors = ", ".join(
            f"{o.replace('tip_', '')} "
            f"{100 * (row[f'{o}_rms_m'] / row[f'cable_{o}_rms_m'] - 1):+.1f} %"
            for o in ("tip_behind", "tip_below"))
        out.print(f"gust RMS against the cable at {speed} m/s: {errors}", highlight=False)


def _print_validation(rows: Any) -> None:
    """Held-out maneuvers in 80 columns: max tip error, m (% of L)."""
    from rich import box

    names = ("single", "improved", "fitted", "calibrated")
    table = Table(title="Held-out maneuvers: max tip error, m (% of L)", box=box.SIMPLE_HEAD,
                  padding=(0, 1))
    table.add_column("maneuver", min_width=12)  # wraps between words
    for name in names:
        table.add_column(name, justify="right", no_wrap=True)
    for row in rows:
        table.add_row(escape(row["maneuver"]), *(
            f"{row[m]['max_error_m']:.1f} ({row[m]['max_error_percent']:.2f}%)"
            for m in names))
    out.print(table)


def _radii(text: str | None, option: str, default: tuple[float, ...] | None,
           what: str = "radii [m]", example: str = "1000,2000,4000"
           ) -> tuple[float, ...] | None:
    if text is None:
        return default
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise CaseFileError(f"{option} = {text!r}: must be {what}, comma-separated, "
                            f"e.g. {example}") from None
    if not values or any(not v > 0 for v in values):
        raise CaseFileError(f"{option} = {text!r}: must be {what} > 0")
    return values


def _turn_calibration(case: Any, out_file: Path, turn_radii: str | None,
                      held_out: str | None, turn_speeds: str | None,
                      turn_lengths: str | None) -> None:
    from towcable.analysis.gust_calibration import calibrate_turns
    from towcable.matching.turn_calibration import TRAINING_RADII, VALIDATION_RADII
    from towcable.simulation.result import write_file

    training = _radii(turn_radii, "--turn-radii", None) or TRAINING_RADII
    validation = _radii(held_out, "--held-out", None) or VALIDATION_RADII
    speeds = _radii(turn_speeds, "--turn-speeds", None, "speeds [m/s]", "36,45,56")
    lengths = _radii(turn_lengths, "--turn-lengths", None, "lengths [m]", "1125,1500,1875")
    with err.status("calibrating over speed, length and turn radius..."):
        result = calibrate_turns(case, training, validation, speeds, lengths)
    write_file(out_file, result.to_json())
    table = Table(title="largest tip error into and out of a turn, against the 3-D cable [m]")
    for name in ("V [m/s]", "L [m]", "R [m]", "", "turn-matched", "calibrated", "orbit"):
        table.add_column(escape(name), justify="right", no_wrap=True)
    for kind, rows in (("training", result.training), ("held out", result.validation)):
        for row in rows:
            table.add_row(f"{row['speed_m_s']:.4g}", f"{row['cable_length_m']:.5g}",
                          f"{row['turn_radius_m']:g}", kind,
                          f"{row['turn_matched_max_tip_error_m']:.2f}",
                          f"{row['calibrated_max_tip_error_m']:.2f}",
                          f"{row['calibrated_orbit_tip_error_m']:.2f}")
    out.print(table)
    swing = ", ".join(f"{100 * row['swing_decay_rate_error']:+.1f} % on {row['turn_radius_m']:g} m"
                      for row in result.training)
    out.print(f"slowest mode's decay rate against the cable's: {swing}")
    out.print(f"gain x {result.gain_factor:.3f} of eq. 21's, swing-drag fraction "
              f"{result.parameters.swing_drag_fraction:.3f}; 'orbit': the calibrated "
              f"steady orbit's tip from the cable's; wrote {out_file}")
