"""Benchmark: the tow aircraft flown as a plant against the kinematic aircraft.

Table 1 with the default ``[aircraft]`` on the speed hold through a +10 m/s step
(120 s): the plant (the model's equations with the aircraft in the loop, scipy's LSODA,
:mod:`towcable.control.aircraft_tow`) against the same maneuver flown kinematically by
the compiled kernels (the baseline, in the same process), for ``single`` and ``multi``
(the first run apart: a simple model fits its matched pull, once per case); and the trim
(``equilibrium``'s thrust) for each model.  Then the same on the 2000 m circle: the
turn's plant (:mod:`towcable.control.aircraft_turn`: the bank a state, the turn's rate of
change solved into the cable's frame) against the kinematic 3-D run.

    python benchmarks/aircraft.py
"""

from __future__ import annotations

import time
from typing import Any

from _common import median_time, write_json

from towcable.case.case import Case


def main() -> None:
    from towcable.registry import aircraft_trim, run

    maneuver = {"duration": 120.0, "aircraft_acceleration": [[10.0, 30.0, 0.5]]}
    case = Case().updated({"aircraft": {}, "maneuver": maneuver})
    kinematic = Case().updated({"maneuver": maneuver})
    out: dict[str, Any] = {}
    for model in ("single", "multi"):
        run(kinematic, model)  # compile
        base, _ = median_time(lambda m=model: run(kinematic, m), repeats=3)
        started = time.perf_counter()
        plant = run(case, model, aircraft=True)  # a simple model fits its matched pull
        first = time.perf_counter() - started
        assert plant.success, plant.message
        flown, _ = median_time(lambda m=model: run(case, m, aircraft=True), repeats=3)
        trim_s, _ = median_time(lambda m=model: aircraft_trim(case, m), repeats=5)
        print(f"{model}: the plant {flown:.2f} s for 120 s (the first run {first:.2f} s), "
              f"the kinematic run {1e3 * base:.2f} ms ({flown / base:.0f}x); the trim "
              f"{1e3 * trim_s:.3f} ms")
        out[model] = {"plant_s": flown, "first_plant_s": first, "kinematic_s": base,
                      "ratio": flown / base, "trim_s": trim_s}
    circle = {"tow": {"path": "circle", "turn_radius": 2000.0}, "maneuver": maneuver}
    turning, still = Case().updated({**circle, "aircraft": {}}), Case().updated(circle)
    for model in ("single", "multi"):
        run(still, model)  # compile
        base, _ = median_time(lambda m=model: run(still, m), repeats=3)
        plant = run(turning, model, aircraft=True)
        assert plant.success, plant.message
        flown, _ = median_time(lambda m=model: run(turning, m, aircraft=True), repeats=3)
        print(f"{model} on the circle: the plant {flown:.2f} s for 120 s, the kinematic "
              f"3-D run {1e3 * base:.1f} ms ({flown / base:.0f}x)")
        out[f"{model}_circle"] = {"plant_s": flown, "kinematic_s": base,
                                  "ratio": flown / base}
    write_json("aircraft", out)


if __name__ == "__main__":
    main()
