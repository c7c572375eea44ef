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


def _linear_gusts(case: Case, model: str, calibration: Calibration | None
                  ) -> tuple[FloatArray, FloatArray, FloatArray, float, float]:
    """``(A, B, C, length, theta)`` of the model's gust response at its steady tow: the
    swing (and a calibration's breathing) driven by the payload's gust (u, w), with the
    outputs tip behind, tip below and theta."""
    if model == "calibrated" and calibration is not None and calibration.gust is not None:
        from towcable.registry import linearize

        still = case.updated({"environment": {"turbulence": None}})
        lm = linearize(still, "improved", calibration=calibration, gust_states=True)
        idx = [lm.states.index(k) for k in ("theta", "theta_rate", "breathing",
                                             "breathing_rate")]
        dist = lm.disturbance
        assert dist is not None
        b = np.column_stack([dist.B[dist.inputs.index(g)][idx, -1] for g in ("gust_u",
                                                                            "gust_w")])
        rows = [lm.outputs.index(o) for o in ("tip_behind", "tip_below")]
        theta_row = np.zeros((1, len(idx)))
        theta_row[0, 0] = 1.0
        c = np.vstack([lm.C[np.ix_(rows, idx)], theta_row])
        point = lm.operating_point
        return (lm.A[np.ix_(idx, idx)], b, c, math.hypot(point.tip_behind, point.tip_below),
                point.theta)
    a, b, length, theta = _linear_swing(case, model, calibration)
    c = np.array([[length * math.cos(theta), 0.0], [-length * math.sin(theta), 0.0],
                  [1.0, 0.0]])
    return a, b, c, length, theta


def predict(case: Case, model: str = "improved", calibration: Calibration | None = None
            ) -> GustPrediction:
    """The linear prediction of ``model`` (single, improved, or calibrated with
    ``calibration``: with its gust terms, the swing and the breathing) in the case's
    turbulence."""
    from scipy.linalg import solve_continuous_lyapunov

    from towcable.case.turbulence import standard_forms, unit_spectrum

    settings = case.environment.turbulence
    if settings is None:
        raise InputError("the gust response needs [environment.turbulence]")
    if model not in ("single", "improved", "calibrated"):
        raise InputError(f"model = {model!r}: the prediction is on a simple model "
                         "(single, improved or calibrated)")
    assert case.tow.altitude is not None
    a, b, c, length, theta = _linear_gusts(case, model, calibration)
    n = a.shape[0]
    height = case.tow.altitude - length * math.cos(theta)
    sigma, scale = (v[0] for v in standard_forms(settings, np.array([height])))
    speed = case.tow.speed
    frequency = np.linspace(1e-4, 0.5, 2000)  # [Hz]
    omega = 2 * math.pi * frequency

    def outputs_psd(w: FloatArray) -> FloatArray:
        """The outputs' one-sided PSDs [per rad/s] at ``w`` [rad/s]."""
        response = np.array([c @ np.linalg.solve(1j * x * np.eye(n) - a, b) for x in w])
        psd = np.zeros((w.size, c.shape[0]))
        for j, comp in enumerate((0, 2)):
            psd += np.abs(response[:, :, j]) ** 2 * (
                unit_spectrum(settings.model, comp, scale[comp], w / speed) / speed
                * sigma[comp] ** 2)[:, None]
        return psd

    if settings.model == "dryden":
        af, bf, cf = _gust_filters(sigma, scale, speed)
        big_a = np.block([[a, b @ cf], [np.zeros((3, n)), af]])
        big_b = np.vstack([np.zeros((n, 2)), bf])
        cov = solve_continuous_lyapunov(big_a, -big_b @ big_b.T)[:n, :n]
        variance: FloatArray = np.diag(c @ cov @ c.T)
        method = "lyapunov"
    else:
        dense = np.geomspace(1e-6, 10.0, 20001) * 2 * math.pi  # [rad/s]
        variance = np.asarray(np.trapezoid(outputs_psd(dense), dense, axis=0))
        method = "frequency integral"
    rms = np.sqrt(np.maximum(variance, 0.0))
    below_psd = outputs_psd(omega)[:, 1] * 2 * math.pi
    return GustPrediction(model, float(rms[0]), float(rms[1]), float(rms[2]), method,
                          frequency, below_psd)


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
