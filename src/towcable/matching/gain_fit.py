"""The least-squares fit of eq. 21's gains (and the schedule's lag and further
parameters) to multi-link runs, with 95 % confidence intervals from the Jacobian
(:func:`fit_gains`, used by :func:`towcable.matching.calibration.calibrate`)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from towcable.simulation.result import Result
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems import System

FloatArray = NDArray[np.float64]
PAPER_GAINS = (29.0, 3.0e4)
#: Tighter runs inside the fit: finite-difference derivatives need residuals that are
#: smooth in the parameters, i.e. far above the integrator's error.
FIT_INNER_OPTIONS = SimulationOptions(rtol=1e-10, atol=1e-10, output_interval=1.0)
#: Relative finite-difference step of the fit's Jacobian.
FIT_DIFF_STEP = 1e-4
#: Relative singular value below which K1 and K2 count as not separately identifiable.
IDENTIFIABILITY_THRESHOLD = 1e-4



@dataclass(frozen=True)
class GainFit:
    """K1, K2 of eq. 21 (and the schedule's lag) from least squares, with what the data can
    and cannot say."""

    k1: float
    k2: float
    lag: float  # [s]; 0 when not fitted
    k1_interval: tuple[float, float] | None  # 95 %; None when not identifiable
    k2_interval: tuple[float, float] | None
    lag_interval: tuple[float, float] | None
    identifiable: bool
    message: str
    cost: float  # 0.5 sum of squared tip residuals [m^2]
    rms_m: float
    residuals: int
    evaluations: int
    lengths: tuple[float, ...]
    paper: tuple[float, float] = PAPER_GAINS
    #: further parameters fitted with the gains (the swing-damping exponent)
    extra: tuple[float, ...] = ()


#: ``build(k1, k2, lag, *extra)``: the simple model of one training run.
Builder = Callable[..., System]


def fit_gains(models: Sequence[Builder], targets: Sequence[Result],
              chord_lengths: Sequence[float], cable_lengths: Sequence[float] | None = None,
              start: tuple[float, float] = PAPER_GAINS, fit_lag: bool = False,
              lag_start: float = 10.0,
              options: SimulationOptions = FIT_INNER_OPTIONS,
              extra_start: tuple[float, ...] = (),
              extra_residuals: Callable[..., FloatArray] | None = None,
              extra_names: tuple[str, ...] = ()) -> GainFit:
    """Fit K1, K2 (and optionally the schedule lag) so the models' tips follow the targets.

    ``models[i](k1, k2, lag, *extra)`` builds the simple model for training run ``i``;
    ``extra_start`` starts further parameters (with ``fit_lag``), whose own residuals
    ``extra_residuals(k1, k2, lag, *extra)`` join the tips' [m] (``extra_names`` name
    them in the message);
    ``targets[i]`` is its multi-link run, sampled as ``options`` samples.
    ``chord_lengths`` are the l_E the runs sit at (to state the identifiable combination
    when there is one); ``cable_lengths`` the deployed lengths, for the message.
    """
    scale = np.array([max(abs(start[0]), 1.0), max(abs(start[1]), 1.0), max(lag_start, 1.0)])
    n_extra = len(extra_start) if fit_lag else 0
    scale = np.concatenate([scale, np.ones(n_extra)])
    n_par = (3 if fit_lag else 2) + n_extra

    def unpack(x: FloatArray) -> tuple[float, ...]:
        v = x * scale[:n_par]
        return (float(v[0]), float(v[1]), float(v[2]) if fit_lag else 0.0,
                *(float(e) for e in v[3:]))

    def residuals(x: FloatArray) -> FloatArray:
        parts = []
        for build, target in zip(models, targets, strict=True):
            run = simulate(build(*unpack(x)), options=options)
            if not run.success:
                return np.full(n_tips + n_extra_residuals, 1e6)
            parts += [run.tip_behind - target.tip_behind, run.tip_below - target.tip_below]
        if n_extra and extra_residuals is not None:
            parts.append(extra_residuals(*unpack(x)))
        return np.concatenate(parts)

    x0 = np.array([*start, lag_start, *extra_start][:n_par]) / scale[:n_par]
    n_tips = sum(2 * t.t.size for t in targets)
    n_extra_residuals = (len(extra_residuals(*unpack(x0)))
                         if n_extra and extra_residuals is not None else 0)
    lower = np.array([-np.inf, -np.inf, 0.0, *(-np.inf,) * n_extra][:n_par])
    upper = np.array([np.inf, np.inf, 300.0 / scale[2], *(np.inf,) * n_extra][:n_par])
    sol = least_squares(residuals, x0, bounds=(lower, upper), x_scale="jac", method="trf",
                        diff_step=FIT_DIFF_STEP, xtol=1e-10, ftol=1e-10, gtol=1e-10,
                        max_nfev=300)
    k1, k2, lag, *extra = unpack(sol.x)
    jac = sol.jac / scale[:n_par]  # d r / d parameter
    m = sol.fun.size
    shown = sorted({round(v) for v in (cable_lengths or chord_lengths)})
    # K1 and K2 enter through K1 + K2 / l_E only: with one length their columns are
    # proportional.  Judge on relative sensitivities.
    gains = jac[:, :2] * np.array([max(abs(k1), 1e-6), max(abs(k2), 1e-6)])
    sv = np.linalg.svd(gains, compute_uv=False)
    identifiable = bool(sv[-1] > IDENTIFIABILITY_THRESHOLD * sv[0])
    rms = float(np.sqrt(np.mean(sol.fun[:n_tips] ** 2)))
    intervals: list[tuple[float, float] | None] = [None, None, None]
    if identifiable:
        s2 = 2 * sol.cost / max(m - n_par, 1)
        cov = s2 * np.linalg.pinv(jac.T @ jac)
        half = 1.96 * np.sqrt(np.abs(np.diag(cov)))
        values = (k1, k2, lag)
        for i in range(min(n_par, 3)):
            intervals[i] = (values[i] - half[i], values[i] + half[i])
        message = (f"K1 = {k1:.4g} +- {half[0]:.2g}, K2 = {k2:.4g} +- {half[1]:.2g}"
                   + (f", lag = {lag:.3g} +- {half[2]:.2g} s" if fit_lag else "")
                   + "".join(f", {name} = {value:.3g} +- {half[3 + i]:.2g}"
                             for i, (name, value) in enumerate(zip(extra_names, extra,
                                                                   strict=False)))
                   + f" (95 %), from {len(targets)} runs at cable lengths "
                   + ", ".join(f"{v:g}" for v in shown) + " m")
    else:
        l_ref = float(np.mean(chord_lengths))
        message = (f"K1 and K2 are not separately identifiable from runs at one length "
                   f"(l_E = {l_ref:.1f} m): the data fix only K1 + K2 / l_E = "
                   f"{k1 + k2 / l_ref:.4g}; train at two or more lengths to separate them")
    return GainFit(k1, k2, lag, intervals[0], intervals[1], intervals[2], identifiable,
                   message, float(sol.cost), rms, m, int(sol.nfev),
                   tuple(float(v) for v in shown), extra=tuple(extra))


#: The fit report of a trial model inside a fit (not written anywhere).
NO_FIT = GainFit(0.0, 0.0, 0.0, None, None, None, False, "", 0.0, 0.0, 0, 0, ())
