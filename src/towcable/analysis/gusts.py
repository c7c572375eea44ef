"""Gust response: predicted on the linearised simple model, measured by Monte Carlo.

The prediction (docs/turbulence.md): the simple model's swing about its steady tow,
linearised in ``(theta, thetadot)`` with the gust at the payload as input (eq. 4 in a
gust, complex-step derivatives), driven by the turbulence the payload meets.  The
payload moves with the aircraft, so it sees the frozen field at the airspeed ``V``: the
temporal one-sided spectrum is ``Phi(omega / V) / V`` with the standard's sigma and L at
the payload's height.

* Dryden: the spectra are rational; the shaping filters ``H_u = sigma sqrt(2 L / V) /
  (1 + tau s)`` and ``H_w = sigma sqrt(L / V) (1 + sqrt(3) tau s) / (1 + tau s)^2``
  (``tau = L / V``, unit white noise) in series with the pendulum give the tip's
  covariance from one Lyapunov equation.
* von Kármán: no rational filter; the variance is the integral of ``|G(i omega)|^2``
  times the spectrum (the same integral checks the Lyapunov answer for Dryden).

The Monte Carlo (:func:`gust_sample`, one seed on each model) runs on the sweep engine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError, RunError

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]

#: The models a gust study flies (the simple ones against the truth); with a
#: calibration, ``calibrated`` in place of ``improved``.
STUDY_MODELS = ("single", "improved", "multi")
#: Tip deviations whose exceedance probability a study reports [m].
EXCEEDANCE_LEVELS = (1.0, 2.0, 5.0, 10.0)
#: Welch segment length of the tip PSDs [s].
PSD_SEGMENT = 256.0


@dataclass(frozen=True)
class GustPrediction:
    """The linear model's tip RMS [m] in the case's turbulence, at its steady tow."""

    model: str
    tip_behind_rms: float
    tip_below_rms: float
    theta_rms: float  # [rad]
    method: str  # "lyapunov" (Dryden) or "frequency integral"
    frequency: FloatArray  # [Hz], for the PSDs
    tip_below_psd: FloatArray  # one-sided [m^2/Hz]

    def summary(self) -> dict[str, Any]:
        """The prediction's RMS figures for ``summary.json``."""
        return {"tip_behind_rms_m": self.tip_behind_rms,
                "tip_below_rms_m": self.tip_below_rms,
                "theta_rms_deg": math.degrees(self.theta_rms), "method": self.method}


def gust_settle(duration: float) -> float:
    """The start a gust study leaves out of its statistics [s]: the first fifth of the
    run, at most 100 s (the payload's swing forgets its calm start)."""
    return min(100.0, 0.2 * duration)


def study_models(calibrated: bool = False) -> tuple[str, ...]:
    """The models a gust study flies, by their names in its files."""
    return ("single", "calibrated", "multi") if calibrated else STUDY_MODELS


def _system(case: Case, model: str, calibration: Calibration | None) -> Any:
    from towcable.registry import make_system

    if model == "calibrated":
        if calibration is None:
            raise InputError("model 'calibrated' needs a calibration")
        return make_system(case, "improved", calibration=calibration)
    return make_system(case, model)


def _linear_swing(case: Case, model: str, calibration: Calibration | None = None
                  ) -> tuple[FloatArray, FloatArray, float, float]:
    """``A`` (2 x 2), ``B`` (2 x 2: gust u, w) of the swing, the link length and the
    steady angle, by complex steps of eq. 4 in a gust (the calibrated model's p1 and
    l are those of its schedule at the steady tow)."""
    from towcable.kernels.single_link import theta_acceleration_in_gust_any

    still = case.updated({"environment": {"turbulence": None}})
    system: Any = _system(still, model, calibration)
    q = system.initial_state()
    c = still
    length = float(q[4])
    h = 1e-20

    def accel(dq: np.ndarray) -> Any:
        state = q.astype(complex)
        state[2] += dq[0]
        state[3] += dq[1]
        drag = system._base_drag * (1.0 + system.p1(0.0, state))
        mass = c.payload.mass + c.lumped_mass_per_length * state[4]
        return theta_acceleration_in_gust_any(state[1], state[2], state[3], state[4],
                                              state[5], 0.0, c.environment.gravity, drag,
                                              mass, dq[2], dq[3])

    jac = np.empty((4,))
    for k in range(4):
        step = np.zeros(4, dtype=complex)
        step[k] = 1j * h
        jac[k] = float(np.imag(accel(step)) / h)
    a = np.array([[0.0, 1.0], [jac[0], jac[1]]])
    b = np.array([[0.0, 0.0], [jac[2], jac[3]]])
    return a, b, length, float(q[2])


