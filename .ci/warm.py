"""Compile the numba kernels into their cache before the tests (CI): one half per
process, so that the two halves compile side by side, beside mypy and the site build,
and the test workers load the kernels instead of each compiling them again.

    python3 .ci/warm.py plane|turning
"""

from __future__ import annotations

import sys

import towcable as tc
from towcable.registry import run


def main(part: str) -> None:
    case = tc.builtin_case()
    if part == "plane":
        for model in ("single", "improved", "multi"):
            run(case, model)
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


if __name__ == "__main__":
    main(sys.argv[1])
