"""The tip-height LQR on a model whose states are not measured: the reduced cable.

A reduced model (:mod:`towcable.control.reduction`) keeps the input integrators (speed,
deployed length, reel rate) as states, read from the measurement, and a few balanced
states of the cable, which no sensor reads. :func:`observed_design` gives the LQR of the
task on the reduced model (:func:`towcable.control.lqr.design_on`) and a steady-state
Kalman filter of the balanced states from the measured tip (behind and below):

* the balanced block is decoupled from the integrators, so ``z+ = A_d z + B_d u``
  (zero-order hold at the sample time) and the tip is ``y = C_z z + C_i dx_i``;
* the process noise is a uniform gust of :data:`GUST_SIGMA` in each component, entering
  through the gust's zero-frequency input (the points' columns summed), and a little of
  every state (:data:`STATE_NOISE`) so that every mode is filtered; the tip is measured
  within :data:`TIP_NOISE`;
* the filter is in its current form: at each sample the measurement corrects the
  prediction, the LQR acts on the corrected estimate, and the command actually applied
  (after the limits) predicts the next sample.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.control.closed_loop import Measurement
from towcable.control.linear_model import LinearModel
from towcable.control.lqr import Design, TipHeightLQR, design_on, zero_order_hold

FloatArray = NDArray[np.float64]

#: The gust the filter expects [m/s], each component.
GUST_SIGMA = 1.0
#: The tip measurement's noise [m].
TIP_NOISE = 0.1
#: Process noise on every balanced state, relative to the gust's largest entry.
STATE_NOISE = 1e-3
#: The measured outputs.
MEASURED = ("tip_behind", "tip_below")


@dataclass(frozen=True)
class ObservedDesign:
    """An LQR on a reduced model with the Kalman filter of its balanced states."""

    lqr: Design
    balanced: NDArray[np.intp]  # indices of the balanced states
    integrators: NDArray[np.intp]  # indices of the measured integrator states
    a_d: FloatArray  # balanced block, sampled
    b_d: FloatArray
    c_z: FloatArray  # measured outputs on the balanced states
    c_i: FloatArray  # and on the integrators' deviations
    y0: FloatArray  # the measured outputs at the operating point [m]
    gain: FloatArray  # filter gain (balanced, measured)

    @property
    def model(self) -> str:
        """The design model's name."""
        return self.lqr.model

    @property
    def closed_loop_poles(self) -> NDArray[np.complex128]:
        """The state-feedback loop's poles (the filter's are separate)."""
        return self.lqr.closed_loop_poles

    def gains(self) -> dict[str, Any]:
        """The LQR's gains by input and state."""
        return self.lqr.gains()


def observed_design(case: Case, lm: LinearModel) -> ObservedDesign:
    """The LQR of ``case.control`` on ``lm`` (a reduced model) and its Kalman filter
    (module docstring)."""
    from scipy.linalg import solve_discrete_are

    lqr = design_on(case, lm, 1.0)
    balanced = np.array([k for k, s in enumerate(lm.states) if s.startswith("balanced_")],
                        dtype=np.intp)
    integrators = np.array([k for k, s in enumerate(lm.states)
                            if not s.startswith("balanced_")], dtype=np.intp)
    ts = case.control.sample_time
    a_z = lm.A[np.ix_(balanced, balanced)]
    a_d, b_d = zero_order_hold(a_z, lm.B[balanced], ts)
    rows = np.array([lm.outputs.index(o) for o in MEASURED], dtype=np.intp)
    c_z, c_i = lm.C[np.ix_(rows, balanced)], lm.C[np.ix_(rows, integrators)]
    assert lm.disturbance is not None
    gust = lm.disturbance.B.sum(axis=2).T[balanced]  # (balanced, gust inputs)
    _, g_d = zero_order_hold(a_z, gust, ts)
    q = GUST_SIGMA**2 * g_d @ g_d.T
    q += STATE_NOISE * np.abs(q).max() * np.eye(balanced.size)
    r = TIP_NOISE**2 * np.eye(len(MEASURED))
    p = solve_discrete_are(a_d.T, c_z.T, q, r)
    gain = p @ c_z.T @ np.linalg.inv(c_z @ p @ c_z.T + r)
    y0 = np.real(np.asarray(lm.output_map(lm.operating_point.state)))[rows]
    return ObservedDesign(lqr, balanced, integrators, a_d, b_d, c_z, c_i, y0, gain)


@dataclass
class ObservedLQR(TipHeightLQR):
    """:class:`~towcable.control.lqr.TipHeightLQR` with the balanced states from the
    filter of an :class:`ObservedDesign` (the integrators from the measurement)."""

    observer: ObservedDesign | None = None
    _z: FloatArray | None = field(default=None, init=False)

    def estimate(self, m: Measurement) -> FloatArray:
        """The reduced model's state: the filter's corrected balanced states and the
        measured speed, deployed length and reel rate."""
        obs = self.observer
        assert obs is not None
        lm = self.design.linear
        if self._z is None:  # the loop starts at the steady tow
            self._z = np.zeros(obs.balanced.size)
        values = {"speed": m.speed, "cable_length": m.cable_length, "reel_rate": m.reel_rate}
        x_i = np.array([values[lm.states[k]] for k in obs.integrators])
        dx_i = x_i - lm.operating_point.state[obs.integrators]
        y = np.array([m.tip_behind, m.tip_below]) - obs.y0
        self._z = self._z + obs.gain @ (y - obs.c_z @ self._z - obs.c_i @ dx_i)
        full = lm.operating_point.state.copy()
        full[obs.balanced] = self._z
        full[obs.integrators] = x_i
        return np.asarray(full[list(self.design.keep)])

    def __call__(self, m: Measurement) -> tuple[float, float]:
        u = super().__call__(m)
        obs = self.observer
        assert obs is not None and self._z is not None
        applied = self.limits.saturate(u[0], u[1], m.speed, m.reel_rate,
                                       self.design.sample_time)
        self._z = obs.a_d @ self._z + obs.b_d @ np.array(applied)
        return u
