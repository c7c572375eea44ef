"""Control-design commands: linearize, modes, control."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from towcable.cli.common import (
    AIRCRAFT_NOT_FLOWN,
    CaseArg,
    CaseFileError,
    EnvelopeLengths,
    EnvelopeSpeeds,
    ModelChoice,
    app,
    guard,
    load_calibration_option,
    load_case_arg,
    model_and_calibration,
    out,
    require_all,
)
from towcable.cli.run import err

#: the default ``--model`` of linearize (every name is offered: ``exact`` is refused in
#: one line saying why)
IMPROVED = ModelChoice("improved")


@app.command()
def linearize(
    case_file: CaseArg = None,
    model: Annotated[ModelChoice, typer.Option("--model", "-m", help="which model")
                     ] = IMPROVED,
    speed: Annotated[float | None, typer.Option(help="steady tow speed [m/s]")] = None,
    cable_length: Annotated[float | None, typer.Option(help="deployed length [m]")] = None,
    calibration: Annotated[Path | None, typer.Option(
        help="with --model calibrated: its calibration (speed-scheduled; a turn "
             "calibration on a circle)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    mat_file: Annotated[Path | None, typer.Option("--out", help="also write a MATLAB .mat")
                        ] = None,
    branch: Annotated[int, typer.Option(
        min=0, help="circle, multi: which steady orbit (as equilibrium --branch)")] = 0,
    reduce: Annotated[int | None, typer.Option(
        help="with --model multi: balanced truncation to N states (the model 'reduced'; "
             "adds hankel_singular_values and error_bound)")] = None,
    aircraft: Annotated[bool, typer.Option(
        "--aircraft", help="the case's [aircraft] in the loop: thrust (its command's "
        "deviation from the trim) in place of the aircraft's acceleration")] = False,
) -> None:
    """State-space model (A, B, C, D) at a steady tow (on a circle: about the steady
    orbit, in the turning frame); exact derivatives."""
    with guard():
        from towcable.api import linearize as linear_model
        from towcable.simulation.result import json_text, write_file

        case = load_case_arg(case_file, speed, uses_aircraft=aircraft)
        if mat_file is not None and mat_file.suffix != ".mat":
            raise CaseFileError(f"--out {mat_file}: must name a .mat file")
        name, cal = model_and_calibration(model.value, calibration)
        if reduce is not None and name != "multi":
            raise CaseFileError(f"--reduce truncates the cable: use --model multi, not "
                                f"--model {name}")
        if aircraft and reduce is not None:
            raise CaseFileError("--aircraft with --reduce: the reduced cable has no aircraft "
                                "in its loop")
        # a plane calibration's breathing answers gusts alone: kept, so that the JSON's
        # gust entry is the calibrated model's own
        lm = linear_model(case, name, cable_length=cable_length, calibration=cal,
                          branch=branch, aircraft=aircraft, gust_states=True)
        if reduce is not None:
            from towcable.control.reduction import reduce as truncate

            lm = truncate(lm, reduce)
        if mat_file is not None:
            import io

            from scipy.io import savemat

            buffer = io.BytesIO()
            savemat(buffer, lm.mat_dict())
            write_file(mat_file, buffer.getvalue())
        if as_json:
            data = lm.to_dict()
            if lm.frame == "plane":  # what the tip-height controllers read
                from towcable.control.certificate import measurement_dict

                data["measurements"] = measurement_dict(lm)
            sys.stdout.write(json_text(data))
            return
        table = Table(title=f"{lm.model} linearised at {lm.operating_point.speed:g} m/s, "
                            f"{lm.operating_point.cable_length:g} m: {len(lm.states)} states")
        for name in ("eigenvalue [1/s]", "frequency [Hz]", "damping ratio"):
            table.add_column(escape(name), justify="right")
        from towcable.control.modes import describe

        for e in lm.eigenvalues()[:12]:
            if e.imag < 0:
                continue
            frequency, ratio = describe(complex(e))
            table.add_row(f"{e.real:.4g} {e.imag:+.4g}i", f"{frequency:.4g}", f"{ratio:.3f}")
        out.print(table)


@app.command()
def modes(
    case_file: CaseArg = None,
    speed: Annotated[float | None, typer.Option(help="steady tow speed [m/s]")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object (no figure "
                                          "unless --png is given)")] = False,
    png: Annotated[Path | None, typer.Option(
        help="mode-shape figure (PNG) [default: towcable-output/modes.png, none with "
             "--json]")] = None,
    count: Annotated[int, typer.Option(min=1, max=10000, help="modes listed")] = 12,
    calibration: Annotated[Path | None, typer.Option(
        help="add the calibrated model's swing to the comparison")] = None,
    branch: Annotated[int, typer.Option(
        min=0, help="circle: which steady orbit (as equilibrium --branch)")] = 0,
) -> None:
    """The multi-link cable's modes at a steady tow (on a circle: about its orbit, in the
    turning frame), and the simple models' swing."""
    with guard():
        from towcable.api import linearize as linear_model
        from towcable.control.modes import cable_modes, describe_text, simple_swing
        from towcable.simulation.result import json_text, write_outputs

        case = load_case_arg(case_file, speed)
        cal = load_calibration_option(calibration)
        if cal is not None:
            cal.check(case)
        found, lm = cable_modes(case, linear=linear_model(case, "multi", branch=branch)
                                if case.tow.circling else None)
        swing = next((m for m in found if m.kind == "swing"), None)
        comparison: dict[str, Any] = {
            "multi": None if swing is None else {
                k: v for k, v in swing.to_dict().items() if k != "shape"}}
        designs: list[tuple[str, Any]] = [("single", None), ("improved", None)]
        if cal is not None:
            designs.append(("calibrated", cal))
        for name, used in designs:
            try:
                comparison[name] = simple_swing(linear_model(
                    case, "improved" if used is not None else name, calibration=used))
            except ValueError as exc:  # e.g. no payload drag to match
                comparison[name] = {"error": str(exc)}
        data = {"model": "multi", "speed_m_s": lm.operating_point.speed, "frame": lm.frame,
                **({"turn_radius_m": lm.turn_radius} if lm.turn_radius is not None else {}),
                "modes": [m.to_dict() for m in found[:count]], "swing_comparison": comparison}
        notes = [f"{name} swing: {describe_text(complex(*entry['eigenvalue']))}"
                 for name, entry in comparison.items()
                 if entry is not None and entry.get("eigenvalue") is not None]
        if png is None and not as_json:
            png = Path("towcable-output/modes.png")
        if png is not None:
            from towcable.output import plotting

            shown = [m for m in found if m.kind != "axial"][:4]
            dims = 3 if lm.frame == "turning" else 2
            x0 = lm.operating_point.state[: 2 * dims * case.cable.elements].reshape(
                -1, 2 * dims)
            behind = [0.0, *(-x0[:, 0])]
            below = [0.0, *(-x0[:, dims - 1])]
            # a 3-D shape is drawn in its behind-below projection
            figure = plotting.mode_shapes(behind, below,
                                          [(m.label(), m.shape[:, [0, -1]]) for m in shown],
                                          scale=0.1 * case.cable.length, notes=notes)
            write_outputs(png.parent, {png.name: lambda p: plotting.save(figure, p)},
                          run_folder=False)
        if as_json:
            sys.stdout.write(json_text(data))
            return
        table = Table(title=f"multi-link modes at {lm.operating_point.speed:g} m/s")
        for name in ("kind", "frequency [Hz]", "period [s]", "damping ratio", "tau [s]"):
            table.add_column(escape(name), justify="right")
        for m in found[:count]:
            period = f"{m.period_s:.4g}" if m.period_s else "-"
            tau = f"{m.time_constant_s:.4g}" if m.time_constant_s else "-"
            table.add_row(m.kind, f"{m.frequency_hz:.4g}", period, f"{m.damping_ratio:.3f}",
                          tau)
        out.print(table)
        for line in notes:
            out.print(line, highlight=False, markup=False)
        if png is not None:
            out.print(f"wrote {png}")


