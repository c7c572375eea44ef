"""towcable: aerial towed-cable models, matching and calibration.

The public API, re-exported::

    import towcable as tc
    case = tc.builtin_case().updated({"tow": {"speed": 50.0}})
    eq = tc.equilibrium(case, "multi")           # exact static shape
    run = tc.run(case, "improved")               # Result: t, tip_behind, tip_below, ...
    study = tc.run_case_study(tc.builtin_case()) # the paper's case study

See the README for the command line and docs/ for validation and calibration.
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

#: Public name -> the module that defines it.  Loaded on first use (PEP 562), so that
#: ``import towcable.cli`` pays only for what a command needs.
_EXPORTS = {
    "MODEL_NAMES": "api", "equilibrium": "api", "make_system": "api", "run": "api",
    "Calibration": "matching.calibration", "calibrate": "matching.calibration",
    "load_calibration": "matching.calibration",
    "Case": "case.case", "builtin_case": "case.case",
    "CaseFileError": "case.config", "case_to_toml": "case.config", "load_case": "case.config",
    "parse_case": "case.config",
    "Equilibrium": "statics.equilibria",
    "Maneuver": "case.maneuver", "Segments": "case.maneuver", "Table": "case.maneuver",
    "match_equilibrium": "matching.plane",
    "Cable": "case.params", "Environment": "case.params", "Matching": "case.params",
    "MultiLinkOptions": "case.params", "Payload": "case.params", "SystemParameters": "case.params",
    "Tow": "case.params", "table1": "case.params",
    "run_case_study": "studies.case_study",
    "Result": "simulation.result", "Status": "simulation.result",
    "EquilibriumSchedule": "matching.schedule", "scheduled_system": "matching.schedule",
    "tabulate": "matching.schedule",
    "SimulationOptions": "simulation.simulate", "simulate": "simulation.simulate",
}


def __getattr__(name: str) -> Any:
    if name == "__version__":  # read from the installed metadata once, when asked
        try:
            found = version("towcable")
        except PackageNotFoundError:  # a source tree that was never installed
            found = "0+unknown"
        globals()["__version__"] = found
        return found
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'towcable' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"towcable.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


if TYPE_CHECKING:
    __version__: str
    from towcable.api import MODEL_NAMES, equilibrium, make_system, run
    from towcable.case.case import Case, builtin_case
    from towcable.case.config import CaseFileError, case_to_toml, load_case, parse_case
    from towcable.case.maneuver import Maneuver, Segments, Table
    from towcable.case.params import (
        Cable,
        Environment,
        Matching,
        MultiLinkOptions,
        Payload,
        SystemParameters,
        Tow,
        table1,
    )
    from towcable.matching.calibration import Calibration, calibrate, load_calibration
    from towcable.matching.plane import match_equilibrium
    from towcable.matching.schedule import EquilibriumSchedule, scheduled_system, tabulate
    from towcable.simulation.result import Result, Status
    from towcable.simulation.simulate import SimulationOptions, simulate
    from towcable.statics.equilibria import Equilibrium
    from towcable.studies.case_study import run_case_study


__all__ = [
    "MODEL_NAMES", "Cable", "Calibration", "Case", "CaseFileError", "Environment",
    "Equilibrium", "EquilibriumSchedule", "Maneuver", "Matching", "MultiLinkOptions",
    "Payload", "Result", "Segments", "SimulationOptions", "Status", "SystemParameters",
    "Table", "Tow", "__version__", "builtin_case", "calibrate", "case_to_toml",
    "equilibrium", "load_calibration", "load_case", "make_system", "match_equilibrium",
    "parse_case", "run", "run_case_study", "scheduled_system", "simulate", "table1",
    "tabulate",
]
