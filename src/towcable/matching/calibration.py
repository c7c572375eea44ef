"""Calibration without trial and error: fit K1, K2 of eq. 21 and schedule p1E, p2.

* :func:`~towcable.matching.gain_fit.fit_gains` — least squares
  (:func:`scipy.optimize.least_squares`) of the improved model's tip against multi-link
  runs, with 95 % confidence intervals from the Jacobian.
  At one cable length eq. 21 depends on ``K1 + K2 / l_E`` only, so K1 and K2 can be told
  apart only from runs at two or more lengths; the fit says so when they cannot.
* :func:`calibrate` — tabulate the schedule, run the training maneuvers, fit, validate on
  held-out maneuvers; the result is a :class:`Calibration`, saved as JSON.  With the
  cable's slowest modes and gust response as targets
  (:mod:`towcable.analysis.gust_calibration`) it also fits the swing-damping schedule,
  with the gains, and the gust terms.
* :func:`validate` — max tip error of the ``single`` (unadjusted), ``improved`` (the
  paper's K1 = 29, K2 = 3e4), ``fitted`` (fitted K1, K2, no schedule) and ``calibrated``
  (fitted and speed-scheduled) models on maneuvers not used in fitting.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, ValidationError

from towcable.case.case import Case
from towcable.case.config import read_text
from towcable.case.errors import CalibrationError, RunError
from towcable.case.maneuver import Maneuver, Segments
from towcable.matching import plane as matching
from towcable.matching.gain_fit import (
    NO_FIT,
    PAPER_GAINS,
    GainFit,
    fit_gains,
)
from towcable.matching.schedule import (
    NO_DAMPING,
    EquilibriumSchedule,
    SwingDamping,
    scheduled_system,
    tabulate,
)
from towcable.simulation.result import Result, json_text
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems import System
from towcable.systems.multi import MultiLinkSystem
from towcable.systems.single import GustTerms, SingleLinkSystem

FloatArray = NDArray[np.float64]
FIT_OPTIONS = SimulationOptions(output_interval=1.0)


def _steps(*segments: tuple[float, float, float], duration: float = 300.0) -> Maneuver:
    return Maneuver(duration=duration, aircraft_acceleration=Segments(segments=segments))


#: Training maneuvers: a step up and a slow ramp down (none of the held-out ones below).
TRAINING_MANEUVERS: dict[str, Maneuver] = {
    "step +10 m/s": _steps((10.0, 30.0, 0.5)),
    "ramp -8 m/s": _steps((10.0, 50.0, -0.2)),
}
#: Held-out maneuvers: a deceleration, a larger step, a doublet and a reel payout.
VALIDATION_MANEUVERS: dict[str, Maneuver] = {
    "deceleration -10 m/s": _steps((10.0, 30.0, -0.5)),
    "large step +20 m/s": _steps((10.0, 30.0, 1.0)),
    "doublet +-5 m/s": _steps((10.0, 20.0, 0.5), (20.0, 40.0, -0.5), (40.0, 50.0, 0.5)),
    "reel payout 100 m": Maneuver(duration=300.0, aircraft_acceleration=Segments(),
                                  reel_acceleration=Segments(segments=((10.0, 30.0, 0.25),
                                                                       (30.0, 50.0, -0.25)))),
}
DEFAULT_LENGTH_FACTORS = (2 / 3, 5 / 6, 1.0, 7 / 6, 4 / 3)
#: The weight [m] of a unit log error of the slowest swing mode beside the tips' metres:
#: a 1 % error counts as a 2 m tip error at one sample.
SWING_WEIGHT = 200.0


#: Parameters a calibration belongs to; the cable length may vary within the table.
FINGERPRINT_KEYS = {
    "payload": ("mass", "drag_area", "drag_coefficient"),
    "cable": ("diameter", "density", "youngs_modulus", "damping", "normal_drag_coefficient",
              "tangential_drag_coefficient", "elements"),
    "environment": ("air_density", "gravity"),
    "singlelink": ("cable_mass",),
    "multilink": ("drag_evaluation", "tangential_area", "drag_magnitude"),
}
#: Version 3 adds the swing-damping schedule and the gust terms; version 2 files (the
#: simple model lumps half the cable mass, eq. 4 as printed) are read with neither, which
#: is the model they were made with.  Version 1 files were made with the whole cable mass
#: and are refused.
CALIBRATION_VERSION = 3
READABLE_VERSIONS = (2, 3)


def fingerprint(case: Case) -> dict[str, dict[str, Any]]:
    """The case keys a calibration is valid for (cable, payload, air, drag law)."""
    return {section: {key: getattr(getattr(case, section), key) for key in keys}
            for section, keys in FINGERPRINT_KEYS.items()}


def check_fingerprint(stored: dict[str, dict[str, Any]], case: Case) -> None:
    """Refuse a case whose cable, payload, air or drag law differ from ``stored``."""
    ours = fingerprint(case)
    for section, values in stored.items():
        for key, value in values.items():
            have = ours[section][key]
            same = (math.isclose(have, value, rel_tol=1e-9)
                    if isinstance(value, float) else have == value)
            if not same:
                raise CalibrationError(
                    f"the calibration was made for {section}.{key} = {value!r}, but this "
                    f"case has {have!r}; calibrate this case first (towcable calibrate)")


class _CalibrationFile(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    format: str
    version: int
    fingerprint: dict[str, dict[str, Any]]
    schedule: dict[str, Any]
    k1: float
    k2: float
    lag_s: float
    fit: dict[str, Any]
    training: list[dict[str, Any]]
    validation: list[dict[str, Any]]
    swing_damping: dict[str, float] | None = None
    gust: dict[str, float] | None = None
    gust_fit: dict[str, Any] | None = None


@dataclass(frozen=True)
class Calibration:
    """A fitted, scheduled improved model for one cable and payload."""

    schedule: EquilibriumSchedule
    k1: float
    k2: float
    lag: float
    fit: GainFit
    fingerprint: dict[str, dict[str, Any]]
    training: tuple[dict[str, Any], ...]
    validation: tuple[dict[str, Any], ...] = ()
    #: the swing-damping schedule on eq. 21's gain (exponent 0: none)
    damping: SwingDamping = NO_DAMPING
    #: how the link meets gusts (None: as the step fit left it, admittance 1, no
    #: breathing), and the fit's report (:mod:`towcable.matching.gust_calibration`)
    gust: GustTerms | None = None
    gust_fit: dict[str, Any] | None = None

    def check(self, case: Case) -> None:
        """Refuse a case whose cable, payload, air or drag law differ from the calibration's,
        or whose cable length or speeds leave the calibrated table."""
        check_fingerprint(self.fingerprint, case)
        try:
            self.system(case, checked=False)
        except ValueError as exc:
            raise CalibrationError(f"this case: {exc}") from None

    def system(self, case: Case, checked: bool = True) -> SingleLinkSystem:
        """The speed-scheduled improved model with the fitted gains, its swing-damping
        schedule and gust terms, for ``case`` (``checked``: refuse a case it does not
        cover)."""
        if checked:
            self.check(case)
        return scheduled_system(case, self.schedule, self.k1, self.k2, self.lag,
                                self.damping, self.gust)

    def to_json(self) -> str:
        """The calibration as the JSON file ``towcable calibrate`` writes."""
        s = self.schedule
        return json_text({
            "format": "towcable-calibration", "version": CALIBRATION_VERSION,
            "fingerprint": self.fingerprint,
            "schedule": {"speeds_m_s": list(s.speeds), "lengths_m": list(s.lengths),
                         "p1E": [list(r) for r in s.p1e], "p2": [list(r) for r in s.p2]},
            "k1": self.k1, "k2": self.k2, "lag_s": self.lag,
            "fit": {k: v for k, v in asdict(self.fit).items()},
            "training": list(self.training), "validation": list(self.validation),
            "swing_damping": {"exponent": self.damping.exponent,
                              "reference_speed_m_s": self.damping.reference_speed},
            "gust": self.gust.as_dict() if self.gust is not None else None,
            "gust_fit": self.gust_fit,
        })


def load_calibration(path: str | Path) -> Calibration:
    """Read a calibration file written by :meth:`Calibration.to_json`."""
    return calibration_from_json(read_text(path, "calibration file", CalibrationError),
                                 str(path))


def calibration_from_json(text: str, source: str = "calibration") -> Calibration:
    """A calibration from the text :meth:`Calibration.to_json` writes (``source`` names
    it in errors)."""
    path = source
    try:
        data = _CalibrationFile.model_validate(json.loads(text))
    except json.JSONDecodeError as exc:
        raise CalibrationError(f"{path}: not a readable calibration file ({exc})") from None
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"])
        raise CalibrationError(f"{path}: {key}: {err['msg']}") from None
    if data.format != "towcable-calibration" or data.version not in READABLE_VERSIONS:
        raise CalibrationError(
            f"{path}: format {data.format!r} version {data.version} is not a towcable "
            f"calibration of version {CALIBRATION_VERSION}; recalibrate (towcable calibrate)")
    try:
        sched = data.schedule
        schedule = EquilibriumSchedule(
            tuple(sched["speeds_m_s"]), tuple(sched["lengths_m"]),
            tuple(tuple(r) for r in sched["p1E"]), tuple(tuple(r) for r in sched["p2"]))
        fit = dict(data.fit)
        for key in ("k1_interval", "k2_interval", "lag_interval"):
            fit[key] = tuple(fit[key]) if fit.get(key) is not None else None
        fit["lengths"] = tuple(fit["lengths"])
        fit["paper"] = tuple(fit["paper"])
        gain_fit = GainFit(**fit)
        swing = data.swing_damping or {}
        damping = SwingDamping(float(swing.get("exponent", 0.0)),
                               float(swing.get("reference_speed_m_s", 1.0)))
        gust = None if data.gust is None else GustTerms(
            data.gust["admittance_u"], data.gust["admittance_w"],
            data.gust["breathing_u_s_m"], data.gust["breathing_w_s_m"],
            data.gust["breathing_frequency_rad_s"])
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"{path}: damaged schedule or fit ({exc})") from None
    validation = tuple({RENAMED_MODELS.get(k, k): v for k, v in row.items()}
                       for row in data.validation)
    return Calibration(schedule, data.k1, data.k2, data.lag_s, gain_fit, data.fingerprint,
                       tuple(data.training), validation, damping, gust, data.gust_fit)


#: The 0.2 names of the validation rows' models, read from older calibration files.
RENAMED_MODELS = {"unadjusted": "single", "paper": "improved", "scheduled": "calibrated"}


def _multi(case: Case) -> Result:
    run = simulate(MultiLinkSystem.from_case(case), options=FIT_OPTIONS)
    if not run.success:
        raise RunError(f"multi-link training run failed: {run.message}")
    return run


class SwingFit(Protocol):
    """The cable's slowest modes as a fit's target (the swing-damping exponent's):
    :class:`towcable.analysis.gust_calibration.CableSwing`."""

    def start(self, calibration: Calibration) -> float:
        """A starting exponent for the step-fitted ``calibration``."""
        ...

    def residuals(self, calibration: Calibration) -> FloatArray:
        """``log(lambda_link / lambda_cable)`` at the target's speeds."""
        ...


#: The gust terms and their report fitted on a calibration
#: (:func:`towcable.analysis.gust_calibration.fit_gust_terms`).
GustFit = Callable[["Calibration"], tuple[GustTerms, dict[str, Any]]]


def calibrate(case: Case, length_factors: Sequence[float] = DEFAULT_LENGTH_FACTORS,
              training_lengths: Sequence[float] | None = None,
              maneuvers: dict[str, Maneuver] | None = None,
              progress: Callable[[str], None] | None = None,
              swing_fit: SwingFit | None = None, gust_fit: GustFit | None = None
              ) -> Calibration:
    """Tabulate, train across lengths, fit K1 and K2, validate on held-out maneuvers.

    With ``swing_fit`` the swing-damping schedule is fitted on the step-fitted model and
    the steps refitted with it; with ``gust_fit`` the gust terms are fitted last (they
    leave still air unchanged, so the steps stand)."""
    case.require_plane("the calibration")
    say = progress or (lambda _: None)
    base = case.cable.length
    lengths = tuple(sorted(base * f for f in length_factors))
    train_at = tuple(training_lengths) if training_lengths is not None else (
        lengths[0], base, lengths[-1])
    say(f"tabulating equilibria over {len(lengths)} lengths")
    schedule = tabulate(case, lengths=lengths)
    runs = []
    for length in train_at:
        for name, maneuver in (maneuvers or TRAINING_MANEUVERS).items():
            train = case.updated({"cable": {"length": length}, "maneuver": maneuver})
            say(f"multi-link training run: {name} at L = {length:.0f} m")
            runs.append((name, train, _multi(train)))
    chords = [float(np.mean(r["chord_length"])) for _, _, r in runs]
    training = tuple({"name": n, "cable_length_m": c.cable.length,
                      "maneuver": c.maneuver.model_dump(mode="json")} for n, c, _ in runs)

    def trial(k1: float, k2: float, lag: float, *extra: float) -> Calibration:
        damping = SwingDamping(extra[0], case.tow.speed) if extra else SwingDamping()
        return Calibration(schedule, k1, k2, lag, NO_FIT, {}, (), damping=damping)

    builders = [lambda *x, c=c: trial(*x).system(c, checked=False) for _, c, _ in runs]
    targets = [r for _, _, r in runs]
    lengths_ = [c.cable.length for _, c, _ in runs]
    say("fitting K1, K2 and the schedule lag")
    fit = fit_gains(builders, targets, chords, lengths_, fit_lag=True)
    if swing_fit is not None:
        # the gains and the swing-damping exponent together: the steps' tips [m] and the
        # slowest swing modes' log errors, weighted by SWING_WEIGHT [m]
        say("fitting the swing damping to the cable's slowest mode with the gains")
        start = swing_fit.start(trial(fit.k1, fit.k2, fit.lag))
        fit = fit_gains(builders, targets, chords, lengths_, (fit.k1, fit.k2), True,
                        fit.lag, extra_start=(start,), extra_names=("swing exponent n",),
                        extra_residuals=lambda *x: SWING_WEIGHT * swing_fit.residuals(
                            trial(*x)))
    calibration = replace(trial(fit.k1, fit.k2, fit.lag, *fit.extra), fit=fit,
                          fingerprint=fingerprint(case), training=training)
    if gust_fit is not None:
        say("fitting the gust terms to the cable's gust response")
        terms, report = gust_fit(calibration)
        calibration = replace(calibration, gust=terms, gust_fit=report)
    say("validating on held-out maneuvers")
    return replace(calibration, validation=tuple(validate(calibration, case)))


def validate(calibration: Calibration, case: Case,
             maneuvers: dict[str, Maneuver] | None = None) -> list[dict[str, Any]]:
    """Max tip error [m, % of L] of each simple model on each held-out maneuver."""
    rows = []
    for name, maneuver in (maneuvers or VALIDATION_MANEUVERS).items():
        held = case.updated({"maneuver": maneuver})
        multi = _multi(held)
        point = matching.match_equilibrium(held)
        models: dict[str, System] = {
            "single": SingleLinkSystem(held),
            "improved": matching.improved_system(held, point, *PAPER_GAINS),
            "fitted": matching.improved_system(held, point, calibration.k1, calibration.k2),
            "calibrated": calibration.system(held),
        }
        row: dict[str, Any] = {"maneuver": name}
        for label, system in models.items():
            run = simulate(system, options=FIT_OPTIONS)
            err = matching.max_errors(run, multi, held.cable.length)
            row[label] = {"max_error_m": max(err["m"].values()),
                          "max_error_percent": max(err["percent"].values()),
                          "final_error_m": float(np.hypot(run.tip_behind[-1] - multi.tip_behind[-1],
                                                          run.tip_below[-1] - multi.tip_below[-1]))}
        rows.append(row)
    return rows
