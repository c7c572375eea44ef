"""Calibrating the 3-D simple model over speed, length and turn radius, validated on
held-out turns.

The turn-matched pendulum (:func:`~towcable.matching.orbit.orbit_match`) is exact on
the one orbit it was matched to.  The calibrated turn model instead carries a schedule
(:class:`~towcable.systems.pendulum_3d.TurnSchedule`) and one dynamic parameter:

* **The schedule.**  ``p1``, eq. 21's gain ``l_E / (K1 + K2 / l_E)``, ``p2`` and the
  turn-drag fraction ``s`` are tensor polynomials in ``x = V / V_ref - 1``,
  ``y = L / L_ref - 1`` and ``mu^2``, ``mu = L omega / V`` (``L / R`` on a circle), of
  degree up to 2 in ``x`` and ``y`` (fewer with fewer grid values) and 2 in ``mu^2``.
  Each is least squares through the matches on a grid of speeds x lengths x training
  radii: the orbit matches and, for ``p1``, the gain and ``p2``, the straight tow's match
  at ``mu = 0`` (``s`` has no meaning on a straight tow).  The link ``l = (1 + p2) L``
  then follows the turn with its exact rate
  (:func:`~towcable.kernels.spherical_pendulum.link`).
* **The dynamics.**  A factor on the scheduled gain and the swing-drag fraction ``s_v``
  (the share of the tip's swing velocity that the lumped drag sees) are fitted together
  (bounded Nelder-Mead) to the tip's mean squared error against the 3-D cable into and
  out of a turn of each training radius (:func:`towcable.matching.turn_study.turn_case`) at the
  case's speed and length, and, given a target
  (:class:`~towcable.analysis.gust_calibration.CableOrbitSwing`, as ``towcable calibrate``
  gives), to the cable's slowest orbit modes: the squared log ratio of the decay rates on
  each training circle, weighted :data:`SWING_WEIGHT`.  ``s_v`` leaves every steady state
  alone.

Validation, as the plane calibration's: turns not used in the fit (held-out radii at the
case's speed and length, and one at a speed and length off the grid), the calibrated
model's largest tip error against the turn-matched model's (matched to each held-out
orbit itself), and the steady orbit's tip against the cable's (where the turn-matched
model is exact by construction).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.matching.calibrations import TURN_FORMAT
from towcable.matching.orbit import OrbitMatch, orbit_match, straight_match
from towcable.matching.turn_study import turn_case
from towcable.simulation.result import Result
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi_3d import SpatialMultiLinkSystem
from towcable.systems.pendulum_3d import (
    PendulumParameters,
    SphericalPendulumSystem,
    TurnSchedule,
    pendulum_orbit,
)

FloatArray = NDArray[np.float64]
TRAINING_RADII = (1000.0, 2000.0, 4000.0, 8000.0)
VALIDATION_RADII = (1500.0, 3000.0)
#: The schedule's grid around the case's speed and length (factors).
SPEED_FACTORS = (0.8, 1.0, 1.25)
LENGTH_FACTORS = (0.75, 1.0, 1.25)
#: The held-out turn off the grid: speed and length factors, at the last held-out radius.
OFF_GRID = (1.1, 0.875)
FORMAT = TURN_FORMAT
VERSION = 2
KEYS = ("tip_behind", "tip_lateral", "tip_below")
MU_DEGREE = 2  # in mu^2
#: Weight [m^2] of the swing's squared log decay-rate ratios beside the tips' mean squared
#: errors [m^2] summed over the training turns.
SWING_WEIGHT = 3000.0


@dataclass(frozen=True)
class TurnCalibration:
    """The calibrated turn model's parameters and its training and validation figures."""

    parameters: PendulumParameters
    gain_factor: float
    speeds: tuple[float, ...]  # the schedule's grid [m/s]
    lengths: tuple[float, ...]  # [m]
    training_radii: tuple[float, ...]  # [m]
    training: tuple[dict[str, float], ...]  # per training turn: both models' errors
    validation: tuple[dict[str, float], ...]  # per held-out turn
    fingerprint: dict[str, dict[str, Any]] = field(default_factory=dict, compare=False)

    def check(self, case: Case) -> None:
        """Refuse a case of another cable, payload, air or drag law, a plane case, or one
        whose speed, length or (on a circle) ``L / R`` leave the calibrated grid."""
        from towcable.case.errors import CalibrationError
        from towcable.matching.calibration import check_fingerprint

        check_fingerprint(self.fingerprint, case)
        if not case.spatial:
            raise CalibrationError("a turn calibration flies 3-D cases (a circle, "
                                   "maneuver.turn_rate or wind); this case stays in the plane")
        for name, value, grid, unit in (("tow.speed", case.tow.speed, self.speeds, "m/s"),
                                        ("cable.length", case.cable.length, self.lengths,
                                         "m")):
            if not min(grid) * (1 - 1e-9) <= value <= max(grid) * (1 + 1e-9):
                raise CalibrationError(f"{name} = {value:g} {unit}: outside the calibrated "
                                       f"{min(grid):g}..{max(grid):g} {unit}")
        if case.tow.circling and case.tow.turn_radius is not None:
            tightest = max(self.lengths) / min(self.training_radii)
            if case.cable.length / case.tow.turn_radius > tightest * (1 + 1e-9):
                raise CalibrationError(
                    f"tow.turn_radius = {case.tow.turn_radius:g} m: L / R = "
                    f"{case.cable.length / case.tow.turn_radius:.3g} is beyond the "
                    f"calibrated {tightest:.3g}")

    def to_json(self) -> str:
        """The turn calibration as the JSON file ``towcable calibrate`` writes on a circle."""
        return json.dumps({"format": FORMAT, "version": VERSION,
                           "fingerprint": self.fingerprint,
                           "parameters": asdict(self.parameters),
                           "gain_factor": self.gain_factor,
                           "speeds_m_s": list(self.speeds),
                           "lengths_m": list(self.lengths),
                           "training_radii_m": list(self.training_radii),
                           "training": list(self.training),
                           "validation": list(self.validation)}, indent=1) + "\n"


