"""Shared glue of the command line: the app, the consoles, one-line errors, case
loading.

Importing the command modules costs only typer and rich: each command imports the
numerical layers (numpy, numba, pydantic, matplotlib) in its body, so ``--help`` and a
bad option answer at once and a run pays only for what it uses.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable, Iterator
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer
from rich.console import Console

from towcable.case.errors import (
    CaseFileError,
    RunError,
    TowcableError,
    describe_error,
)
from towcable.case.names import MODEL_NAMES

if TYPE_CHECKING:
    from towcable.case.case import Case

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help text is plain: "[m/s]" and "[plan]" must show as written
)
out = Console()
err = Console(stderr=True)


def _print_version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        out.print(f"towcable {version('towcable')}", highlight=False)
        raise typer.Exit()


@app.callback()
def options(version: Annotated[bool, typer.Option(
        "--version", callback=_print_version, is_eager=True,
        help="print the installed version and exit")] = False) -> None:
    """Aerial towed-cable models: single-link, multi-link, matching and the paper's case."""


#: ``--model``: every model name (:mod:`towcable.case.names`, defined there once).
ModelChoice = StrEnum("ModelChoice", [(name, name) for name in MODEL_NAMES])  # type: ignore[misc]


class ControllerChoice(StrEnum):
    """``--controller``: none, the case's LQR, its MPC or its robust design."""
    none = "none"
    lqr = "lqr"
    mpc = "mpc"
    robust = "robust"


class RunFailed(RunError):
    """A run that did not succeed (integrator, slack cable, non-finite state)."""


def require_all(what: str, runs: Iterable[tuple[str, Any]]) -> None:
    """Raise :class:`RunFailed` naming every ``(label, result)`` that failed."""
    failed = [f"{label}: {r.message}" for label, r in runs if not r.success]
    if failed:
        raise RunFailed(f"{what} failed: " + "; ".join(failed) + " (nothing was written)")


def _fail(message: str, code: int) -> NoReturn:
    err.print(f"error: {message}", highlight=False, markup=False, soft_wrap=True)
    raise typer.Exit(code)


def _one_line(exc: Exception) -> tuple[str, int]:
    """The message and exit code of a failure: 1 a run that failed (a
    :class:`~towcable.case.errors.RunError`), 2 bad input (every other
    :class:`~towcable.case.errors.TowcableError`, a model with no operating point included),
    3 a bug (still one line, never a traceback)."""
    from pydantic import ValidationError  # on the error path only (it subclasses ValueError)

    if isinstance(exc, RunError):
        return _first_line(exc), 1
    if isinstance(exc, ValidationError):
        return describe_error(exc), 2
    if isinstance(exc, TowcableError | ValueError | OSError):
        return _first_line(exc), 2
    return f"internal error ({type(exc).__name__}: {exc}); please report it", 3


def _first_line(exc: Exception) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


@contextlib.contextmanager
def guard() -> Iterator[None]:
    """Turn every expected failure into one line and an exit code."""
    try:
        yield
    except typer.Exit:
        raise
    except KeyboardInterrupt:
        _fail("interrupted; nothing was written", 130)
    except Exception as exc:
        _fail(*_one_line(exc))


#: What a command that does not use ``[aircraft]`` says of it (one line, on stderr).
AIRCRAFT_NOT_FLOWN = ("note: [aircraft] is used by equilibrium (its trim), linearize "
                      "--aircraft, simulate (the plant), plan (with [plan.bounds] "
                      "thrust), control (with \"thrust\" in its inputs) and export fmu; "
                      "this command flies the aircraft's motion as given, as without the "
                      "section")


def load_case_arg(path: Path | None, speed: float | None = None,
                  duration: float | None = None, uses_aircraft: bool = False) -> Case:
    """The built-in or file case, with command-line overrides validated like the file; a
    command that does not use its ``[aircraft]`` (``uses_aircraft`` False) says so."""
    from pydantic import ValidationError

    from towcable.case.case import builtin_case
    from towcable.case.config import load_case

    case = builtin_case() if path is None else load_case(path)
    overrides = (("--speed", "tow", "speed", speed),
                 ("--duration", "maneuver", "duration", duration))
    for option, section, key, value in overrides:
        if value is not None:
            try:
                case = case.updated({section: {key: value}})
            except ValidationError as exc:
                raise CaseFileError(f"{option}: {describe_error(exc)}") from None
    if case.aircraft is not None and not uses_aircraft:
        err.print(AIRCRAFT_NOT_FLOWN, markup=False, highlight=False)
    return case


CaseArg = Annotated[
    Path | None, typer.Argument(help="TOML case file (default: the paper's Table 1 case)")
]
ModelOpt = Annotated[ModelChoice, typer.Option("--model", "-m", help="which model")]
#: An envelope's grid (``fidelity`` and ``control`` ``--envelope``): speeds and lengths.
EnvelopeSpeeds = Annotated[str | None, typer.Option(
    "--speeds", help="envelope speeds [m/s], e.g. 36,45,54 (default: 0.8-1.4 x the "
    "case's)")]
EnvelopeLengths = Annotated[str | None, typer.Option(
    "--lengths", help="envelope cable lengths [m] (default: 0.5-2 x the case's)")]



def load_calibration_option(path: Path | None, turns_allowed: bool = True) -> Any:
    """The ``--calibration`` file: a plane or (if ``turns_allowed``) a turn calibration."""
    if path is None:
        return None
    from towcable.matching.calibrations import is_turn_calibration, read_calibration

    calibration = read_calibration(path)
    if is_turn_calibration(calibration) and not turns_allowed:
        raise CaseFileError(f"--calibration {path}: a turn calibration; this command's "
                            "plane model takes a plane calibration (towcable calibrate on "
                            "a straight case)")
    return calibration


def model_and_calibration(model: str, path: Path | None, turns_allowed: bool = True
                          ) -> tuple[str, Any]:
    """``--model`` and ``--calibration`` as the registry takes them: ``calibrated`` needs
    the file, and a file flies only ``calibrated`` (``--model improved --calibration F``
    says so in one line)."""
    if model == "calibrated":
        if path is None:
            raise CaseFileError("--model calibrated needs --calibration FILE (towcable "
                                "calibrate writes one)")
        return model, load_calibration_option(path, turns_allowed)
    if path is not None:
        if model == "improved":
            raise CaseFileError(f"--model improved --calibration {path}: the calibrated "
                                f"model is --model calibrated --calibration {path}")
        raise CaseFileError(f"--calibration flies --model calibrated, not --model {model}")
    return model, None