def _gust_filters(sigma: FloatArray, scale: FloatArray, speed: float
                  ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Dryden shaping filters of u and w in series, driven by two unit white noises:
    ``(A_f, B_f, C_f)`` with outputs (u, w) [m/s]."""
    tu, tw = scale[0] / speed, scale[2] / speed
    ku = sigma[0] * math.sqrt(2.0 * scale[0] / speed)
    kw = sigma[2] * math.sqrt(scale[2] / speed)
    # u: ku / (1 + tu s); w: kw (1 + sqrt(3) tw s) / (1 + tw s)^2 (controllable form)
    af = np.array([[-1.0 / tu, 0.0, 0.0],
                   [0.0, 0.0, 1.0],
                   [0.0, -1.0 / tw**2, -2.0 / tw]])
    bf = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    cf = np.array([[ku / tu, 0.0, 0.0],
                   [0.0, kw / tw**2, kw * math.sqrt(3.0) / tw]])
    return af, bf, cf


def predict(case: Case, model: str = "improved", calibration: Calibration | None = None
            ) -> GustPrediction:
    """The linear prediction of ``model`` (single, improved, or calibrated with
    ``calibration``) in the case's turbulence."""
    from scipy.linalg import solve_continuous_lyapunov

    from towcable.case.turbulence import standard_forms, unit_spectrum

    settings = case.environment.turbulence
    if settings is None:
        raise InputError("the gust response needs [environment.turbulence]")
    if model not in ("single", "improved", "calibrated"):
        raise InputError(f"model = {model!r}: the prediction is on a simple model "
                         "(single, improved or calibrated)")
    assert case.tow.altitude is not None
    a, b, length, theta = _linear_swing(case, model, calibration)
    height = case.tow.altitude - length * math.cos(theta)
    sigma, scale = (v[0] for v in standard_forms(settings, np.array([height])))
    speed = case.tow.speed
    behind_gain, below_gain = length * math.cos(theta), -length * math.sin(theta)
    frequency = np.linspace(1e-4, 0.5, 2000)  # [Hz]
    omega = 2 * math.pi * frequency
    # the swing's response to each gust, and the gusts' temporal one-sided spectra
    response = np.array([np.linalg.solve(1j * w * np.eye(2) - a, b)[0] for w in omega])
    spectra = [unit_spectrum(settings.model, comp, scale[comp], omega / speed) / speed
               * sigma[comp] ** 2 for comp in (0, 2)]
    theta_psd = sum(np.abs(response[:, j]) ** 2 * spectra[j] for j in range(2))
    if settings.model == "dryden":
        af, bf, cf = _gust_filters(sigma, scale, speed)
        big_a = np.block([[a, b @ cf], [np.zeros((3, 2)), af]])
        big_b = np.vstack([np.zeros((2, 2)), bf])
        cov = solve_continuous_lyapunov(big_a, -big_b @ big_b.T)
        variance, method = float(cov[0, 0]), "lyapunov"
    else:
        dense = np.geomspace(1e-6, 10.0, 20001) * 2 * math.pi  # [rad/s]
        res = np.array([np.linalg.solve(1j * w * np.eye(2) - a, b)[0] for w in dense])
        psd = sum(np.abs(res[:, j]) ** 2 * sigma[comp] ** 2
                  * unit_spectrum(settings.model, comp, scale[comp], dense / speed) / speed
                  for j, comp in enumerate((0, 2)))
        variance, method = float(np.trapezoid(psd, dense)), "frequency integral"
    rms = math.sqrt(variance)
    return GustPrediction(model, abs(behind_gain) * rms, abs(below_gain) * rms, rms,
                          method, frequency, below_gain**2 * theta_psd * 2 * math.pi)


def gust_sample(case: Case, settle: float, calibration: Calibration | None = None
                ) -> dict[str, Any]:
    """One seed of a gust study: every study model's tip and tension statistics after
    ``settle`` seconds, and its tip-below PSD (lists, for the figure)."""
    from scipy.signal import welch

    from towcable import registry

    row: dict[str, Any] = {}
    for model in study_models(calibration is not None):
        result = registry.run(case, "improved" if model == "calibrated" else model,
                         calibration=calibration if model == "calibrated" else None)
        if not result.success:
            raise RunError(f"{model}: {result.message}")
        keep = result.t >= settle
        behind = result.tip_behind[keep] - np.mean(result.tip_behind[keep])
        below = result.tip_below[keep] - np.mean(result.tip_below[keep])
        row[f"{model}_tip_behind_var_m2"] = float(np.mean(behind**2))
        row[f"{model}_tip_below_var_m2"] = float(np.mean(below**2))
        distance = np.hypot(behind, below)
        for level in EXCEEDANCE_LEVELS:
            row[f"{model}_exceed_{level:g}m"] = float(np.mean(distance > level))
        if "top_tension" in result.outputs:
            tension = result.outputs["top_tension"][keep]
            row[f"{model}_top_tension_var_N2"] = float(np.var(tension))
            row[f"{model}_top_tension_peak_N"] = float(np.max(tension))
            row[f"{model}_top_tension_mean_N"] = float(np.mean(tension))
        dt = float(result.t[1] - result.t[0])
        freq, psd = welch(below, fs=1.0 / dt, nperseg=min(below.size,
                                                          int(PSD_SEGMENT / dt)))
        row[f"{model}_psd"] = psd.tolist()
        row["psd_frequency"] = freq.tolist()
    return row


def figures(models: tuple[str, ...] = STUDY_MODELS) -> tuple[str, ...]:
    """The scalar columns of a gust study's results (one row per seed)."""
    out: list[str] = []
    for model in models:
        out += [f"{model}_tip_behind_var_m2", f"{model}_tip_below_var_m2"]
        out += [f"{model}_exceed_{level:g}m" for level in EXCEEDANCE_LEVELS]
    out += ["multi_top_tension_var_N2", "multi_top_tension_peak_N",
            "multi_top_tension_mean_N"]
    return tuple(out)