class TurnSwingFit(Protocol):
    """The cable's slowest orbit modes as the dynamic fit's target:
    :class:`towcable.analysis.gust_calibration.CableOrbitSwing`."""

    def residuals(self, calibration: TurnCalibration) -> FloatArray:
        """``log(lambda_link / lambda_cable)`` of the slowest modes' decay rates on the
        target's circles."""
        ...


def _pendulum(case: Case, parameters: PendulumParameters) -> Result:
    return simulate(SphericalPendulumSystem(case, parameters, name="calibrated"),
                    options=SimulationOptions(method="DOP853"))


def _largest_error(run: Result, truth: Result) -> float:
    return float(max(np.max(np.abs(run[k] - truth[k])) for k in KEYS))


def _degrees(count: int) -> int:
    return min(3, count)


def fit_schedule(plain: Case, speeds: Sequence[float], lengths: Sequence[float],
                 radii: Sequence[float]
                 ) -> tuple[TurnSchedule, dict[tuple[float, float, float], OrbitMatch]]:
    """The schedule through the straight and orbit matches on the grid (module
    docstring), referred to the case's speed and length; and the orbit matches, by
    ``(speed, length, radius)``."""
    v_ref, l_ref = plain.tow.speed, plain.cable.length
    na, nb = _degrees(len(speeds)), _degrees(len(lengths))
    points: list[tuple[float, float, float, tuple[float, float, float, float]]] = []
    matches: dict[tuple[float, float, float], OrbitMatch] = {}
    for length in lengths:
        for speed in speeds:
            at = plain.updated({"tow": {"speed": speed}, "cable": {"length": length}})
            straight = straight_match(at)
            points.append((speed, length, 0.0, (straight.p1, straight.p1_gain, straight.p2,
                                                math.nan)))
            for r in radii:
                match = orbit_match(at.updated({"tow": {"path": "circle", "turn_radius": r}}))
                matches[(speed, length, r)] = match
                p = match.parameters
                points.append((speed, length, (length / r) ** 2,
                               (p.p1, p.p1_gain, p.p2, p.turn_drag_fraction)))
    x = np.array([s / v_ref - 1.0 for s, _, _, _ in points])
    y = np.array([ll / l_ref - 1.0 for _, ll, _, _ in points])
    z = np.array([m for _, _, m, _ in points])
    values = np.array([v for _, _, _, v in points])
    powers = [(a, b, k) for a in range(na) for b in range(nb) for k in range(MU_DEGREE + 1)]
    basis = np.stack([x**a * y**b * z**k for a, b, k in powers], axis=1)
    coefficients = np.zeros((4, na, nb, MU_DEGREE + 1))
    for row in range(4):
        use = np.isfinite(values[:, row])
        fit = np.linalg.lstsq(basis[use], values[use, row], rcond=None)[0]
        for (a, b, k), c in zip(powers, fit, strict=True):
            coefficients[row, a, b, k] = c
    return TurnSchedule.from_array(v_ref, l_ref, coefficients), matches


