"""Commands that run the models: params, equilibrium, simulate."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from towcable.cli.common import (
    CaseArg,
    CaseFileError,
    ControllerChoice,
    ModelChoice,
    ModelOpt,
    RunFailed,
    app,
    err,
    guard,
    load_case_arg,
    model_and_calibration,
    out,
)

#: the default ``--model``
MULTI = ModelChoice("multi")

if TYPE_CHECKING:
    from towcable.simulation.result import Result


@app.command()
def params(case_file: CaseArg = None) -> None:
    """Print a case as an editable TOML file: the built-in one (Table 1 and the case
    study's maneuver), or CASE_FILE as towcable reads it (every default filled in, the
    maneuver it flies)."""
    with guard():
        from towcable.case.config import case_to_toml

        sys.stdout.write(case_to_toml(load_case_arg(case_file)))


@app.command()
def equilibrium(
    case_file: CaseArg = None,
    speed: Annotated[float | None, typer.Option(help="tow speed [m/s]")] = None,
    model: ModelOpt = MULTI,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    branch: Annotated[int, typer.Option(
        min=0, help="circle, multi-link: which steady orbit, counted along the continuation "
                    "from the straight tow (0: the first)")] = 0,
    calibration: Annotated[Path | None, typer.Option(
        help="with --model calibrated: its calibration (a turn calibration on a circle)")
    ] = None,
) -> None:
    """Steady-tow equilibrium: cable angle, tip behind and below, chord length (on a
    circle: the steady orbit, payload radius, phase, depth and top tension)."""
    with guard():
        from towcable import api
        from towcable.simulation.result import json_text
        from towcable.statics.equilibria import Equilibrium

        case = load_case_arg(case_file, speed, uses_aircraft=True)
        name, cal = model_and_calibration(model.value, calibration)
        if case.tow.circling:
            data = api.orbit_report(case, name, branch=branch, calibration=cal)
            if case.aircraft is not None and "solutions" not in data:
                data.update(api.aircraft_trim(case, name, calibration=cal,
                                              branch=branch).to_dict())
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
        eq = api.equilibrium(case, name, branch=branch, calibration=cal)
        trim = (api.aircraft_trim(case, name, calibration=cal)
                if case.aircraft is not None else None)
        if as_json:
            sys.stdout.write(json_text({**eq.to_dict(),
                                        **(trim.to_dict() if trim is not None else {})}))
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
        if trim is not None:
            for label, value in (("cable pull behind [N]", trim.cable_pull_behind),
                                 ("cable pull down [N]", trim.cable_pull_down),
                                 ("aircraft drag [N]", trim.aircraft_drag),
                                 ("thrust [N]", trim.thrust), ("power [kW]", trim.power / 1e3),
                                 ("lift coefficient", trim.lift_coefficient)):
                table.add_row(escape(label), f"{value:.4g}")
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
    model: ModelOpt = MULTI,
    nodes: Annotated[bool, typer.Option(help="multi-link: keep every node (CSV columns, or "
                                        "nodes.nc with --format netcdf)")] = False,
    data_format: Annotated[str, typer.Option(
        "--format", help="node histories as csv (columns of timeseries.csv) or netcdf "
                         "(nodes.nc)")] = "csv",
    calibration: Annotated[Path | None, typer.Option(
        help="with --model calibrated: the calibration it flies (speed-scheduled, fitted K1, "
             "K2; a turn calibration on a 3-D case)")] = None,
    controller: Annotated[ControllerChoice, typer.Option(
        help="close the loop with the [control] section's tip-height task: 'lqr' its LQR, "
             "'mpc' its model predictive controller ([control.mpc]), 'robust' its "
             "loop-shaping design ([control.robust]), each designed on its design_model "
             "and flown on --model for the maneuver's duration")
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
    with guard():
        from towcable import api
        from towcable.simulation.result import json_text, write_outputs
        from towcable.simulation.simulate import SimulationOptions

        if data_format not in ("csv", "netcdf"):
            raise CaseFileError(f"--format {data_format!r}: must be csv or netcdf")
        if data_format == "netcdf" and not nodes:
            raise CaseFileError("--format netcdf writes node histories: add --nodes "
                                "(and --model multi)")
        from pydantic import ValidationError

        case = load_case_arg(case_file, uses_aircraft=True)
        try:
            options = SimulationOptions(store_nodes=nodes, rtol=rtol, atol=rtol,
                                        output_interval=output_interval)
        except ValidationError as exc:
            from towcable.case.errors import describe_error

            key = str(exc.errors()[0]["loc"][0])
            raise CaseFileError("--" + key.replace("_", "-")
                                + describe_error(exc).removeprefix(key)) from None
        if output_interval > case.maneuver.duration:
            raise CaseFileError(f"--output-interval = {output_interval:g} s: must be at most "
                                f"the maneuver's duration ({case.maneuver.duration:g} s)")
        name, cal = model_and_calibration(model.value, calibration)
        if cal is not None and controller is ControllerChoice.none:
            cal.check(case)
        law = None
        if controller is not ControllerChoice.none and case.tow.circling:
            if controller is not ControllerChoice.lqr:
                raise CaseFileError("a circle flies the orbit-holding LQR: --controller "
                                    "lqr")
            from towcable.control.orbit_hold import OrbitHoldLQR, design_orbit_hold

            law = OrbitHoldLQR(design_orbit_hold(case, "improved", case.control.sample_time,
                                                 case.control.limits, cal),
                               case.control.limits)
        elif controller is not ControllerChoice.none:
            from towcable.control.lqr import design_controller

            flown = case.updated({"control": {"controller": controller.value}})
            law = design_controller(flown, calibration=cal)
        flies_aircraft = case.aircraft is not None
        if flies_aircraft and nodes:
            raise CaseFileError("--nodes with [aircraft]: the aircraft plant keeps no node "
                                "histories yet (the tip, the aircraft and its forces only)")
        if flies_aircraft and law is not None:
            raise CaseFileError("--controller with [aircraft]: the controllers command the "
                                "aircraft's acceleration, and flying them with the "
                                "aircraft as a plant is not built yet")
        result = _run_with_progress(
            lambda cb: api.run(case, name, progress=cb, calibration=cal,
                               options=options, controller=law, aircraft=flies_aircraft),
            case.maneuver.duration, f"simulating {model.value}",
        )
        _require_success(result)
        summary: dict[str, Any] = {**result.summary(), "case": case.model_dump(mode="json")}
        files: dict[str, Any] = {
            "timeseries.csv": result.csv_text(nodes=nodes and data_format == "csv"),
            "summary.json": json_text(summary),
        }
        if plot:
            from towcable.output import plotting  # matplotlib only when a figure is written

            files["tip_trajectory.png"] = lambda p: plotting.save(
                plotting.tip_trajectory([result]), p)
        if plot and "payload_east" in result.outputs:
            from towcable.output import plotting_3d as plotting_spatial

            files["top_view.png"] = lambda p: plotting.save(plotting_spatial.top_view([result]),
                                                            p)
            files["view_3d.png"] = lambda p: plotting.save(plotting_spatial.view_3d([result]), p)
        if nodes and data_format == "netcdf":
            if result.nodes is None:
                raise CaseFileError(f"--nodes: the {model.value} model has no nodes; use "
                                    "--model multi")
            from towcable.output.export import netcdf_writer

            files["nodes.nc"] = netcdf_writer(result, case)
        written = write_outputs(out_dir, files)
        from towcable.case.maneuver import describe_maneuver

        flew = (describe_maneuver(case.maneuver) if law is None else
                f"the {controller.value} controller's, {case.maneuver.duration:g} s (the "
                "schedules are not used)")
        out.print(f"maneuver: {flew}", highlight=False, markup=False)
        out.print(f"{result.model}: final tip {result.tip_behind[-1]:.2f} m behind, "
                  f"{result.tip_below[-1]:.2f} m below; wrote {len(written)} files to {out_dir}")