@app.command()
def control(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path(
        "towcable-output/control"),
    calibration: Annotated[Path | None, typer.Option(
        help="design the improved LQR on this calibration's scheduled model (a circle: a "
             "turn calibration's)")] = None,
    reduce: Annotated[int | None, typer.Option(
        help="also design on the cable reduced to N states (reduced: the LQR with a "
             "Kalman filter of its balanced states)")] = None,
    envelope: Annotated[bool, typer.Option(
        "--envelope", help="also map each design's certificate over speed x length")
                        ] = False,
    speeds: EnvelopeSpeeds = None,
    lengths: EnvelopeLengths = None,
) -> None:
    """Tip-height LQR designed on improved (calibrated with --calibration) and on single
    (and on reduced with --reduce), flown on each and on the multi-link model:
    closed_loop.csv, PNGs, summary.json.  On a
    circle case: the orbit-holding LQR (turn rate, speed, reel) designed on the
    turn-matched model, flown on it and on the 3-D cable in the case's wind and
    turbulence: summary.json and orbit_hold.png."""
    with guard():
        from towcable.output import control_files as files
        from towcable.studies.control import run_study

        case = load_case_arg(case_file, uses_aircraft=True)
        if case.aircraft is not None and "thrust" not in case.control.inputs:
            err.print(AIRCRAFT_NOT_FLOWN, markup=False, highlight=False)
        if case.tow.circling:
            if reduce is not None or envelope:
                raise CaseFileError("control --reduce and --envelope: the orbit hold "
                                    "designs on a pendulum; they are for the plane's "
                                    "tip-height task")
            _orbit_hold(case, out_dir, load_calibration_option(calibration))
            return
        from towcable.cli.fidelity import parse_values

        grid = (parse_values("--speeds", speeds), parse_values("--lengths", lengths))
        if not envelope and any(v is not None for v in grid):
            raise CaseFileError("--speeds and --lengths set the envelope's grid: add "
                                "--envelope")
        cal = load_calibration_option(calibration, turns_allowed=False)
        with err.status(f"designing and flying the {case.control.controller} "
                        "controllers..."):
            study = run_study(case, calibration=cal, reduce=reduce,
                              envelope=grid if envelope else None)
        require_all("closed-loop run", ((f"{name} {kind}", r)
                                         for name, runs in study.runs.items()
                                         for kind, r in runs.items()))
        files.write_control_study(study, out_dir)
        summary = study.summary()["designs"]
        # every cell whole at 80 columns: the units go to the title
        table = Table(title=escape(
            f"tip_below step {case.control.tip_below_step:g} m at "
            f"{case.control.step_time:g} s, prediction against truth: final and rms error, "
            "overshoot [m], settling [s], top tension min..max [N]"))
        for name in ("design", "flown on", "final", "overshoot", "settling", "rms", "tension"):
            table.add_column(name, justify="right", no_wrap=True)
        for name, block in summary.items():
            for kind in ("predicted", "truth"):
                m = block[kind]
                settle = "-" if m["settling_time_s"] is None else f"{m['settling_time_s']:.1f}"
                tension = (f"{m['min_top_tension_N']:.0f}..{m['max_top_tension_N']:.0f}"
                           if "max_top_tension_N" in m else "-")
                table.add_row(name, name if kind == "predicted" else "multi",
                              f"{m['final_error_m']:.2f}", f"{m['max_overshoot_m']:.1f}",
                              settle, f"{m['tip_below_rms_error_m']:.2f}", tension)
        out.print(table)
        for name, block in summary.items():
            cert = block.get("certificate")
            if cert is not None:
                verdict = "certified" if cert["certified"] else "not certified"
                flown = "stable" if cert["stable_on_cable"] else "UNSTABLE"
                pm = cert["phase_margin_deg"]
                out.print(f"{name}: b(P, K) {cert['stability_margin']:.3f} against nu-gap "
                          f"{cert['nu_gap']:.3f}, {verdict}; {flown} on the cable's "
                          "linearisation"
                          + (f", phase margin {pm:.0f} deg" if pm is not None else ""),
                          markup=False, highlight=False)
        if study.envelope is not None:
            import numpy as np

            env = study.envelope
            for name in env.gaps:
                cells = np.isfinite(env.gaps[name])
                out.print(f"{name} over the envelope: certified at "
                          f"{int(np.nansum(env.certified[name]))} and stable at "
                          f"{int(np.nansum(env.stable[name]))} of {int(cells.sum())} points",
                          markup=False, highlight=False)
        gusts = case.environment.turbulence
        if gusts is not None:
            out.print(f"flown in {gusts.model} turbulence "
                      f"({gusts.intensity or 'sigma ' + str(gusts.sigma)}, seed {gusts.seed})")
        out.print(f"wrote closed_loop.csv, summary.json and figures to {out_dir}")




