"""A tip-height controller that maximises its stability margin: Glover-McFarlane loop
shaping on the design model (``[control] controller = "robust"``).

The plant ``P`` is the design model's linearisation from the reel command to the two
measurements it reads, the tip below and the reel rate (:data:`READS`).  It is shaped as
``P_s = W2 P W1`` (:class:`~towcable.case.sections.RobustSettings`):

* ``W2 = diag((1 + omega_i / s) / e, 1 / r)``: the tip error, integrated below
  ``omega_i`` so that it ends at zero on any plant the loop stabilises, and the reel rate,
  which damps the loop;
* ``W1 = a``, the reel command of one shaped unit.

:func:`loop_shaping_controller` gives the central controller ``K_inf`` of the normalised
coprime factor design (McFarlane and Glover, 1990): with ``X`` and ``Z`` the stabilising
solutions of

``A^T X + X A - X B B^T X + C^T C = 0``,  ``A Z + Z A^T - Z C^T C Z + B B^T = 0``,

the largest margin is ``b_max = 1 / gamma_min``, ``gamma_min = sqrt(1 + rho(X Z))``, and
for ``gamma > gamma_min``

``K_inf = [A - B B^T X + gamma^2 L^-T Z C^T C,  gamma^2 L^-T Z C^T;  B^T X,  0]``,
``L = (1 - gamma^2) I + X Z``,

in positive feedback (``u = K_inf y``), with ``b(P_s, K_inf) >= 1 / gamma``.  The
controller flown is ``K = W1 K_inf W2``, sampled by the bilinear (Tustin) map at the
sample time.  The tip reference follows the commanded step through ``1 / (T s + 1)^3``,
so that the reel stays within its limits on the 100 m raise; when a limit binds all the
same, the controller's state is held (conditional integration, as the LQR's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.sections import Limits, RobustSettings
from towcable.control.certificate import MEASUREMENTS, measured_plant
from towcable.control.closed_loop import Measurement
from towcable.control.linear_model import LinearModel
from towcable.control.lqr import DesignError
from towcable.control.margins import SampledPlant, closed_loop_matrix

FloatArray = NDArray[np.float64]

#: The measurements the robust controller reads (of the certificate's ``MEASUREMENTS``).
READS = ("tip_below", "reel_rate")
COMMAND = "reel_acceleration"


def loop_shaping_controller(a: FloatArray, b: FloatArray, c: FloatArray,
                            gamma_factor: float) -> tuple[FloatArray, FloatArray,
                                                          FloatArray, float]:
    """The central normalised-coprime-factor controller of the strictly proper shaped
    plant ``(A, B, C)`` (module docstring): ``(A_k, B_k, C_k, gamma_min)`` with ``D_k = 0``,
    at ``gamma = gamma_factor * gamma_min``, for positive feedback ``u = K y``.

    Raises
    ------
    DesignError
        When a Riccati equation has no stabilising solution (the shaped plant is not
        stabilisable or not detectable).
    """
    from scipy.linalg import solve_continuous_are

    try:
        x = solve_continuous_are(a, b, c.T @ c, np.eye(b.shape[1]))
        z = solve_continuous_are(a.T, c.T, b @ b.T, np.eye(c.shape[0]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise DesignError(f"robust design: no stabilising Riccati solution ({exc})"
                          .splitlines()[0]) from None
    gamma_min = math.sqrt(1.0 + float(np.max(np.linalg.eigvals(x @ z).real)))
    gamma = gamma_factor * gamma_min
    ell = (1.0 - gamma**2) * np.eye(a.shape[0]) + x @ z
    h = gamma**2 * np.linalg.solve(ell.T, z @ c.T)
    return a - b @ b.T @ x + h @ c, h, b.T @ x, gamma_min


def _tustin(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray, dt: float
            ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The bilinear map ``s = (2 / dt) (z - 1) / (z + 1)`` of a continuous system
    (scipy's ``cont2discrete``)."""
    from scipy.signal import cont2discrete

    a_d, b_d, c_d, d_d, _ = cont2discrete((a, b, c, d), dt, method="bilinear")
    return (np.asarray(a_d, dtype=float), np.asarray(b_d, dtype=float),
            np.asarray(c_d, dtype=float), np.asarray(d_d, dtype=float))


