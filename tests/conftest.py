"""Shared fixtures: small helpers to build cases from nested changes."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

# Two xdist workers share the machine's cores: a BLAS that threads inside each of them
# oversubscribes the cores and spins (measured: a 3.5 s test took 33 s).  The workers
# inherit this from the process that loads this file first, before they import numpy.
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import pytest  # noqa: E402 (after the environment above: numpy reads it on import)

from towcable.case.case import Case, builtin_case  # noqa: E402


def case_with(**sections: dict[str, Any]) -> Case:
    """Table 1 with some sections changed, e.g. ``case_with(tow={"speed": 60.0})``."""
    return builtin_case().updated(sections)


@pytest.fixture
def table1() -> Case:
    return builtin_case()


# Property-based tests: a small example count by default (CI), more with
# TOWCABLE_HYPOTHESIS=thorough.
import os  # noqa: E402

from hypothesis import HealthCheck, settings  # noqa: E402

# database=None: no replay of examples saved by an earlier run, so that a developer's
# tree draws exactly what CI's fresh clone draws
settings.register_profile("ci", max_examples=20, deadline=None, derandomize=True,
                          database=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", max_examples=400, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("TOWCABLE_HYPOTHESIS", "ci"))

def _shared(tmp_path_factory: pytest.TempPathFactory, name: str,
            make: Callable[[], Any]) -> Any:
    """A calibration made once per test session and read back from its file by every
    xdist worker (each would otherwise make its own); the maker reads its own file back
    too, so that every worker holds the same object."""
    from towcable.matching.calibrations import read_calibration

    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the session's folder, shared by the workers
    path = root / f"{name}.json"
    try:
        os.close(os.open(root / f"{name}.lock", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:  # another worker makes it: wait for its file
        deadline = time.monotonic() + 600.0
        while not path.exists():
            if (root / f"{name}.failed").exists():
                raise RuntimeError(f"{name}: the worker that made it failed") from None
            if time.monotonic() > deadline:
                raise TimeoutError(f"no {path} after 600 s") from None
            time.sleep(0.2)
    else:
        written = root / f"{name}.json.part"
        try:
            written.write_text(make().to_json())
        except BaseException:
            (root / f"{name}.failed").touch()
            raise
        written.replace(path)  # whole or not at all: the others wait for this name
    return read_calibration(path)


@pytest.fixture(scope="session")
def full_calibration(tmp_path_factory):
    """``towcable calibrate`` of Table 1 with its defaults (about 12 s): the calibration
    the docs quote (docs/calibration.md, control.md, planning.md)."""
    from towcable.analysis.gust_calibration import calibrate

    return _shared(tmp_path_factory, "full_calibration", lambda: calibrate(builtin_case()))


@pytest.fixture(scope="session")
def gust_table_calibration(tmp_path_factory):
    """``towcable calibrate`` of Table 1 with n = 10 (about 10 s): the cable of the gust
    table (docs/turbulence.md, docs/calibration.md's "True to gusts")."""
    from towcable.analysis.gust_calibration import calibrate

    return _shared(tmp_path_factory, "gust_table_calibration",
                   lambda: calibrate(builtin_case().updated({"cable": {"elements": 10}})))


@pytest.fixture(scope="session")
def turn_calibration(tmp_path_factory):
    """The turn calibration of Table 1 on 1000, 2000, 4000 m, held out 3000 m (about
    7 s): the one docs/calibration.md, orbits.md and planning.md quote."""
    from towcable.analysis.gust_calibration import calibrate_turns

    return _shared(tmp_path_factory, "turn_calibration",
                   lambda: calibrate_turns(builtin_case(), (1000.0, 2000.0, 4000.0),
                                           (3000.0,)))


def assert_within_three_errors(study, spectral, seeds):
    """Each model's Monte Carlo RMS within 3 standard errors of the spectral answer for
    a record of the study's length about its mean."""
    for model, answer in spectral.items():
        stats = study.statistics[model]
        checks = [("tip_below", stats["tip_below_rms_m"]),
                  ("tip_behind", stats["tip_behind_rms_m"])]
        if model == "multi":
            checks.append(("top_tension", stats["top_tension_rms_N"]))
        for output, measured in checks:
            error = answer.record_rms_error(output, seeds)
            assert abs(measured - answer.record_rms[output]) < 3.0 * error, (
                model, output, measured, answer.record_rms[output], error)


#: The certificate's figures in docs/control.md's table, in its column order, and the
#: tolerance each is printed to.
CERTIFICATE_KEYS = ("stability_margin", "nu_gap", "largest_pole_modulus_on_cable",
                    "gain_margin", "phase_margin_deg", "delay_margin_s")
CERTIFICATE_DIGITS = (6e-4, 6e-4, 6e-5, 6e-4, 0.06, 6e-3)


def assert_certificate(cert: dict[str, Any], figures: tuple[float, ...]) -> None:
    """A certificate's figures against a row of docs/control.md's certificate table."""
    for key, printed, tol in zip(CERTIFICATE_KEYS, figures, CERTIFICATE_DIGITS, strict=True):
        assert cert[key] == pytest.approx(printed, abs=tol), key
