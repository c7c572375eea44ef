"""The user-facing layer: build a model of a case, find its equilibrium, run it.

The CLI calls only this module (and the result/plotting helpers); this module calls the
systems, statics, matching and simulation modules; those call the pure kernels.
"""

from __future__ import annotations

from typing import Literal, get_args

from towcable.case import Case
from towcable.equilibrium import Equilibrium, multi_link_equilibrium, single_link_equilibrium
from towcable.result import Result
from towcable.simulate import ProgressCallback, SimulationOptions, simulate
from towcable.systems import System
from towcable.systems.multi import MultiLinkSystem
from towcable.systems.single import SingleLinkSystem

ModelName = Literal["single", "multi"]
MODEL_NAMES: tuple[str, ...] = get_args(ModelName)


def make_system(case: Case, model: ModelName = "single") -> System:
    """The ODE system of ``model`` for ``case``."""
    if model == "single":
        return SingleLinkSystem(case)
    if model == "multi":
        return MultiLinkSystem.from_case(case)
    raise ValueError(f"model = {model!r}: must be one of {', '.join(MODEL_NAMES)}")


def equilibrium(case: Case, model: ModelName = "single", speed: float | None = None) -> Equilibrium:
    """Steady tow of ``model`` at ``speed`` (default: the case's tow speed)."""
    if model == "single":
        return single_link_equilibrium(case, speed)
    if model == "multi":
        return multi_link_equilibrium(case, speed)
    raise ValueError(f"model = {model!r}: must be one of {', '.join(MODEL_NAMES)}")


def run(case: Case, model: ModelName = "single", options: SimulationOptions | None = None,
        progress: ProgressCallback | None = None) -> Result:
    """Simulate ``model`` through the case's maneuver from its equilibrium."""
    return simulate(make_system(case, model), options=options, progress=progress)