def _orbit_hold(case: Any, out_dir: Path, calibration: Any = None) -> None:
    from towcable.output import plotting
    from towcable.output.plotting_3d import orbit_hold
    from towcable.simulation.result import json_text, write_outputs
    from towcable.studies.orbit_hold import orbit_errors, run_orbit_hold_study

    with err.status("designing and flying the orbit-holding LQR..."):
        study = run_orbit_hold_study(case, calibration=calibration)
    require_all("closed-loop run", ((f"{kind} {name}", r) for kind, pair in study.runs.items()
                                     for name, r in pair.items()))
    d = study.design
    series = {}
    for kind, pair in study.runs.items():
        for name, result in pair.items():
            label = f"{'truth (multi)' if kind == 'truth' else d.model} {name}"
            series[label] = (result.t, *orbit_errors(result, d.payload_radius,
                                                     d.payload_depth))
    figure = orbit_hold(series)
    write_outputs(out_dir, {"summary.json": json_text(study.summary()),
                            "orbit_hold.png": lambda p: plotting.save(figure, p)},
                  run_folder=False)
    table = Table(title=f"holding the payload {d.payload_radius:.1f} m from the axis, "
                        f"{d.payload_depth:.1f} m down (R = {d.linear.turn_radius:g} m)")
    for name in ("flown on", "control", "max radius error [m]", "max depth error [m]"):
        table.add_column(escape(name), justify="right")
    for block in study.summary()["runs"].values():
        for name in ("open_loop", "lqr"):
            table.add_row(block["model"], name.replace("_", " "),
                          f"{block[name]['max_radius_error_m']:.2f}",
                          f"{block[name]['max_depth_error_m']:.2f}")
    out.print(table)
    out.print(f"flown, open and closed loop alike: {escape(study.flown)}")
    if study.maneuver_not_flown:
        out.print("the maneuver's speed and reel schedules are not flown: the LQR commands "
                  "those inputs")
    out.print(f"wrote summary.json and orbit_hold.png to {out_dir}")
