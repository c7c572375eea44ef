"""The MPC's unconstrained equivalent: the linear controller an MPC is about its steady
tow, for its certificate (:mod:`towcable.control.certificate`).

Near the steady tow no bound or state constraint is active, and the problem the MPC
solves every sample (:mod:`towcable.control.mpc`) is a finite-horizon linear-quadratic
one on the design model's shooting map linearised there, ``dx+ = Phi dx + Gamma du``
(CasADi's exact Jacobians of the Runge-Kutta step).  Its state is
``xi = (dx, z, r[, u_prev])``: the design model's state, the error integral
``z+ = z + h (C dx - r)``, the reference over the horizon ``r+ = r`` and, with input-rate
weights, the last command.  Its stage cost is the MPC's, term for term and with the same
weight, and its last node carries the state terms alone.  The backward Riccati recursion
(with the input-rate cross term)

``K_k = (R + Gamma^T P Gamma)^-1 (Gamma^T P Phi + N^T)``,
``P <- Q + Phi^T P Phi - (Phi^T P Gamma + N) K_k``

from ``P = Q_N`` gives the first move ``du = -K_0 xi``.  Around it sits the MPC's own
linear bookkeeping, the controller's states: the error integral over the sample time
(when the cost weighs it: ``integral_scale``),
the reference's integral shift (``offset_time``; near the steady tow the tip is inside
its band), the calibrated model's lagged speed, and the last command.  The estimate is
the LQR's (the chord from the measured tip), and the reference moves by the measured
tip's offset from the design model's.  :func:`unconstrained_gain` gives ``K_0``;
:class:`MPCEquivalent` the controller about a steady tip.  The test holds it to the
MPC's own first move after a small disturbance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from towcable.control.certificate import MEASUREMENTS, ControllerStateSpace, estimate_rows
from towcable.control.linear_model import LinearModel
from towcable.control.mpc import MPCDesign

FloatArray = NDArray[np.float64]
INPUT_NAMES = ("aircraft_acceleration", "reel_acceleration")


def _jacobians(design: MPCDesign) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(Phi, Gamma, c)``: the shooting map's Jacobians at the steady tow and the tip
    below's row."""
    import casadi as ca

    nx = design.nx
    x, u = ca.MX.sym("x", nx), ca.MX.sym("u", 2)
    after = design.step(x, u)
    below = design.tip(x)[1]
    jac = ca.Function("shooting_jacobians", [x, u], [ca.jacobian(after, x), ca.jacobian(after, u),
                                      ca.jacobian(below, x)])
    phi, gamma, c = (np.array(v, dtype=float)
                     for v in jac(design.start_state, design.rest_input))
    return phi, gamma, c.reshape(1, nx)


def unconstrained_gain(design: MPCDesign,
                       jacobians: tuple[FloatArray, FloatArray, FloatArray] | None = None
                       ) -> FloatArray:
    """``K_0`` on ``xi = (dx, z, r[, u_prev])`` (module docstring), one row per input used
    (``jacobians``: :func:`_jacobians`' answer, if already at hand)."""
    sc = design.scales
    used = list(sc["inputs"])
    phi, gamma, c = jacobians if jacobians is not None else _jacobians(design)
    nx, m, h, n = design.nx, len(used), design.dt, design.intervals
    rates = sc["input_rates"]
    nu_prev = m if rates is not None else 0
    size = nx + 2 + nu_prev
    a = np.zeros((size, size))
    b = np.zeros((size, m))
    a[:nx, :nx], b[:nx] = phi, gamma[:, used]
    a[nx, :nx], a[nx, nx], a[nx, nx + 1] = h * c[0], 1.0, -h
    a[nx + 1, nx + 1] = 1.0
    if nu_prev:
        b[nx + 2:] = np.eye(m)
    err = np.zeros(size)
    err[:nx], err[nx + 1] = c[0], -1.0
    q = np.outer(err, err) / sc["error"] ** 2
    if sc["integral"] is not None:
        q[nx, nx] += 1.0 / sc["integral"] ** 2
    q[4, 4] += 1.0 / sc["reel_rate"] ** 2
    if sc["speed"] is not None:
        q[0, 0] += 1.0 / sc["speed"] ** 2
    r = np.diag(1.0 / np.asarray(sc["input_limits"], dtype=float) ** 2)
    cross = np.zeros((size, m))
    q_stage = q.copy()
    if nu_prev:
        w = np.diag(1.0 / np.asarray(rates, dtype=float) ** 2)
        q_stage[nx + 2:, nx + 2:] += w
        cross[nx + 2:] = -w
        r = r + w
    weight = sc["weight"]
    p = weight * q
    gain = np.zeros((m, size))
    for _ in range(n):
        lhs = weight * r + b.T @ p @ b
        gain = np.linalg.solve(lhs, b.T @ p @ a + weight * cross.T)
        p = weight * q_stage + a.T @ p @ a - (a.T @ p @ b + weight * cross) @ gain
        p = 0.5 * (p + p.T)
    return gain


