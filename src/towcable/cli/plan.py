"""``towcable plan``: an optimal maneuver on the simple model, flown on the cable."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from towcable.cli.common import (
    AIRCRAFT_NOT_FLOWN,
    CaseArg,
    CaseFileError,
    RunFailed,
    app,
    err,
    guard,
    load_calibration_option,
    load_case_arg,
    out,
    require_all,
)


@app.command()
def plan(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path(
        "towcable-output/plan"),
    calibration: Annotated[Path | None, typer.Option(
        help="plan on this calibration's speed-scheduled model (a turn target: a turn "
             "calibration's model)")] = None,
    warm_start: Annotated[Path | None, typer.Option(
        help="plan.json of an earlier plan of the same size (IPOPT starts there)")] = None,
) -> None:
    """Plan the [plan] section's maneuver (CasADi, IPOPT), fly it on the multi-link cable
    open loop and with a tracking LQR: plan.csv, flown.csv, PNGs, summary.json."""
    with guard():
        from towcable.output.plan_files import read_warm_start, write_plan_study
        from towcable.planning.ocp import PlanningError
        from towcable.studies.plan import run_plan_study

        case = load_case_arg(case_file, uses_aircraft=True)
        if case.aircraft is not None and (case.plan.bounds.thrust is None
                                          or case.plan.target.turning):
            err.print(AIRCRAFT_NOT_FLOWN, markup=False, highlight=False)
        if case.plan.target.turning:
            if case.plan.bounds.thrust is not None:
                raise CaseFileError("plan.bounds.thrust: a turn plan flies the aircraft's "
                                    "motion as given (thrust plans are straight tows)")
            if warm_start is not None:
                raise CaseFileError("a turn target plans on the turn-matched pendulum or a "
                                    "turn calibration's model: no --warm-start")
            turns = None
            if calibration is not None:
                from towcable.matching.turn_calibration import load_turn_calibration

                turns = load_turn_calibration(calibration)
            _turn_plan(case, out_dir, turns)
            return
        cal = load_calibration_option(calibration, turns_allowed=False)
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


def _turn_plan(case: object, out_dir: Path, calibration: object = None) -> None:
    from towcable.output import plotting
    from towcable.output.plotting_3d import turn_plan_errors
    from towcable.planning.ocp import PlanningError
    from towcable.simulation.result import json_text, write_outputs
    from towcable.studies.turn_plan import run_turn_plan_study

    try:
        with err.status("planning the turn and flying it..."):
            study = run_turn_plan_study(case, calibration)  # type: ignore[arg-type]
    except PlanningError as exc:
        raise RunFailed(f"{exc} (nothing was written)") from None
    require_all("a flight on the cable", study.runs.items())
    figure = turn_plan_errors({name.replace("_", " "): (r.t, study.errors(name))
                               for name, r in study.runs.items()}, study.plan.duration)
    write_outputs(out_dir, {"summary.json": json_text(study.summary()),
                            "turn_plan.png": lambda p: plotting.save(figure, p)},
                  run_folder=False)
    s = study.summary()
    table = Table(title=f"into R = {s['target_turn_radius_m']:g} m: {s['duration_s']:.1f} s "
                        f"planned, solved in {s['solve_time_s']:.2f} s ({s['iterations']} its)")
    for name in ("flown on the cable", "tip error at the end [m]", "largest after [m]"):
        table.add_column(escape(name), justify="right")
    for label, key in (("plan, open loop", "truth_open_loop"),
                       ("plan, tracking LQR", "truth_closed_loop"),
                       ("plain ramp", "ramp")):
        table.add_row(label, f"{s[key + '_final_tip_error_m']:.2f}",
                      f"{s[key + '_settle_max_tip_error_m']:.2f}")
    out.print(table)
    out.print(f"wrote summary.json and turn_plan.png to {out_dir}")