def series(first: SampledPlant, second: SampledPlant) -> SampledPlant:
    """``second * first``: ``first``'s outputs drive ``second`` (one sample time)."""
    a1, b1, c1, d1 = first.A, first.B, first.C, first.D
    a2, b2, c2, d2 = second.A, second.B, second.C, second.D
    n1, n2 = a1.shape[0], a2.shape[0]
    a = np.block([[a1, np.zeros((n1, n2))], [b2 @ c1, a2]])
    return SampledPlant(a, np.vstack([b1, b2 @ d1]), np.hstack([d2 @ c1, c2]), d2 @ d1,
                        first.dt)


def output_weight(settings: RobustSettings, dt: float) -> SampledPlant:
    """``W2`` (module docstring) sampled by the bilinear map: one state, the tip error's
    integral."""
    e, wi, r = settings.tip_error_scale, settings.integral_corner, settings.reel_rate_scale
    a, b = np.zeros((1, 1)), np.array([[1.0, 0.0]])
    c = np.array([[wi / e], [0.0]])
    d = np.diag([1.0 / e, 1.0 / r])
    return SampledPlant(*_tustin(a, b, c, d, dt), dt)


def _continuous_plant(lm: LinearModel) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(A, B, C)`` of ``lm`` from the reel command to :data:`READS`, on the states the
    command reaches and the readings see."""
    from towcable.control.certificate import measurement_rows
    from towcable.control.frequency import minimal_states

    c, _ = measurement_rows(lm)
    c = c[[MEASUREMENTS.index(r) for r in READS]]
    b = lm.B[:, [lm.inputs.index(COMMAND)]]
    keep = minimal_states(lm.A, b, c)
    return lm.A[np.ix_(keep, keep)], b[keep], c[:, keep]


@dataclass(frozen=True)
class RobustDesign:
    """A loop-shaping design: the shaped plant's central controller and the controller
    flown, both sampled (positive feedback)."""

    model: str
    linear: LinearModel
    settings: RobustSettings
    sample_time: float  # [s]
    gamma_min: float  # of the continuous shaped plant; b_max = 1 / gamma_min
    weight: SampledPlant  # W2: READS -> shaped outputs
    core: SampledPlant  # K_inf: shaped outputs -> shaped reel command
    controller: SampledPlant  # K = W1 K_inf W2: READS -> reel command [m/s^2]
    closed_loop_poles: NDArray[np.complex128]  # on the design model, sampled

    @property
    def inputs(self) -> tuple[int, ...]:
        """The linear model's inputs the design commands (the reel)."""
        return (self.linear.inputs.index(COMMAND),)

    def gains(self) -> dict[str, Any]:
        """``summary.json``'s ``gains`` entry: the loop shape and the design's margin."""
        return {"loop_shape": self.settings.model_dump(mode="json"),
                "best_margin_of_shaped_plant": 1.0 / self.gamma_min,
                "gamma": self.settings.gamma_factor * self.gamma_min,
                "reads": list(READS)}

    def shaped(self, lm: LinearModel) -> SampledPlant:
        """``W2 P W1`` for the plant ``lm`` (the design model or the cable), sampled: the
        plant the certificate is evaluated on."""
        plant = measured_plant(lm, self.inputs, self.sample_time, READS)
        scaled = SampledPlant(plant.A, plant.B * self.settings.reel_acceleration_scale,
                              plant.C, plant.D * self.settings.reel_acceleration_scale,
                              plant.dt)
        return series(scaled, self.weight)


