"""The orbit-holding study: the orbit-holding LQR flown on its design model (the
prediction) and on the 3-D cable (the truth), each beside the same model uncontrolled."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.control.orbit_hold import OrbitHoldDesign, OrbitHoldLQR, design_orbit_hold, summary
from towcable.registry import run

FloatArray = NDArray[np.float64]


def orbit_errors(result: Any, radius: float, depth: float) -> tuple[FloatArray, FloatArray]:
    """The payload's distance from the turn's centre (``R = V / omega``, heading frame)
    and its depth, minus the held ones, over a 3-D run [m]."""
    centre = result["speed"] / result["turn_rate"]
    rho = np.hypot(result.tip_behind, centre + result["tip_lateral"])
    return rho - radius, result.tip_below - depth


@dataclass(frozen=True)
class OrbitHoldStudy:
    """The orbit-holding LQR flown on its design model (the prediction) and on the 3-D
    cable (the truth), each beside the same model uncontrolled, in the case's air."""

    case: Case
    design: OrbitHoldDesign
    runs: dict[str, dict[str, Any]]  # "predicted" / "truth" -> "open_loop" / "lqr" -> Result
    #: what both were flown through (the same for open and closed loop)
    flown: str = ""
    #: the case's maneuver had schedules, which the study does not fly (the LQR commands
    #: those inputs): open and closed loop fly the steady orbit in the case's air
    maneuver_not_flown: bool = False

    def summary(self) -> dict[str, Any]:
        """What was flown, the design and each run's largest and final radius and depth
        errors."""
        out: dict[str, Any] = {"flown": self.flown,
                               "maneuver_not_flown": self.maneuver_not_flown,
                               "design": summary(self.design), "runs": {}}
        for kind, pair in self.runs.items():
            block: dict[str, Any] = {"model": self.design.model if kind == "predicted"
                                     else "multi"}
            for name, result in pair.items():
                radius, depth = orbit_errors(result, self.design.payload_radius,
                                             self.design.payload_depth)
                block[name] = {"success": result.success, "message": result.message,
                               "max_radius_error_m": float(np.max(np.abs(radius))),
                               "max_depth_error_m": float(np.max(np.abs(depth))),
                               "final_radius_error_m": float(abs(radius[-1])),
                               "final_depth_error_m": float(abs(depth[-1]))}
                if "top_tension" in result.outputs:
                    block[name]["max_top_tension_N"] = float(np.max(result["top_tension"]))
                    block[name]["min_top_tension_N"] = float(np.min(result["top_tension"]))
            out["runs"][kind] = block
        return out


def air_flown(case: Case) -> str:
    """The disturbance a study flies, in words: the case's wind and turbulence."""
    env = case.environment
    parts = []
    if env.wind != (0.0, 0.0, 0.0):
        parts.append("the case's wind")
    if env.turbulence is not None:
        t = env.turbulence
        kind = t.intensity if t.intensity is not None else "set-sigma"
        parts.append(f"{kind} {t.model.replace('_', ' ')} turbulence (seed {t.seed})")
    return " and ".join(parts) if parts else "still air"


def run_orbit_hold_study(case: Case, model: str = "improved", calibration: Any = None
                         ) -> OrbitHoldStudy:
    """Design on ``model`` (on a turn ``calibration``'s model, ``calibrated``) at the
    case's orbit, and fly the steady orbit for ``maneuver.duration`` in the case's wind
    and turbulence on that model and on the cable, with and without the LQR.  Open and
    closed loop fly the same disturbance: the maneuver's speed and reel schedules, which
    the LQR's commands would replace, are flown by neither (the summary says so)."""
    if not case.tow.circling:
        raise InputError("the orbit-holding study needs a circle case (tow.path = "
                         "\"circle\", tow.turn_radius)")
    inputs = case.profile()
    scheduled = bool(np.any(inputs.aircraft_acceleration.c != 0.0)
                     or np.any(inputs.reel_acceleration.c != 0.0))
    if scheduled:
        case = case.updated({"maneuver": {"aircraft_acceleration": [],
                                          "reel_acceleration": []}})
    c = case.control
    design_ = design_orbit_hold(case, model, c.sample_time, c.limits, calibration)
    runs: dict[str, dict[str, Any]] = {}
    for kind, flown, used in (("predicted", model, calibration), ("truth", "multi", None)):
        runs[kind] = {
            "open_loop": run(case, flown, calibration=used),
            "lqr": run(case, flown, calibration=used,
                           controller=OrbitHoldLQR(design_, c.limits)),
        }
    flown = f"the steady orbit for {case.maneuver.duration:g} s in {air_flown(case)}"
    return OrbitHoldStudy(case, design_, runs, flown, scheduled)