def _scaled_gain(schedule: TurnSchedule, factor: float) -> TurnSchedule:
    c = schedule.array()
    c[1] *= factor
    return TurnSchedule.from_array(schedule.reference_speed, schedule.reference_length, c)


def _at(plain: Case, speed: float, length: float) -> Case:
    return plain.updated({"tow": {"speed": speed}, "cable": {"length": length}})


def calibrate_turns(case: Case, training: Sequence[float] = TRAINING_RADII,
                    validation: Sequence[float] = VALIDATION_RADII,
                    speeds: Sequence[float] | None = None,
                    lengths: Sequence[float] | None = None,
                    swing_fit: TurnSwingFit | None = None) -> TurnCalibration:
    """Fit the calibrated turn model (module docstring) on ``training`` radii [m] over a
    grid of ``speeds`` [m/s] x ``lengths`` [m] (default: :data:`SPEED_FACTORS` and
    :data:`LENGTH_FACTORS` of the case's), and validate it on ``validation`` radii and one
    turn off the grid.  With ``swing_fit`` the cost also holds the pendulum's slowest mode
    to the cable's (:data:`SWING_WEIGHT`)."""
    from scipy.optimize import minimize

    from towcable.matching.calibration import fingerprint

    if len(training) < 3:
        raise InputError(f"{len(training)} training radii: a schedule of three "
                         "coefficients in mu^2 needs at least three")
    overlap = set(training) & set(validation)
    if overlap:
        raise InputError(f"turn radius {min(overlap):g} m is both a training and a held-out "
                         "radius")
    if not validation:
        raise InputError("no held-out radius: a calibration is validated on held-out turns")
    plain = case.updated({"tow": {"path": "straight", "turn_radius": None,
                                  "payload_radius": None},
                          "maneuver": {"aircraft_acceleration": [], "reel_acceleration": [],
                                       "turn_rate": []}})
    v0, l0 = plain.tow.speed, plain.cable.length
    grid_v = tuple(float(v) for v in (speeds if speeds is not None
                                      else [f * v0 for f in SPEED_FACTORS]))
    grid_l = tuple(float(v) for v in (lengths if lengths is not None
                                      else [f * l0 for f in LENGTH_FACTORS]))
    schedule, matches = fit_schedule(plain, grid_v, grid_l, training)

    def parameters(factor: float, swing: float) -> PendulumParameters:
        return PendulumParameters(swing_drag_fraction=swing,
                                  schedule=_scaled_gain(schedule, factor))

    turns = [(v0, l0, r) for r in training]
    held = [(v0, l0, r) for r in validation]
    held.append((OFF_GRID[0] * v0, OFF_GRID[1] * l0, float(validation[-1])))
    flights = {t: turn_case(_at(plain, t[0], t[1]), t[2]) for t in (*turns, *held)}
    truth = {t: simulate(SpatialMultiLinkSystem.from_case(c)) for t, c in flights.items()}

    prints = fingerprint(plain)

    def provisional(p: FloatArray) -> TurnCalibration:
        return TurnCalibration(parameters(float(p[0]), float(p[1])), float(p[0]), grid_v,
                               grid_l, tuple(float(r) for r in training), (), (), prints)

    def cost(p: FloatArray) -> float:
        total = 0.0
        for t in turns:
            run = _pendulum(flights[t], parameters(float(p[0]), float(p[1])))
            if not run.success:
                return 1e12
            total += float(sum(np.mean((run[k] - truth[t][k]) ** 2) for k in KEYS))
        if swing_fit is not None:
            swing = swing_fit.residuals(provisional(p))
            if not np.all(np.isfinite(swing)):
                return 1e12
            total += SWING_WEIGHT * float(np.sum(swing**2))
        return total

    best = minimize(cost, np.array([1.0, 1.0]), method="Nelder-Mead",
                    bounds=((0.0, 5.0), (0.3, 1.5)),
                    options={"xatol": 1e-3, "fatol": 1e-6 * cost(np.array([1.0, 1.0]))})
    factor, swing = float(best.x[0]), float(best.x[1])
    fitted = parameters(factor, swing)

    def row(t: tuple[float, float, float]) -> dict[str, float]:
        speed, length, r = t
        circle = _at(plain, speed, length).updated(
            {"tow": {"path": "circle", "turn_radius": r}})
        matched = matches.get(t) or orbit_match(circle)
        own = pendulum_orbit(SphericalPendulumSystem(circle, fitted, name="calibrated"))
        return {"speed_m_s": speed, "cable_length_m": length, "turn_radius_m": r,
                "turn_matched_max_tip_error_m": _largest_error(
                    _pendulum(flights[t], matched.parameters), truth[t]),
                "calibrated_max_tip_error_m": _largest_error(
                    _pendulum(flights[t], fitted), truth[t]),
                "calibrated_orbit_tip_error_m": float(np.linalg.norm(
                    own.payload - matched.orbit.payload))}

    rows = [row(t) for t in turns]
    if swing_fit is not None:
        # the swing's figures beside each training turn's tips
        for entry, error in zip(rows, np.expm1(swing_fit.residuals(provisional(best.x))),
                                strict=True):
            entry["swing_decay_rate_error"] = float(error)
    return TurnCalibration(fitted, factor, grid_v, grid_l, tuple(float(r) for r in training),
                           tuple(rows), tuple(row(t) for t in held), prints)