def design_robust(case: Case, lm: LinearModel) -> RobustDesign:
    """The loop-shaping design of ``case.control.robust`` on the plane model ``lm``.

    Raises
    ------
    DesignError
        When the shaped plant admits no design, or the sampled loop is unstable on ``lm``.
    """
    settings = case.control.robust
    dt = case.control.sample_time
    a, b, c = _continuous_plant(lm)
    e, wi, r, gain = (settings.tip_error_scale, settings.integral_corner,
                      settings.reel_rate_scale, settings.reel_acceleration_scale)
    # W2 P W1 in continuous time: states (plant, error integral)
    n = a.shape[0]
    a_s = np.block([[a, np.zeros((n, 1))], [c[:1], np.zeros((1, 1))]])
    b_s = np.vstack([b * gain, np.zeros((1, 1))])
    c_s = np.vstack([np.hstack([c[:1] / e, [[wi / e]]]), np.hstack([c[1:] / r, [[0.0]]])])
    a_k, b_k, c_k, gamma_min = loop_shaping_controller(a_s, b_s, c_s, settings.gamma_factor)
    core = SampledPlant(*_tustin(a_k, b_k, c_k, np.zeros((1, 2)), dt), dt)
    weight = output_weight(settings, dt)
    flown = series(weight, core)
    controller = SampledPlant(flown.A, flown.B, flown.C * gain, flown.D * gain, dt)
    poles = np.linalg.eigvals(closed_loop_matrix(
        measured_plant(lm, (lm.inputs.index(COMMAND),), dt, READS), controller))
    if not np.all(np.abs(poles) < 1.0):
        raise DesignError(f"robust design on {lm.model} is unstable sampled at {dt:g} s: "
                          f"closed-loop pole at |z| = {np.abs(poles).max():.4g}; take a "
                          "shorter [control] sample_time")
    return RobustDesign(lm.model, lm, settings, dt, gamma_min, weight, core, controller,
                        poles.astype(complex))


def reference_filter(t: float, time_constant: float) -> float:
    """The step response of ``1 / (T s + 1)^3`` at ``t`` [s] after the step (1 for
    ``T = 0``)."""
    if t < 0:
        return 0.0
    if time_constant <= 0:
        return 1.0
    x = t / time_constant
    return 1.0 - math.exp(-x) * (1.0 + x + 0.5 * x * x)


@dataclass
class TipHeightRobust:
    """The controller of a :class:`RobustDesign`: call it with a :class:`Measurement`."""

    design: RobustDesign
    step: float  # [m]
    step_time: float  # [s]
    limits: Limits = field(default_factory=Limits)
    _start: tuple[float, float] | None = field(default=None, init=False)
    _state: FloatArray = field(default_factory=lambda: np.zeros(0), init=False)

    def statistics(self) -> dict[str, Any]:
        """Run-time solve statistics (the MPC's); a linear controller solves nothing."""
        return {}

    def reference(self, t: float) -> float:
        """The commanded tip_below at ``t`` [m] (the step; the loop follows it filtered)."""
        start = 0.0 if self._start is None else self._start[0]
        return start + (self.step if t >= self.step_time else 0.0)

    def __call__(self, m: Measurement) -> tuple[float, float]:
        k = self.design.controller
        if self._start is None:
            self._start = (m.tip_below, m.reel_rate)
            self._state = np.zeros(k.A.shape[0])
        target = self.step * reference_filter(m.t - self.step_time,
                                              self.design.settings.reference_time_constant)
        y = np.array([m.tip_below - self._start[0] - target, m.reel_rate - self._start[1]])
        u2 = float((k.C @ self._state + k.D @ y)[0])
        applied = self.limits.saturate(0.0, u2, m.speed, m.reel_rate, self.design.sample_time)
        if abs(applied[1] - u2) <= 1e-12 + 1e-9 * abs(u2):
            self._state = k.A @ self._state + k.B @ y
        return 0.0, u2
