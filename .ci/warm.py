"""Compile the numba kernels into their cache before the tests (CI): one half per
process, so that the two halves compile side by side, beside mypy and the site build,
and the test workers load the kernels instead of each compiling them again.

    python3 .ci/warm.py plane|turning
"""

from __future__ import annotations

import sys

import towcable as tc
from towcable.case.turbulence import case_field
from towcable.registry import run


def main(part: str) -> None:
    case = tc.builtin_case()
    if part == "plane":
        from towcable.analysis.batch import run_batch
        from towcable.simulation.simulate import SimulationOptions

        for model in ("single", "improved", "multi"):
            run(case, model)
        # the cable's implicit integrators and the batched link (about 30 s cold)
        short = case.updated({"maneuver": {"duration": 5.0, "aircraft_acceleration": []}})
        for method in ("ESDIRK43", "TRBDF2"):
            run(short, "multi", options=SimulationOptions(method=method, output_interval=1.0))
        for model in ("single", "improved"):
            run_batch(short, model, parameters={"payload.mass": [150.0, 250.0]})
        # the right-hand sides scipy's integrators call
        for model in ("single", "multi"):
            run(short, model, options=SimulationOptions(method="Radau"))
        return
    circle = case.updated({"tow": {"path": "circle", "turn_radius": 2000.0}})
    for model in ("single", "multi"):
        run(circle, model)
    gusty = case.updated({"environment": {"turbulence": {"model": "dryden",
                                                         "intensity": "light"}},
                          "tow": {"altitude": 3000.0},
                          "maneuver": {"duration": 5.0, "aircraft_acceleration": []}})
    for model in ("single", "multi"):
        run(gusty, model)
    field = case_field(gusty, gusty.profile())
    assert field is not None
    field.sample(0.0, 0.0, 3000.0)  # the field sampled from Python


if __name__ == "__main__":
    main(sys.argv[1])