def load_turn_calibration(path: str | Path) -> TurnCalibration:
    """Read a file written by :meth:`TurnCalibration.to_json`."""
    from towcable.case.errors import CalibrationError

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        if data.get("format") != FORMAT:
            raise CalibrationError(f"{path}: not a {FORMAT} file")
        if data.get("version") != VERSION:
            raise CalibrationError(f"{path}: version {data.get('version')} of {FORMAT}; "
                                   f"this towcable reads version {VERSION} (calibrate again)")
        p = data["parameters"]
        s = p["schedule"]
        p["schedule"] = TurnSchedule.from_array(s["reference_speed"], s["reference_length"],
                                                np.array(s["coefficients"], dtype=float))
        return TurnCalibration(PendulumParameters(**p), float(data["gain_factor"]),
                               tuple(data["speeds_m_s"]), tuple(data["lengths_m"]),
                               tuple(data["training_radii_m"]), tuple(data["training"]),
                               tuple(data["validation"]), dict(data["fingerprint"]))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise CalibrationError(f"{path}: not a readable turn calibration ({exc})") from None


def summary(calibration: TurnCalibration) -> dict[str, Any]:
    """The calibration's fitted values and validation for ``summary.json``."""
    schedule = calibration.parameters.schedule
    return {"gain_factor": calibration.gain_factor,
            "swing_drag_fraction": calibration.parameters.swing_drag_fraction,
            "speeds_m_s": list(calibration.speeds), "lengths_m": list(calibration.lengths),
            "schedule": None if schedule is None else asdict(schedule),
            "training": list(calibration.training),
            "validation": list(calibration.validation)}
