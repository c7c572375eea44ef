"""``towcable orbits``: the branch diagram of the steady circular tow, with stability."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from towcable.cli.common import CaseArg, CaseFileError, app, err, guard, load_case_arg, out


@app.command()
def orbits(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="results folder")] = Path(
        "towcable-output/orbits"),
    radius_min: Annotated[float | None, typer.Option(help="smallest turn radius [m]")] = None,
    radius_max: Annotated[float | None, typer.Option(help="largest turn radius [m]")] = None,
    speed_min: Annotated[float | None, typer.Option(help="lowest airspeed [m/s]")] = None,
    speed_max: Annotated[float | None, typer.Option(help="highest airspeed [m/s]")] = None,
    length_min: Annotated[float | None, typer.Option(help="shortest cable [m]")] = None,
    length_max: Annotated[float | None, typer.Option(help="longest cable [m]")] = None,
    points: Annotated[int, typer.Option(min=2, max=2000, help="samples of the range")] = 40,
) -> None:
    """Every steady orbit over a range of turn radius (default: a third of the case's to
    three times it), airspeed or cable length, with its stability: orbits.csv, orbits.png
    (stable solid, unstable dashed, folds dotted) and summary.json."""
    with guard():
        from towcable.analysis import branches as diagram_module
        from towcable.output import plotting
        from towcable.output.plotting_3d import branch_diagram
        from towcable.simulation.result import json_text, write_outputs

        case = load_case_arg(case_file)
        given = {name: (lo, hi) for name, lo, hi in (
            ("turn_radius", radius_min, radius_max), ("speed", speed_min, speed_max),
            ("cable_length", length_min, length_max)) if lo is not None or hi is not None}
        if len(given) > 1:
            named = " and ".join(f"--{diagram_module.OPTIONS[n]}-*" for n in given)
            raise CaseFileError("give one range: --radius-*, --speed-* or --length-*, "
                                f"not {named}")
        parameter, (low, high) = next(iter(given.items()), ("turn_radius", (None, None)))
        if low is None or high is None:
            if given:
                short = diagram_module.OPTIONS[parameter]
                raise CaseFileError(f"give both --{short}-min and --{short}-max")
            radius = abs(case.tow.turn_radius or 0.0) or 2.0 * case.cable.length
            low, high = radius / 3.0, radius * 3.0
        with err.status("continuing the orbits..."):
            diagram = diagram_module.branch_diagram(case, parameter,  # type: ignore[arg-type]
                                                    low, high, points)
        column = diagram_module.PARAMETERS[parameter][2]
        figure = branch_diagram(column.replace("_m_s", " [m/s]").replace("_m", " [m]")
                                .replace("_", " "), column,
                                diagram_module.by_branch(diagram.points),
                                [f.value for f in diagram.folds],
                                log_x=parameter == "turn_radius")
        write_outputs(out_dir, {"orbits.csv": diagram_module.csv_text(diagram),
                                "summary.json": json_text(diagram.summary()),
                                "orbits.png": lambda p: plotting.save(figure, p)},
                      run_folder=False)
        s = diagram.summary()
        out.print(f"{s['orbits']} orbits at {s['samples']} values of {column}; "
                  f"{s['most_branches']} branch(es) at most, {s['unstable_orbits']} unstable, "
                  f"{len(s['folds'])} fold(s); wrote {out_dir}", highlight=False)
