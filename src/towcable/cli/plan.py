"""``towcable plan``: an optimal maneuver on the simple model, flown on the cable."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from towcable.cli._app import CaseArg, RunFailed, _calibration, _case, _guard, app, err, out


@app.command()
def plan(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path(
        "towcable-output/plan"),
    calibration: Annotated[Path | None, typer.Option(
        help="plan on this calibration's speed-scheduled model")] = None,
    warm_start: Annotated[Path | None, typer.Option(
        help="plan.json of an earlier plan of the same size (IPOPT starts there)")] = None,
) -> None:
    """Plan the [plan] section's maneuver (CasADi, IPOPT), fly it on the multi-link cable
    open loop and with a tracking LQR: plan.csv, flown.csv, PNGs, summary.json."""
    with _guard():
        from towcable.planning.ocp import PlanningError
        from towcable.planning.study import read_warm_start, run_plan_study, write_plan_study

        case = _case(case_file)
        cal = _calibration(calibration)
        name = "calibrated" if cal is not None else case.plan.design_model
        start = read_warm_start(warm_start, name) if warm_start is not None else None
        try:
            with err.status("planning and flying..."):
                study = run_plan_study(case, cal, start)
        except PlanningError as exc:
            raise RunFailed(f"{exc} (nothing was written)") from None
        write_plan_study(study, out_dir)
        s = study.summary()
        table = Table(title=f"plan on {s['design_model']}: {s['duration_s']:.1f} s, "
                            f"solved in {s['solve_time_s']:.2f} s ({s['iterations']} its)")
        table.add_column("tip error against the target")
        table.add_column(escape("at the end [m]"), justify="right")
        table.add_column(escape("settled [m]"), justify="right")
        table.add_row("predicted (design model)", f"{s['predicted_final_tip_error_m']:.2f}", "-")
        table.add_row("multi-link, open loop", f"{s['truth_open_loop_final_tip_error_m']:.2f}",
                      f"{s['truth_open_loop_settled_tip_error_m']:.2f}")
        table.add_row("multi-link, tracking LQR",
                      f"{s['truth_closed_loop_final_tip_error_m']:.2f}",
                      f"{s['truth_closed_loop_settled_tip_error_m']:.2f}")
        out.print(table)
        out.print(f"top tension {s['truth_min_top_tension_N']:.0f}.."
                  f"{s['truth_max_top_tension_N']:.0f} N; wrote {out_dir}")