@dataclass(frozen=True)
class MPCEquivalent:
    """An MPC design's unconstrained equivalent, with its design model's linearisation
    (for the certificate's plants)."""

    design: MPCDesign
    linear: LinearModel
    gain: FloatArray  # K_0 (unconstrained_gain)
    offset_time: float | None  # [s] ([control.mpc] offset_time)
    tip_row: FloatArray  # d tip_below / d x of the design model at the steady tow

    @property
    def input_names(self) -> tuple[str, ...]:
        """The names of the commands, in order."""
        names = self.design.scales.get("input_names", INPUT_NAMES)
        return tuple(names[j] for j in self.design.scales["inputs"])

    @property
    def inputs(self) -> tuple[int, ...]:
        """The linear model's inputs the MPC commands."""
        return tuple(self.linear.inputs.index(name) for name in self.input_names)

    @property
    def sample_time(self) -> float:
        """The controller's sample time [s]."""
        return self.design.sample_time

    def state_space(self, steady_tip: tuple[float, float]) -> ControllerStateSpace:
        """The controller about the steady tip ``(behind, below)`` it starts at: from the
        measurement deviations to the commands, ``x+ = A x + B y``, ``u = C x + D y``."""
        from towcable.symbolic.plane import STATES

        d, k = self.design, self.gain
        nx, ts = d.nx, d.sample_time
        m = k.shape[0]
        rates = d.scales["input_rates"] is not None
        c = self.tip_row
        e = estimate_rows(STATES, steady_tip)  # (5, measurements)
        k_x, k_z, k_r = k[:, :5], k[:, nx], k[:, nx + 1]
        lagged = d.lag > 0  # the lagged speed is state 5; the thrust, if any, the last
        k_lag = k[:, 5] if lagged else np.zeros(m)
        c_lag = c[0, 5] if lagged else 0.0
        below = np.zeros(len(MEASUREMENTS))
        below[MEASUREMENTS.index("tip_below")] = 1.0
        speed = np.zeros(len(MEASUREMENTS))
        speed[MEASUREMENTS.index("speed")] = 1.0
        outputs = self.input_names
        # controller states: z, the offset o, the lagged speed, the thrust estimate (the
        # engine's lag run on the thrust it commands), the last command
        integral = d.scales["integral"] is not None  # else the integral is not fed back
        names = ["tip_below_error_integral"] if integral else []
        if self.offset_time is not None:
            names.append("reference_offset")
        if lagged:
            names.append("lagged_speed")
        if d.flies_aircraft:
            names.append("thrust_estimate")
        if rates:
            names += [f"last_{name}" for name in outputs]
        idx = {name: i for i, name in enumerate(names)}
        n_c = len(names)
        # the reference deviation r = -dy_below + c (E dy + e_lag lag + e_T T) - o
        r_y = -below + c[0, :5] @ e
        # u = -k_x E dy - k_lag lag - k_T T - k_z z - k_r r - k_u u_prev
        cc = np.zeros((m, n_c))
        dd = -k_x @ e - np.outer(k_r, r_y)
        if integral:
            cc[:, idx["tip_below_error_integral"]] = -k_z
        if "reference_offset" in idx:
            cc[:, idx["reference_offset"]] = k_r
        if lagged:
            cc[:, idx["lagged_speed"]] = -k_lag - k_r * c_lag
        if d.flies_aircraft:
            cc[:, idx["thrust_estimate"]] = -k[:, nx - 1] - k_r * c[0, nx - 1]
        if rates:
            cols = [idx[f"last_{name}"] for name in outputs]
            cc[:, cols] = -k[:, nx + 2:]
        aa = np.zeros((n_c, n_c))
        bb = np.zeros((n_c, len(MEASUREMENTS)))
        if integral:
            i = idx["tip_below_error_integral"]
            aa[i, i], bb[i] = 1.0, ts * below
        if "reference_offset" in idx:
            j = idx["reference_offset"]
            aa[j, j], bb[j] = 1.0, ts * below / float(self.offset_time or 1.0)
        if lagged:
            j = idx["lagged_speed"]
            aa[j, j], bb[j] = 1.0 - ts / d.lag, ts / d.lag * speed
        if d.flies_aircraft:  # T+ = a T + (1 - a) u_T
            j, row = idx["thrust_estimate"], outputs.index("thrust")
            a = math.exp(-ts / d.thrust_lag)
            aa[j], bb[j] = (1.0 - a) * cc[row], (1.0 - a) * dd[row]
            aa[j, j] += a
        if rates:
            aa[cols], bb[cols] = cc, dd
        return ControllerStateSpace(aa, bb, cc, dd, ts, MEASUREMENTS, outputs, tuple(names))


def mpc_equivalent(design: MPCDesign, linear: LinearModel, offset_time: float | None
                   ) -> MPCEquivalent:
    """The unconstrained equivalent of ``design`` (``linear``: its design model's
    linearisation at the same steady tow)."""
    jacobians = _jacobians(design)
    return MPCEquivalent(design, linear, unconstrained_gain(design, jacobians), offset_time,
                         jacobians[2])
