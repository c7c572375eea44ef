"""Calibrating the 3-D simple model over turn radius, validated on held-out turns.

The turn-matched pendulum (:func:`~towcable.spatial.matching.orbit_match`) is exact on
the one orbit it was matched to.  The calibrated turn model instead schedules ``p1`` and
the turn-drag fraction ``s`` over ``mu = L omega / V`` (``L / R`` on a circle): each an
even polynomial ``c0 + c1 mu^2 + c2 mu^4``, least squares through the orbit matches at
the training radii (``p1`` also through the straight tow's match at ``mu = 0``; ``s``
only through the turns, since it has no meaning on a straight tow), so the model follows
the matching through a turn's entry, hold and exit.  ``p2`` is the straight tow's (it is
not scheduled: the kernel's link length would need its rate), and eq. 21's gain is the
straight tow's times a factor fitted (bounded scalar minimisation) to the tip's squared
error against the 3-D cable over the training turns (into a turn of each training radius
and out, :func:`towcable.spatial.study.turn_case`).

Validation: the same turn on held-out radii, the calibrated model's largest tip error
against the turn-matched model's (matched to each held-out orbit itself).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case import Case
from towcable.result import Result
from towcable.simulation import SimulationOptions, simulate
from towcable.spatial.matching import orbit_match, straight_match
from towcable.spatial.multi import SpatialMultiLinkSystem
from towcable.spatial.pendulum import PendulumParameters, SphericalPendulumSystem
from towcable.spatial.study import turn_case

FloatArray = NDArray[np.float64]
TRAINING_RADII = (1000.0, 2000.0, 4000.0, 8000.0)
VALIDATION_RADII = (1500.0, 3000.0)
FORMAT = "towcable-turn-calibration"
KEYS = ("tip_behind", "tip_lateral", "tip_below")


@dataclass(frozen=True)
class TurnCalibration:
    """The scheduled turn model's parameters and its training and validation figures."""

    parameters: PendulumParameters
    gain_factor: float
    training_radii: tuple[float, ...]
    validation: tuple[dict[str, float], ...]  # per held-out radius: both models' errors
    training: tuple[dict[str, float], ...]

    def to_json(self) -> str:
        return json.dumps({"format": FORMAT, "version": 1,
                           "parameters": asdict(self.parameters),
                           "gain_factor": self.gain_factor,
                           "training_radii_m": list(self.training_radii),
                           "training": list(self.training),
                           "validation": list(self.validation)}, indent=1) + "\n"


def _pendulum(case: Case, parameters: PendulumParameters) -> Result:
    return simulate(SphericalPendulumSystem(case, parameters, name="calibrated"),
                    options=SimulationOptions(method="DOP853"))


def _largest_error(run: Result, truth: Result) -> float:
    return float(max(np.max(np.abs(run[k] - truth[k])) for k in KEYS))


def calibrate_turns(case: Case, training: Sequence[float] = TRAINING_RADII,
                    validation: Sequence[float] = VALIDATION_RADII) -> TurnCalibration:
    """Fit the scheduled turn model on ``training`` radii [m] and validate it on
    ``validation`` radii (see the module docstring)."""
    from scipy.optimize import minimize_scalar

    if len(training) < 3:
        raise ValueError(f"{len(training)} training radii: a schedule of three "
                         "coefficients needs at least three")
    overlap = set(training) & set(validation)
    if overlap:
        raise ValueError(f"turn radius {min(overlap):g} m is both a training and a held-out "
                         "radius")
    plain = case.updated({"tow": {"path": "straight", "turn_radius": None,
                                  "payload_radius": None},
                          "maneuver": {"aircraft_acceleration": [], "reel_acceleration": [],
                                       "turn_rate": []}})
    length = plain.cable.length
    straight = straight_match(plain)
    matches = {r: orbit_match(plain.updated({"tow": {"path": "circle", "turn_radius": r}}))
               .parameters for r in training}
    mu = np.array([length / r for r in training])
    basis = np.stack([np.ones_like(mu), mu**2, mu**4], axis=1)
    p1_fit = np.linalg.lstsq(np.vstack([[1.0, 0.0, 0.0], basis]),
                             np.array([straight.p1] + [matches[r].p1 for r in training]),
                             rcond=None)[0]
    s_fit = np.linalg.lstsq(basis, np.array([matches[r].turn_drag_fraction
                                             for r in training]), rcond=None)[0]
    schedule = (tuple(float(c) for c in p1_fit), tuple(float(c) for c in s_fit))

    def parameters(factor: float) -> PendulumParameters:
        return PendulumParameters(p1=float(p1_fit[0]), p1_gain=factor * straight.p1_gain,
                                  p2=straight.p2, turn_drag_fraction=float(s_fit[0]),
                                  schedule=schedule)

    flights = {r: turn_case(plain, r) for r in (*training, *validation)}
    truth = {r: simulate(SpatialMultiLinkSystem.from_case(c)) for r, c in flights.items()}

    def cost(factor: float) -> float:
        total = 0.0
        for r in training:
            run = _pendulum(flights[r], parameters(factor))
            total += float(sum(np.mean((run[k] - truth[r][k]) ** 2) for k in KEYS))
        return total

    best = minimize_scalar(cost, bounds=(0.0, 3.0), method="bounded",
                           options={"xatol": 1e-3})
    fitted = parameters(float(best.x))

    def row(r: float) -> dict[str, float]:
        matched = orbit_match(plain.updated({"tow": {"path": "circle", "turn_radius": r}}))
        return {"turn_radius_m": r,
                "turn_matched_max_tip_error_m": _largest_error(
                    _pendulum(flights[r], matched.parameters), truth[r]),
                "calibrated_max_tip_error_m": _largest_error(
                    _pendulum(flights[r], fitted), truth[r])}

    return TurnCalibration(fitted, float(best.x), tuple(training),
                           tuple(row(r) for r in validation), tuple(row(r) for r in training))


def load_turn_calibration(path: str | Path) -> TurnCalibration:
    """Read a file written by :meth:`TurnCalibration.to_json`."""
    from towcable.errors import CalibrationError

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        if data.get("format") != FORMAT:
            raise CalibrationError(f"{path}: not a {FORMAT} file")
        p = data["parameters"]
        p["schedule"] = tuple(tuple(c) for c in p["schedule"])
        return TurnCalibration(PendulumParameters(**p), float(data["gain_factor"]),
                               tuple(data["training_radii_m"]),
                               tuple(data["validation"]), tuple(data["training"]))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise CalibrationError(f"{path}: not a readable turn calibration ({exc})") from None


def summary(calibration: TurnCalibration) -> dict[str, Any]:
    return {"gain_factor": calibration.gain_factor,
            "schedule_p1": list(calibration.parameters.schedule[0]),
            "schedule_turn_drag_fraction": list(calibration.parameters.schedule[1]),
            "training": list(calibration.training),
            "validation": list(calibration.validation)}
