"""``towcable fidelity``: every model's frequency response against the cable's, the
nu-gaps, and the envelope over speed x length."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from towcable.cli.common import (
    CaseArg,
    CaseFileError,
    EnvelopeLengths,
    EnvelopeSpeeds,
    app,
    guard,
    load_calibration_option,
    load_case_arg,
    out,
)


def parse_scale(text: str | None) -> dict[str, float]:
    """``--scale tip_below=10,top_tension=1000``: each signal's unit (outputs are
    divided by it, inputs multiplied)."""
    if not text:
        return {}
    scale: dict[str, float] = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = float("nan")
        if not sep or not name.strip() or number != number:
            raise CaseFileError(f"--scale {text}: {item!r} is not name=number "
                                "(e.g. --scale tip_below=10,top_tension=1000)")
        scale[name.strip()] = number
    return scale


def parse_values(option: str, text: str | None) -> list[float] | None:
    """A comma-separated list of numbers (``--speeds 40,50,60``)."""
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise CaseFileError(f"{option} {text}: must be numbers separated by commas"
                            ) from None


@app.command()
def fidelity(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="results folder")] = Path(
        "towcable-output/fidelity"),
    calibration: Annotated[Path | None, typer.Option(
        help="add this calibration's model (calibrated)")] = None,
    reduce: Annotated[int | None, typer.Option(
        help="add the cable reduced to N balanced states (reduced)")] = None,
    bandwidth: Annotated[float | None, typer.Option(
        help="largest relative error reported up to this frequency [rad/s] (default: the "
             "cable's first mode)")] = None,
    band: Annotated[str | None, typer.Option(
        help="the frequency grid LO,HI [rad/s] (default: 1e-3 to ten times the cable's "
             "third mode)")] = None,
    scale: Annotated[str | None, typer.Option(
        help="signal units, e.g. tip_below=10,top_tension=1000 (default SI)")] = None,
    envelope: Annotated[bool, typer.Option(
        "--envelope", help="also map each simple model's nu-gap over speed x length")
    ] = False,
    speeds: EnvelopeSpeeds = None,
    lengths: EnvelopeLengths = None,
    radii: Annotated[str | None, typer.Option(
        help="envelope turn radii [m], circles only (default: the case's)")] = None,
    threshold: Annotated[float, typer.Option(
        min=0.0, max=1.0, help="the nu-gap contour drawn on the envelope map")] = 0.3,
) -> None:
    """Frequency responses of every model at the steady state (the straight tow, or the
    steady orbit), their relative errors and nu-gaps to the cable; writes
    fidelity.json, bode.png, error.png (and envelope.png, envelope.csv)."""
    with guard():
        from towcable.analysis.envelope import envelope as make_envelope
        from towcable.analysis.fidelity import fidelity as analyse
        from towcable.output import fidelity_plots, plotting
        from towcable.simulation.result import json_text, write_outputs

        case = load_case_arg(case_file)
        cal = load_calibration_option(calibration)
        signals = parse_scale(scale)
        grid = (parse_values("--speeds", speeds), parse_values("--lengths", lengths),
                parse_values("--radii", radii))
        if not envelope and any(v is not None for v in grid):
            raise CaseFileError("--speeds, --lengths and --radii set the envelope's grid: "
                                "add --envelope")
        grid_band = parse_values("--band", band)
        fid = analyse(case, cal, reduce, signals, bandwidth, band=grid_band)
        data = fid.to_dict()
        files: dict[str, object] = {
            "bode.png": lambda p: plotting.save(fidelity_plots.bode(fid), p),
            "error.png": lambda p: plotting.save(fidelity_plots.error(fid), p)}
        env = None
        if envelope:
            env = make_envelope(case, *grid, calibration=cal, reduce=reduce, scale=signals)
            data["envelope"] = env.to_dict()
            files["envelope.csv"] = env.csv()
            files["envelope.png"] = lambda p: plotting.save(
                fidelity_plots.envelope_map(env, threshold), p)
        files = {"fidelity.json": json_text(data), **files}
        write_outputs(out_dir, files)  # type: ignore[arg-type]
        table = Table(title=f"nu-gap to the cable at {fid.speed:g} m/s, "
                            f"{fid.cable_length:g} m (SI unless --scale)")
        table.add_column("channel")
        for name in fid.simple_models():
            table.add_column(escape(name), justify="right")
        gaps = fid.gap_table()
        for key in next(iter(gaps.values()), {}):
            table.add_row(escape(key), *(f"{gaps[m][key]:.3f}" for m in gaps))
        out.print(table)
        for name, reason in fid.unavailable.items():
            out.print(f"{name}: not available ({reason})", markup=False)
        out.print(f"wrote {out_dir}", markup=False)
