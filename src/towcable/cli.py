"""The ``towcable`` command: thin glue over :mod:`towcable.api`.

Every failure the user can cause prints one line (``error: ...``) on stderr and exits
non-zero: 2 for bad input, 1 for a run that failed numerically.  No traceback.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from towcable import api
from towcable.case import Case, builtin_case
from towcable.config import CaseFileError, case_to_toml, describe_error, load_case
from towcable.errors import CalibrationError
from towcable.result import Result, json_text, write_file, write_outputs
from towcable.simulate import SimulationOptions
from towcable.statics import StaticsError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Aerial towed-cable models: single-link, multi-link, matching and the paper's case.",
)
out = Console()
err = Console(stderr=True)


class ModelChoice(StrEnum):
    single = "single"
    multi = "multi"
    improved = "improved"
    exact = "exact"


class ControllerChoice(StrEnum):
    none = "none"
    lqr = "lqr"


class RunFailed(RuntimeError):
    """A run that did not succeed (integrator, slack cable, non-finite state)."""


def _fail(message: str, code: int) -> NoReturn:
    err.print(f"error: {message}", highlight=False, markup=False, soft_wrap=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def _guard() -> Iterator[None]:
    """Turn every expected failure into one line and an exit code."""
    try:
        yield
    except typer.Exit:
        raise
    except RunFailed as exc:
        _fail(str(exc), 1)
    except (CaseFileError, CalibrationError) as exc:
        _fail(str(exc), 2)
    except ValidationError as exc:
        _fail(describe_error(exc), 2)
    except (StaticsError, ValueError, OSError) as exc:
        _fail(str(exc).splitlines()[0] if str(exc) else type(exc).__name__, 2)
    except KeyboardInterrupt:
        _fail("interrupted; nothing was written", 130)
    except Exception as exc:  # a bug: still one line, never a traceback
        _fail(f"internal error ({type(exc).__name__}: {exc}); please report it", 3)


def _case(path: Path | None, speed: float | None = None, duration: float | None = None
          ) -> Case:
    """The built-in or file case, with command-line overrides validated like the file."""
    case = builtin_case() if path is None else load_case(path)
    overrides = (("--speed", "tow", "speed", speed),
                 ("--duration", "maneuver", "duration", duration))
    for option, section, key, value in overrides:
        if value is not None:
            try:
                case = case.updated({section: {key: value}})
            except ValidationError as exc:
                raise CaseFileError(f"{option}: {describe_error(exc)}") from None
    return case


CaseArg = Annotated[
    Path | None, typer.Argument(help="TOML case file (default: the paper's Table 1 case)")
]
ModelOpt = Annotated[ModelChoice, typer.Option("--model", "-m", help="which model")]


@app.command()
def params() -> None:
    """Print the built-in case (Table 1 and the default maneuver) as an editable TOML file."""
    with _guard():
        sys.stdout.write(case_to_toml(builtin_case()))


@app.command()
def equilibrium(
    case_file: CaseArg = None,
    speed: Annotated[float | None, typer.Option(help="tow speed [m/s]")] = None,
    model: ModelOpt = ModelChoice.single,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Steady-tow equilibrium: cable angle, tip behind and below, chord length."""
    with _guard():
        case = _case(case_file, speed)
        eq = api.equilibrium(case, model.value)
        if as_json:
            sys.stdout.write(json_text(eq.to_dict()))
            return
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
    model: ModelOpt = ModelChoice.single,
    nodes: Annotated[bool, typer.Option(help="multi-link: add every node to the CSV")] = False,
    calibration: Annotated[Path | None, typer.Option(
        help="improved model: use this calibration (speed-scheduled, fitted K1, K2)")] = None,
    controller: Annotated[ControllerChoice, typer.Option(
        help="close the loop: 'lqr' is the [control] section's tip-height LQR (designed on "
             "its design_model), flown on --model for the maneuver's duration")
    ] = ControllerChoice.none,
) -> None:
    """Run a model through the case's maneuver; write timeseries.csv, summary.json, a PNG."""
    with _guard():
        case = _case(case_file)
        if calibration is not None and model is not ModelChoice.improved:
            raise CaseFileError(f"--calibration applies to --model improved, not "
                                f"--model {model.value}")
        cal = _calibration(calibration)
        if cal is not None and controller is ControllerChoice.none:
            cal.check(case)
        law = None
        if controller is ControllerChoice.lqr:
            from towcable.control.lqr import TipHeightLQR, design

            c = case.control
            law = TipHeightLQR(design(case, calibration=cal), c.tip_below_step, c.step_time,
                               c.limits)
        result = _run_with_progress(
            lambda cb: api.run(case, model.value, progress=cb, calibration=cal,
                               options=SimulationOptions(store_nodes=nodes), controller=law),
            case.maneuver.duration, f"simulating {model.value}",
        )
        _require_success(result)
        from towcable import plotting

        summary: dict[str, Any] = {**result.summary(), "case": case.model_dump(mode="json")}
        written = write_outputs(out_dir, {
            "timeseries.csv": result.csv_text(nodes=nodes),
            "summary.json": json_text(summary),
            "tip_trajectory.png": lambda p: plotting.save(plotting.tip_trajectory([result]), p),
        })
        out.print(f"{model.value}: final tip {result.tip_behind[-1]:.2f} m behind, "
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


def _print_study(summaries: list[dict[str, Any]], out_dir: Path, wall: float) -> None:
    table = Table(title="Case study: towcable under each drag law, against the paper")
    table.add_column("quantity")
    for s in summaries:
        table.add_column(escape(f"drag: {s['multilink']['drag_magnitude']}"), justify="right")
    table.add_column("paper", justify="right")
    paper = summaries[0]["paper"]
    table.add_row("p2", *(f"{s['p2']:.4f}" for s in summaries), f"{paper['p2']:.4f}")
    table.add_row("p1E", *(f"{s['p1E']:.3f}" for s in summaries), "-")
    table.add_row(escape("theta_E [deg]"), *(f"{s['theta_E_deg']:.2f}" for s in summaries),
                  "-")
    for axis in ("x", "y"):
        for label, key in (("simple", "simple"), ("improved", "improved"), ("exact", "exact")):
            cells = [f"{s['max_error_m'][key][axis]:.3g} m "
                     f"({s['max_error_percent_of_length'][key][axis]:.2f} %)"
                     for s in summaries]
            ref = "-"
            if key == "improved":
                ref = (f"{paper['max_error_m']['improved'][axis]:.2f} m "
                       f"({paper['max_error_percent_of_length']['improved'][axis]:.2f} %)")
            table.add_row(f"{label}: max tip error {axis}", *cells, ref)
    out.print(table)
    out.print(f"wrote figures, timeseries.csv, summary.json and report.md to {out_dir} "
              f"in {wall:.1f} s")


@app.command()
def calibrate(
    case_file: CaseArg = None,
    out_file: Annotated[Path, typer.Option("--out", "-o", help="calibration file (JSON)")] = Path(
        "towcable-output/calibration.json"),
    report: Annotated[bool, typer.Option(
        "--report", help="print the held-out validation table")] = False,
) -> None:
    """Fit K1, K2 and the speed schedule against multi-link runs; write a calibration file."""
    with _guard():
        from towcable import calibration as calib

        case = _case(case_file)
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
    table = Table(title="Held-out maneuvers: max tip error, m (% of L)")
    table.add_column("maneuver")
    for name in ("unadjusted", "paper", "fitted", "scheduled"):
        table.add_column(name, justify="right")
    for row in rows:
        cells = [f"{row[m]['max_error_m']:.2f} ({row[m]['max_error_percent']:.2f}%)"
                 for m in ("unadjusted", "paper", "fitted", "scheduled")]
        table.add_row(row["maneuver"], *cells)
    out.print(table)


def _calibration(path: Path | None) -> Any:
    if path is None:
        return None
    from towcable.calibration import load_calibration

    return load_calibration(path)


class LinearModelChoice(StrEnum):
    single = "single"
    multi = "multi"
    improved = "improved"


@app.command()
def linearize(
    case_file: CaseArg = None,
    model: Annotated[LinearModelChoice, typer.Option("--model", "-m", help="which model")
                     ] = LinearModelChoice.improved,
    speed: Annotated[float | None, typer.Option(help="steady tow speed [m/s]")] = None,
    cable_length: Annotated[float | None, typer.Option(help="deployed length [m]")] = None,
    calibration: Annotated[Path | None, typer.Option(
        help="improved model: the speed-scheduled model of this calibration")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    mat_file: Annotated[Path | None, typer.Option("--out", help="also write a MATLAB .mat")
                        ] = None,
) -> None:
    """State-space model (A, B, C, D) at a steady tow; exact derivatives."""
    with _guard():
        from towcable.control.linearize import linearize as linear_model

        case = _case(case_file, speed)
        if mat_file is not None and mat_file.suffix != ".mat":
            raise CaseFileError(f"--out {mat_file}: must name a .mat file")
        lm = linear_model(case, model.value, cable_length=cable_length,
                          calibration=_calibration(calibration))
        if mat_file is not None:
            import io

            from scipy.io import savemat

            buffer = io.BytesIO()
            savemat(buffer, lm.mat_dict())
            write_file(mat_file, buffer.getvalue())
        if as_json:
            sys.stdout.write(json_text(lm.to_dict()))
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
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    png: Annotated[Path | None, typer.Option(help="mode-shape figure (PNG)")] = Path(
        "towcable-output/modes.png"),
    count: Annotated[int, typer.Option(min=1, max=10000, help="modes listed")] = 12,
) -> None:
    """The multi-link cable's modes at a steady tow, and the simple models' swing."""
    with _guard():
        from towcable.control.linearize import linearize as linear_model
        from towcable.control.modes import cable_modes, simple_swing

        case = _case(case_file, speed)
        found, lm = cable_modes(case)
        comparison: dict[str, Any] = {
            "multi": next(({"frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio,
                            "eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag]}
                           for m in found if m.kind == "swing"), None)}
        for name in ("single", "improved"):
            try:
                comparison[name] = simple_swing(linear_model(case, name))
            except ValueError as exc:  # e.g. no payload drag to match
                comparison[name] = {"error": str(exc)}
        data = {"model": "multi", "speed_m_s": lm.operating_point.speed,
                "modes": [m.to_dict() for m in found[:count]], "swing_comparison": comparison}
        if png is not None:
            from towcable import plotting

            shown = [m for m in found if m.kind != "axial"][:4]
            x0 = lm.operating_point.state[: 4 * case.cable.elements].reshape(-1, 4)
            behind = [0.0, *(-x0[:, 0])]
            below = [0.0, *(-x0[:, 1])]
            figure = plotting.mode_shapes(behind, below, [
                (f"{m.kind} {m.frequency_hz:.3g} Hz, zeta {m.damping_ratio:.2f}", m.shape)
                for m in shown], scale=0.1 * case.cable.length)
            write_outputs(png.parent, {png.name: lambda p: plotting.save(figure, p)})
        if as_json:
            sys.stdout.write(json_text(data))
            return
        table = Table(title=f"multi-link modes at {lm.operating_point.speed:g} m/s")
        for name in ("kind", "frequency [Hz]", "period [s]", "damping ratio"):
            table.add_column(escape(name), justify="right")
        for m in found[:count]:
            period = f"{m.period_s:.4g}" if m.period_s else "-"
            table.add_row(m.kind, f"{m.frequency_hz:.4g}", period, f"{m.damping_ratio:.3f}")
        out.print(table)


@app.command()
def control(
    case_file: CaseArg = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path(
        "towcable-output/control"),
    calibration: Annotated[Path | None, typer.Option(
        help="design the improved LQR on this calibration's scheduled model")] = None,
) -> None:
    """Tip-height LQR designed on the improved and unadjusted models, flown on each and on
    the multi-link model: closed_loop.csv, PNGs, summary.json."""
    with _guard():
        from towcable.control import files
        from towcable.control.lqr import run_study

        case = _case(case_file)
        cal = _calibration(calibration)
        with err.status("designing and flying the LQR..."):
            study = run_study(case, calibration=cal)
        failed = [f"{name} {kind}: {r.message}" for name, runs in study.runs.items()
                  for kind, r in runs.items() if not r.success]
        if failed:
            raise RunFailed("closed-loop run failed: " + "; ".join(failed)
                            + " (nothing was written)")
        files.write_control_study(study, out_dir)
        summary = study.summary()["designs"]
        table = Table(title=f"tip_below step {case.control.tip_below_step:g} m at "
                            f"{case.control.step_time:g} s: prediction against truth")
        for name in ("design", "flown on", "final error [m]", "overshoot [m]",
                     "settling [s]", "top tension [N]"):
            table.add_column(escape(name), justify="right")
        for name, block in summary.items():
            for kind in ("predicted", "truth"):
                m = block[kind]
                settle = "-" if m["settling_time_s"] is None else f"{m['settling_time_s']:.1f}"
                tension = (f"{m['min_top_tension_N']:.0f}..{m['max_top_tension_N']:.0f}"
                           if "max_top_tension_N" in m else "-")
                table.add_row(name, "itself" if kind == "predicted" else "multi-link",
                              f"{m['final_error_m']:.2f}", f"{m['max_overshoot_m']:.1f}",
                              settle, tension)
        out.print(table)
        out.print(f"wrote closed_loop.csv, summary.json and figures to {out_dir}")


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except SystemExit:
        raise
    except Exception as exc:  # pragma: no cover - typer itself failing
        err.print(f"error: {exc}", markup=False)
        raise SystemExit(3) from None


if __name__ == "__main__":  # pragma: no cover
    main()

