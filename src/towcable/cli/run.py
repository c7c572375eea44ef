"""Commands that run the models: params, equilibrium, simulate, reproduce, calibrate."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from towcable.cli._app import (
    CaseArg,
    CaseFileError,
    ControllerChoice,
    ModelChoice,
    ModelOpt,
    RunFailed,
    _calibration,
    _case,
    _guard,
    app,
    err,
    out,
)

if TYPE_CHECKING:
    from towcable.result import Result


@app.command()
def params(case_file: CaseArg = None) -> None:
    """Print a case as an editable TOML file: the built-in one (Table 1 and the case
    study's maneuver), or CASE_FILE as towcable reads it (every default filled in, the
    maneuver it flies)."""
    with _guard():
        from towcable.config import case_to_toml

        sys.stdout.write(case_to_toml(_case(case_file)))


@app.command()
def equilibrium(
    case_file: CaseArg = None,
    speed: Annotated[float | None, typer.Option(help="tow speed [m/s]")] = None,
    model: ModelOpt = ModelChoice.multi,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    branch: Annotated[int, typer.Option(
        min=0, help="circle, multi-link: which steady orbit, counted along the continuation "
                    "from the straight tow (0: the first)")] = 0,
) -> None:
    """Steady-tow equilibrium: cable angle, tip behind and below, chord length (on a
    circle: the steady orbit, payload radius, phase, depth and top tension)."""
    with _guard():
        from towcable import api
        from towcable.equilibria import Equilibrium
        from towcable.result import json_text

        case = _case(case_file, speed)
        if case.tow.circling:
            data = api.orbit_report(case, model.value, branch=branch)
            if as_json:
                sys.stdout.write(json_text(data))
                return
            if "solutions" in data:  # an orbit design
                design = Table(title=f"turn radii putting the payload "
                               f"{data['payload_radius_target_m']:g} m from the axis at "
                               f"{data['speed_m_s']:g} m/s, L = {data['cable_length_m']:g} m")
                for name in ("branch", "turn radius [m]", "payload radius [m]",
                             "depth [m]", "payload speed [m/s]", "top tension [N]",
                             "stable"):
                    design.add_column(escape(name), justify="right")
                for row in data["solutions"]:
                    design.add_row(str(row["branch"]), f"{row['turn_radius_m']:.3f}",
                                   f"{row['payload_radius_m']:.3f}",
                                   f"{row['payload_depth_m']:.1f}",
                                   f"{row['payload_speed_m_s']:.2f}",
                                   f"{row['top_tension_N']:.0f}", str(row["stable"]))
                out.print(design)
                return
            orbit = Table(title=f"{model.value} steady orbit, R = {data['turn_radius_m']:g} "
                          f"m at {data['speed_m_s']:g} m/s")
            orbit.add_column("quantity")
            orbit.add_column("value", justify="right")
            for key in ("payload_radius_m", "payload_phase_deg", "payload_depth_m",
                        "top_tension_N", "tip_behind_m", "tip_lateral_m", "branch",
                        "residual_N"):
                orbit.add_row(escape(key), f"{data[key]:.6g}")
            lead = data["leading_eigenvalue"]
            orbit.add_row("stable", f"{data['stable']} (leading {lead[0]:.4g} "
                          f"{lead[1]:+.4g}i 1/s)")
            out.print(orbit)
            for row in data.get("branches", []):
                out.print(f"branch {row['branch']}: payload radius "
                          f"{row['payload_radius_m']:.1f} m, depth "
                          f"{row['payload_depth_m']:.1f} m, "
                          f"{'stable' if row['stable'] else 'unstable'}", highlight=False)
            return
        eq = api.equilibrium(case, model.value, branch=branch)
        if as_json:
            sys.stdout.write(json_text(eq.to_dict()))
            return
        assert isinstance(eq, Equilibrium)
        table = Table(title=f"{model.value} equilibrium at {eq.speed:g} m/s")
        table.add_column("quantity")
        table.add_column("value", justify="right")
        table.add_row(escape("theta [deg]"), f"{eq.theta_deg:.4f}")
        table.add_row(escape("tip behind [m]"), f"{eq.tip_behind:.3f}")
        table.add_row(escape("tip below [m]"), f"{eq.tip_below:.3f}")
        table.add_row(escape("chord length [m]"), f"{eq.chord_length:.3f}")
        if eq.shape is not None:
            table.add_row(escape("top tension [N]"), f"{eq.shape.top_tension:.2f}")
        out.print(table)


def _run_with_progress(run: Callable[[Callable[[float], None]], Result], duration: float,
                       label: str) -> Result:
    with Progress(TextColumn("{task.description}"), BarColumn(), TimeRemainingColumn(),
                  console=err, transient=True, disable=not err.is_terminal) as bar:
        task = bar.add_task(label, total=duration)
        return run(lambda t: bar.update(task, completed=t))


def _require_success(result: Result) -> None:
    if not result.success:
        raise RunFailed(f"{result.model} run failed: {result.message} (nothing was written)")


@app.command()
def simulate(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path(
        "towcable-output/simulate"
    ),
    model: ModelOpt = ModelChoice.multi,
    nodes: Annotated[bool, typer.Option(help="multi-link: keep every node (CSV columns, or "
                                        "nodes.nc with --format netcdf)")] = False,
    data_format: Annotated[str, typer.Option(
        "--format", help="node histories as csv (columns of timeseries.csv) or netcdf "
                         "(nodes.nc)")] = "csv",
    calibration: Annotated[Path | None, typer.Option(
        help="improved model: use this calibration (speed-scheduled, fitted K1, K2)")] = None,
    controller: Annotated[ControllerChoice, typer.Option(
        help="close the loop with the [control] section's tip-height task: 'lqr' its LQR, "
             "'mpc' its model predictive controller ([control.mpc]), each designed on its "
             "design_model and flown on --model for the maneuver's duration")
    ] = ControllerChoice.none,
    plot: Annotated[bool, typer.Option(
        "--plot/--no-plot", help="write the PNG figures (--no-plot skips matplotlib: a "
                                 "faster start in scripts)")] = True,
    rtol: Annotated[float, typer.Option(
        help="integrator tolerance, relative and absolute [SI of each state]; 1e-5 is "
             "0.2 mm on the case study's tip and about twice as fast")] = 1e-8,
    output_interval: Annotated[float, typer.Option(
        help="spacing of the written samples [s]")] = 0.5,
) -> None:
    """Run a model through the case's maneuver; write timeseries.csv, summary.json, a PNG."""
    with _guard():
        from towcable import api
        from towcable.result import json_text, write_outputs
        from towcable.simulation import SimulationOptions

        if data_format not in ("csv", "netcdf"):
            raise CaseFileError(f"--format {data_format!r}: must be csv or netcdf")
        if data_format == "netcdf" and not nodes:
            raise CaseFileError("--format netcdf writes node histories: add --nodes "
                                "(and --model multi)")
        from pydantic import ValidationError

        case = _case(case_file)
        try:
            options = SimulationOptions(store_nodes=nodes, rtol=rtol, atol=rtol,
                                        output_interval=output_interval)
        except ValidationError as exc:
            from towcable.errors import describe_error

            key = str(exc.errors()[0]["loc"][0])
            raise CaseFileError("--" + key.replace("_", "-")
                                + describe_error(exc).removeprefix(key)) from None
        if output_interval > case.maneuver.duration:
            raise CaseFileError(f"--output-interval = {output_interval:g} s: must be at most "
                                f"the maneuver's duration ({case.maneuver.duration:g} s)")
        if calibration is not None and model is not ModelChoice.improved:
            raise CaseFileError(f"--calibration applies to --model improved, not "
                                f"--model {model.value}")
        cal = _calibration(calibration)
        if cal is not None and controller is ControllerChoice.none:
            cal.check(case)
        law = None
        if controller is not ControllerChoice.none and case.tow.circling:
            if controller is not ControllerChoice.lqr:
                raise CaseFileError("a circle flies the orbit-holding LQR: --controller "
                                    "lqr")
            from towcable.spatial.orbit_hold import OrbitHoldLQR, design_orbit_hold

            law = OrbitHoldLQR(design_orbit_hold(case, "improved", case.control.sample_time,
                                                 case.control.limits, cal),
                               case.control.limits)
        elif controller is not ControllerChoice.none:
            from towcable.control.lqr import design_controller

            flown = case.updated({"control": {"controller": controller.value}})
            law = design_controller(flown, calibration=cal)
        result = _run_with_progress(
            lambda cb: api.run(case, model.value, progress=cb, calibration=cal,
                               options=options, controller=law),
            case.maneuver.duration, f"simulating {model.value}",
        )
        _require_success(result)
        summary: dict[str, Any] = {**result.summary(), "case": case.model_dump(mode="json")}
        files: dict[str, Any] = {
            "timeseries.csv": result.csv_text(nodes=nodes and data_format == "csv"),
            "summary.json": json_text(summary),
        }
        if plot:
            from towcable import plotting  # matplotlib only when a figure is written

            files["tip_trajectory.png"] = lambda p: plotting.save(
                plotting.tip_trajectory([result]), p)
        if plot and "payload_east" in result.outputs:
            from towcable import plotting_spatial

            files["top_view.png"] = lambda p: plotting.save(plotting_spatial.top_view([result]),
                                                            p)
            files["view_3d.png"] = lambda p: plotting.save(plotting_spatial.view_3d([result]), p)
        if nodes and data_format == "netcdf":
            if result.nodes is None:
                raise CaseFileError(f"--nodes: the {model.value} model has no nodes; use "
                                    "--model multi")
            from towcable.export import netcdf_writer

            files["nodes.nc"] = netcdf_writer(result, case)
        written = write_outputs(out_dir, files)
        from towcable.maneuver import describe_maneuver

        flew = (describe_maneuver(case.maneuver) if law is None else
                f"the {controller.value} controller's, {case.maneuver.duration:g} s (the "
                "schedules are not used)")
        out.print(f"maneuver: {flew}", highlight=False, markup=False)
        out.print(f"{result.model}: final tip {result.tip_behind[-1]:.2f} m behind, "
                  f"{result.tip_below[-1]:.2f} m below; wrote {len(written)} files to {out_dir}")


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
    with _guard():
        import time

        from towcable import report
        from towcable.reproduce import (
            CaseStudyFailed,
            alternative_readings,
            other_drag_law,
            run_case_study,
            sensitivity,
        )

        started = time.perf_counter()

        case = _case(case_file, duration=duration)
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
    with _guard():
        from towcable import calibration as calib
        from towcable.result import write_file

        case = _case(case_file)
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
        if report:
            _print_validation(result.validation)
        out.print(f"wrote {out_file}")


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
    from towcable.result import write_file
    from towcable.spatial.turn_calibration import (
        TRAINING_RADII,
        VALIDATION_RADII,
        calibrate_turns,
    )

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
    out.print(f"gain x {result.gain_factor:.3f} of eq. 21's, swing-drag fraction "
              f"{result.parameters.swing_drag_fraction:.3f}; 'orbit': the calibrated "
              f"steady orbit's tip from the cable's; wrote {out_file}")
