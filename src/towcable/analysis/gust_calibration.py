"""A calibration true to the cable's dynamics: its slowest mode and its gust response
(docs/calibration.md, "True to gusts").

The step fit (:func:`towcable.matching.calibration.calibrate`) fixes K1, K2 and the
schedule's lag.  Two further fits, on the cable's linearisation, complete it:

* :class:`CableSwing` — the target of the exponent ``n`` of the swing-damping schedule
  ``(U_ref / U_f)^n`` on eq. 21's gain, fitted with K1, K2 and the lag: the link's
  slowest swing eigenvalue on the cable's slowest one over :data:`SWING_SPEED_FACTORS` of
  the case's speed (``log(lambda_link / lambda_cable)``, beside the steps' tips);
* :func:`fit_gust_terms` — the payload's gust admittances and the breathing's gains and
  frequency, so that the link's tip PSDs behind and below follow the cable's over the band
  where the tip responds, in a reference field (the case's turbulence, else moderate
  Dryden at :data:`REFERENCE_ALTITUDE`), at :data:`GUST_SPEED_FACTORS` of the case's
  speed; the band residuals are weighted by the cable's spectral share, and the RMS of
  each output enters with weight :data:`RMS_WEIGHT`.

:func:`calibrate` runs the step fit with both.  A turn calibration
(:func:`calibrate_turns`) fits its gain factor and swing-drag fraction to the tips and to
the cable's slowest orbit modes (:class:`CableOrbitSwing`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from towcable.analysis.spectral_gusts import GustSpectrum, spectral_response
from towcable.case.case import Case
from towcable.case.errors import CalibrationError
from towcable.control.linear_model import LinearModel
from towcable.control.linearize import linearize
from towcable.matching import calibration as steps
from towcable.matching import turn_calibration as turns
from towcable.matching.calibration import Calibration
from towcable.matching.schedule import SwingDamping
from towcable.matching.turn_calibration import TurnCalibration
from towcable.registry import linearize as any_linearize
from towcable.systems.single import GustTerms

FloatArray = NDArray[np.float64]

#: The speeds (times the case's) whose slowest modes the swing damping is fitted to.
SWING_SPEED_FACTORS = (0.8, 1.0, 1.2, 1.4)
#: The exponents searched (a coarse grid, then refined).
SWING_EXPONENTS = (-1.0, 3.0)
#: The speeds (times the case's) whose gust response the gust terms are fitted to.
GUST_SPEED_FACTORS = (1.0, 4.0 / 3.0)
#: The reference field's height [m] when the case gives no ``tow.altitude``.
REFERENCE_ALTITUDE = 3000.0
#: Weight of each output's log RMS ratio beside the band's residuals: at 10 the RMS is
#: met within 0.5 % at the fit's speeds on Table 1 (at 3, 2 %), the band's error moving by
#: a tenth.
RMS_WEIGHT = 10.0
#: Frequencies whose share of the cable's variance is below this are left out of the band.
BAND_SHARE = 1e-4
TIP_OUTPUTS = ("tip_behind", "tip_below")
#: The gust terms' order: admittances u and w, breathing gains u and w [s/m], frequency.
GUST_START = (0.8, 0.8, 0.0, 0.0, 0.2)
GUST_LOWER = (0.0, 0.0, -1.0, -1.0, 0.005)
GUST_UPPER = (3.0, 3.0, 1.0, 1.0, 5.0)


def slowest_mode(lm: LinearModel, states: tuple[str, ...] | None = None) -> complex:
    """The eigenvalue with the largest real part among those off the origin [1/s];
    ``states`` restricts it to the block of those states (a block that nothing else
    drives, as the link's swing is)."""
    values: NDArray[np.complex128]
    if states is None:
        values = lm.eigenvalues()
    else:
        idx = [lm.states.index(s) for s in states]
        values = np.linalg.eigvals(lm.A[np.ix_(idx, idx)]).astype(complex)
    values = values[np.abs(values) > 1e-9]
    return complex(values[np.argmax(values.real)])


#: The link's swing block: the lagged speed and the breathing drive it, it drives neither.
SWING_STATES = ("theta", "theta_rate")


def swing_mode(case: Case, calibration: Calibration, speed: float) -> complex:
    """The calibrated link's slowest swing eigenvalue at ``speed`` [1/s]."""
    lm = linearize(case, "improved", speed=speed, calibration=calibration)
    return slowest_mode(lm, SWING_STATES)


def cable_slowest_mode(case: Case, speed: float) -> complex:
    """The cable's slowest mode at ``speed`` [1/s] (its least damped one)."""
    return slowest_mode(linearize(case, "multi", speed=speed))


class CableSwing:
    """The cable's slowest modes over :data:`SWING_SPEED_FACTORS` of the case's speed as
    the swing-damping exponent's target (a
    :class:`~towcable.matching.calibration.SwingFit`)."""

    def __init__(self, case: Case, factors: tuple[float, ...] = SWING_SPEED_FACTORS):
        self.case = case
        self.speeds = tuple(case.tow.speed * f for f in factors)
        self.target = np.array([cable_slowest_mode(case, u).real for u in self.speeds])

    def residuals(self, calibration: Calibration) -> FloatArray:
        """``log(lambda_link / lambda_cable)`` at each speed (real parts)."""
        link = np.array([swing_mode(self.case, calibration, u).real for u in self.speeds])
        return np.log(link / self.target)

    def start(self, calibration: Calibration) -> float:
        """The best exponent of a coarse grid for ``calibration``'s gains: near critical
        damping the slowest mode turns complex, a kink in the residuals with local
        minima."""
        grid = np.arange(SWING_EXPONENTS[0], SWING_EXPONENTS[1] + 1e-9, 0.1)
        costs = [float(np.sum(self.residuals(replace(calibration, damping=SwingDamping(
            float(n), self.case.tow.speed))) ** 2)) for n in grid]
        return float(grid[int(np.argmin(costs))])


class CableOrbitSwing:
    """The cable's slowest modes on circles of ``radii`` [m] as the turn calibration's
    target (a :class:`~towcable.matching.turn_calibration.TurnSwingFit`): on tight circles
    a pair, on wide ones real, compared by decay rate."""

    def __init__(self, case: Case, radii: Sequence[float]):
        self.circles = tuple(case.updated({"tow": {"path": "circle", "turn_radius": float(r)},
                                           "maneuver": {"aircraft_acceleration": [],
                                                        "reel_acceleration": [],
                                                        "turn_rate": []}})
                             for r in radii)
        self.target = np.array([slowest_mode(any_linearize(c, "multi")).real
                                for c in self.circles])

    def residuals(self, calibration: TurnCalibration) -> FloatArray:
        """``log(lambda_link / lambda_cable)`` on each circle (decay rates)."""
        link = np.array([slowest_mode(any_linearize(c, "improved",
                                                    calibration=calibration)).real
                         for c in self.circles])
        return np.log(link / self.target)


def reference_case(case: Case) -> Case:
    """The case whose field the gust terms are fitted in: the case's turbulence at its
    altitude, else moderate Dryden at :data:`REFERENCE_ALTITUDE` (steady, still start)."""
    changes: dict[str, Any] = {"maneuver": {"aircraft_acceleration": [],
                                            "reel_acceleration": []}}
    if case.tow.altitude is None:
        changes["tow"] = {"altitude": REFERENCE_ALTITUDE}
    if case.environment.turbulence is None:
        changes["environment"] = {"turbulence": {"model": "dryden",
                                                 "intensity": "moderate"}}
    return case.updated(changes)


def _spectrum(case: Case, lm: LinearModel) -> GustSpectrum:
    return spectral_response(case, lm, outputs=TIP_OUTPUTS)


def fit_gust_terms(case: Case, calibration: Calibration,
                   factors: tuple[float, ...] = GUST_SPEED_FACTORS
                   ) -> tuple[GustTerms, dict[str, Any]]:
    """The gust terms whose tip PSDs follow the cable's (module docstring), and the
    fit's report: each speed's RMS behind and below on both models and the band's RMS
    log error of the PSD."""
    ref = reference_case(case)
    at = {f * case.tow.speed: ref.updated({"tow": {"speed": f * case.tow.speed}})
          for f in factors}
    cable = {u: _spectrum(c, linearize(c, "multi")) for u, c in at.items()}

    def model(x: FloatArray) -> dict[float, GustSpectrum]:
        trial = replace(calibration, gust=GustTerms(*(float(v) for v in x)))
        return {u: _spectrum(c, linearize(c, "improved", calibration=trial,
                                          gust_states=True)) for u, c in at.items()}

    def parts(spectra: dict[float, GustSpectrum]) -> tuple[FloatArray, dict[str, Any]]:
        out, report = [], {}
        for u, sp in spectra.items():
            truth = cable[u]
            omega = 2.0 * math.pi * truth.frequency
            row: dict[str, Any] = {}
            for o in TIP_OUTPUTS:
                share = truth.psd[o] * np.gradient(omega)
                share = share / share.sum()
                keep = share > BAND_SHARE
                log_error = np.log(sp.psd[o][keep] / truth.psd[o][keep])
                out += [np.sqrt(share[keep]) * log_error,
                        [RMS_WEIGHT * math.log(sp.rms[o] / truth.rms[o])]]
                row[f"{o}_rms_m"] = sp.rms[o]
                row[f"cable_{o}_rms_m"] = truth.rms[o]
                row[f"{o}_band_log_error"] = float(np.sqrt(np.sum(share[keep]
                                                                  * log_error**2)))
            report[f"{u:g}"] = row
        return np.concatenate([np.ravel(v) for v in out]), report

    sol = least_squares(lambda x: parts(model(x))[0], GUST_START, diff_step=1e-4,
                        bounds=(GUST_LOWER, GUST_UPPER))
    if not sol.success:
        raise CalibrationError(f"the gust terms' fit failed: {sol.message}")
    terms = GustTerms(*(float(v) for v in sol.x))
    _, report = parts(model(sol.x))
    settings = ref.environment.turbulence
    assert settings is not None
    return terms, {"speeds_m_s": report, "turbulence_model": settings.model,
                   "altitude_m": ref.tow.altitude, "evaluations": int(sol.nfev)}


def calibrate(case: Case, progress: Callable[[str], None] | None = None,
              **options: Any) -> Calibration:
    """``towcable calibrate``: the step fit with the swing-damping schedule and the gust
    terms (``options`` go to :func:`towcable.matching.calibration.calibrate`)."""
    return steps.calibrate(case, progress=progress,
                           swing_fit=CableSwing(case),
                           gust_fit=lambda cal: fit_gust_terms(case, cal), **options)


def calibrate_turns(case: Case, training: Sequence[float] = turns.TRAINING_RADII,
                    validation: Sequence[float] = turns.VALIDATION_RADII,
                    speeds: Sequence[float] | None = None,
                    lengths: Sequence[float] | None = None) -> TurnCalibration:
    """``towcable calibrate`` on a circle: the turn calibration
    (:func:`towcable.matching.turn_calibration.calibrate_turns`) with its slowest mode held
    to the cable's on the ``training`` circles (:class:`CableOrbitSwing`)."""
    return turns.calibrate_turns(case, training, validation, speeds, lengths,
                                 swing_fit=CableOrbitSwing(case, training))
