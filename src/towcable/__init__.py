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
from typing import TYPE_CHECKING, Any

#: Public name -> the module that defines it.  Loaded on first use (PEP 562), so that
#: ``import towcable.cli`` pays only for what a command needs.
_EXPORTS = {
    "MODEL_NAMES": "api", "equilibrium": "api", "make_system": "api", "run": "api",
    "Calibration": "calibration", "calibrate": "calibration",
    "load_calibration": "calibration",
    "Case": "case", "builtin_case": "case",
    "CaseFileError": "config", "case_to_toml": "config", "load_case": "config",
    "parse_case": "config",
    "Equilibrium": "equilibria",
    "Maneuver": "maneuver", "Segments": "maneuver", "Table": "maneuver",
    "match_equilibrium": "matching",
    "Cable": "params", "Environment": "params", "Matching": "params",
    "MultiLinkOptions": "params", "Payload": "params", "SystemParameters": "params",
    "Tow": "params", "table1": "params",
    "run_case_study": "reproduce",
    "Result": "result", "Status": "result",
    "EquilibriumSchedule": "schedule", "scheduled_system": "schedule",
    "tabulate": "schedule",
    "SimulationOptions": "simulation", "simulate": "simulation",
}


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'towcable' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"towcable.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


if TYPE_CHECKING:
    from towcable.api import MODEL_NAMES, equilibrium, make_system, run
    from towcable.calibration import Calibration, calibrate, load_calibration
    from towcable.case import Case, builtin_case
    from towcable.config import CaseFileError, case_to_toml, load_case, parse_case
    from towcable.equilibria import Equilibrium
    from towcable.maneuver import Maneuver, Segments, Table
    from towcable.matching import match_equilibrium
    from towcable.params import (
        Cable,
        Environment,
        Matching,
        MultiLinkOptions,
        Payload,
        SystemParameters,
        Tow,
        table1,
    )
    from towcable.reproduce import run_case_study
    from towcable.result import Result, Status
    from towcable.schedule import EquilibriumSchedule, scheduled_system, tabulate
    from towcable.simulation import SimulationOptions, simulate

__version__ = "0.1.0"

__all__ = [
    "MODEL_NAMES", "Cable", "Calibration", "Case", "CaseFileError", "Environment",
    "Equilibrium", "EquilibriumSchedule", "Maneuver", "Matching", "MultiLinkOptions",
    "Payload", "Result", "Segments", "SimulationOptions", "Status", "SystemParameters",
    "Table", "Tow", "__version__", "builtin_case", "calibrate", "case_to_toml",
    "equilibrium", "load_calibration", "load_case", "make_system", "match_equilibrium",
    "parse_case", "run", "run_case_study", "scheduled_system", "simulate", "table1",
    "tabulate",
]
