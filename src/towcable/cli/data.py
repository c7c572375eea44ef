"""Commands that hand results on: animate, export."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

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

if TYPE_CHECKING:
    from towcable.case.case import Case

export_app = typer.Typer(no_args_is_help=True, help="Write a case or a run for other tools.")
app.add_typer(export_app, name="export")


def _run_folder(folder: Path) -> tuple[Case, Any]:
    """The case and node histories of a folder written by ``simulate --nodes``."""
    from towcable.case.case import validate_case

    summary_path = folder / "summary.json"
    netcdf = folder / "nodes.nc"
    csv_path = folder / "timeseries.csv"
    if not summary_path.exists():
        raise CaseFileError(f"{folder}: not a run folder (no summary.json); write one with "
                            "towcable simulate --model multi --nodes --out DIR")
    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    case = validate_case(summary["case"], str(summary_path))
    if netcdf.exists():
        import xarray as xr

        with xr.open_dataset(netcdf) as data:
            return case, {k: data[k].values for k in
                          ("time", "behind", "below", "speed", "cable_length")}
    import numpy as np

    header = csv_path.read_text(encoding="utf-8").splitlines()[0].split(",")
    nodes = sorted({int(h[4:].split("_")[0]) for h in header if h.startswith("node")})
    if not nodes:
        raise CaseFileError(f"{folder}: the run kept no node histories; rerun it with "
                            "towcable simulate --model multi --nodes")
    table = np.genfromtxt(csv_path, delimiter=",", names=True)
    return case, {"time": table["t_s"], "speed": table["speed_m_s"],
                  "cable_length": table["cable_length_m"],
                  "behind": np.column_stack([table[f"node{j}_behind_m"] for j in nodes]),
                  "below": np.column_stack([table[f"node{j}_below_m"] for j in nodes])}


@app.command()
def animate(
    source: Annotated[Path | None, typer.Argument(
        help="a case file (simulated now) or a run folder from simulate --nodes")] = None,
    out_file: Annotated[Path, typer.Option("--out", "-o", help="animation (.gif or .mp4)")
                        ] = Path("towcable-output/cable.gif"),
    fps: Annotated[int, typer.Option(min=1, max=60, help="frames per second")] = 20,
    every: Annotated[int | None, typer.Option(min=1, help="draw every N-th sample")] = None,
    simple: Annotated[bool, typer.Option(
        "--simple/--no-simple", help="draw the single and improved models' links")] = True,
) -> None:
    """Animate the multi-link cable in the aircraft's frame (side view)."""
    with guard():
        from towcable import api
        from towcable.output.animate import cable_animation, check_target
        from towcable.simulation.simulate import SimulationOptions

        check_target(out_file)
        sampling = SimulationOptions(output_interval=0.5, store_nodes=True)
        if source is not None and source.is_dir():
            case, data = _run_folder(source)
        else:
            case = load_case_arg(source)
            run = api.run(case, "multi", options=sampling)
            if not run.success:
                raise RunFailed(f"multi run failed: {run.message} (nothing was written)")
            assert run.nodes is not None
            data = {"time": run.t, "behind": run.nodes.behind, "below": run.nodes.below,
                    "speed": run["speed"], "cable_length": run["cable_length"]}
        links = {}
        if simple:
            import numpy as np

            for name in ("single", "improved"):
                r = api.run(case, name, options=sampling)
                if r.success:
                    links[name] = (np.interp(data["time"], r.t, r.tip_behind),
                                   np.interp(data["time"], r.t, r.tip_below))
        frames = cable_animation(data["time"], data["behind"], data["below"], data["speed"],
                                 data["cable_length"], out_file, links=links, fps=fps,
                                 every=every)
        out.print(f"wrote {out_file}: {frames} frames at {fps} fps")


@export_app.command("moordyn")
def export_moordyn(
    case_file: CaseArg = None,
    out_file: Annotated[Path, typer.Option("--out", "-o", help="MoorDyn input file")] = Path(
        "towcable-output/moordyn.txt"),
    time_step: Annotated[float, typer.Option(min=1e-6, help="MoorDyn dtM [s]")] = 2e-3,
    scheme: Annotated[str, typer.Option(help="MoorDyn tScheme")] = "RK2",
) -> None:
    """The case's cable in air as a MoorDyn v2 input file (aircraft a coupled point)."""
    with guard():
        from towcable.output.crosscheck import MOORDYN_SCHEMES
        from towcable.output.export import moordyn_file
        from towcable.simulation.result import write_file

        if scheme.lower() not in {s.lower() for s in MOORDYN_SCHEMES}:
            raise CaseFileError(f"--scheme {scheme!r}: must be one of "
                                f"{', '.join(MOORDYN_SCHEMES)}")
        case = load_case_arg(case_file)
        write_file(out_file, moordyn_file(case, time_step, scheme))
        law = case.multilink
        if (law.drag_evaluation, law.tangential_area, law.drag_magnitude) != (
                "nodes", "perimeter", "normal"):
            err.print("note: MoorDyn lumps drag at nodes on pi d; this case's drag law "
                      "differs (see the file's header)", highlight=False)
        out.print(f"wrote {out_file}")


@export_app.command("fmu")
def export_fmu(
    case_file: CaseArg = None,
    model: Annotated[str, typer.Option(
        "--model", "-m", help="single, improved, calibrated (with --calibration) or reduced "
                              "(with --reduce)")] = "improved",
    calibration: Annotated[Path | None, typer.Option(
        help="with --model calibrated: the calibration it exports")] = None,
    out_file: Annotated[Path, typer.Option("--out", "-o", help="the FMU file (.fmu)")] = Path(
        "towcable-output/towcable.fmu"),
    sources_only: Annotated[bool, typer.Option(
        "--sources-only", help="write C sources only (no compiler needed; FMPy's or "
                               "Simulink's compile step builds them)")] = False,
    reduce: Annotated[int | None, typer.Option(
        help="with --model reduced: the reduced cable's number of states")] = None,
) -> None:
    """The case's simple model (or the reduced cable) as an FMI 2.0 FMU (Model Exchange
    and Co-Simulation, C sources and a Linux binary) for Simulink, OpenModelica, Dymola
    and FMPy."""
    with guard():
        from towcable.cli.common import model_and_calibration
        from towcable.output.fmu import export_fmu as write

        case = load_case_arg(case_file, uses_aircraft=True)  # in every simple model
        name, cal = model_and_calibration(model, calibration, turns_allowed=False)
        result = write(case, name, out_file, calibration=cal, sources_only=sources_only,
                       reduce=reduce)
        kind = "compiled for linux64" if result.compiled else "sources only"
        out.print(f"wrote {result.path} ({result.model_identifier}, Model Exchange and "
                  f"Co-Simulation, {kind}) in {result.seconds:.1f} s", highlight=False)
