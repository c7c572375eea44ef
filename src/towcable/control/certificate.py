"""A certificate for every tip-height design, before it flies.

Each LQR of :mod:`towcable.control.lqr` (and the reduced model's, with its Kalman filter:
:mod:`towcable.control.observer`) is, about the steady tow it starts in, a discrete linear
controller from the measurements it reads to the commands it gives
(:func:`controller_state_space`).  The plants it is closed on are the design model and
the cable, each sampled with a zero-order hold at the controller's sample time, from the
commands it uses to the same measurements (:func:`measured_plant`; a measurement at a
sample sees the command held over the sample before it, so the held command is a state).

:func:`certify` gives

* ``b``: the loop's generalised stability margin on the design model
  (:func:`towcable.control.margins.stability_margin`);
* ``nu_gap``: the design model's distance to the cable (:func:`towcable.control.gap.nu_gap`);
* ``certified = b > nu_gap``: then the controller stabilises every plant within the gap of
  the design model, the cable's linearisation among them;
* the closed-loop poles with the cable (the loop closed on the cable's sampled model),
  and the gain, phase and delay margins of the loop broken at the plant input on the
  cable (python-control's ``stability_margins``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.control.frequency import minimal_states
from towcable.control.gap import nu_gap
from towcable.control.linear_model import LinearModel
from towcable.control.lqr import Design, zero_order_hold
from towcable.control.margins import (
    SampledPlant,
    closed_loop_matrix,
    sampled_axis,
    stability_margin,
)

FloatArray = NDArray[np.float64]

#: What a tip-height controller reads, in this order (deviations from the steady tow).
MEASUREMENTS = ("tip_behind", "tip_below", "tip_behind_rate", "tip_below_rate",
                "cable_length", "reel_rate", "speed")


@dataclass(frozen=True)
class ControllerStateSpace:
    """``x+ = A x + B y``, ``u = C x + D y`` every ``dt`` seconds: the measurement
    deviations ``y`` (:attr:`inputs`) to the commands ``u`` (:attr:`outputs`)."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    dt: float
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    states: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """``summary.json``'s ``controller_state_space``."""
        return {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
                "D": self.D.tolist(), "dt_s": self.dt, "inputs": list(self.inputs),
                "outputs": list(self.outputs), "states": list(self.states),
                "convention": "u = C x + D y, x+ = A x + B y; y and u are deviations from "
                              "the steady tow"}

    def sampled(self) -> SampledPlant:
        """The controller as a :class:`~towcable.control.margins.SampledPlant`."""
        return SampledPlant(self.A, self.B, self.C, self.D, self.dt)


def measurement_rows(lm: LinearModel) -> tuple[FloatArray, FloatArray]:
    """``(C, D)`` of :data:`MEASUREMENTS` on ``lm``'s states and inputs: the tip and
    deployed length from its outputs, the tip rates ``C_tip (A x + B u)``, the reel rate
    and the speed from its states (a simple model's length rate over its ``1 + p2``)."""
    def state_row(name: str, factor: float = 1.0) -> FloatArray:
        row = np.zeros(lm.A.shape[0])
        row[lm.states.index(name)] = factor
        return row

    tip = lm.C[[lm.outputs.index("tip_behind"), lm.outputs.index("tip_below")]]
    length = lm.C[lm.outputs.index("cable_length")]
    if "reel_rate" in lm.states:
        reel = state_row("reel_rate")
    else:  # model_length_rate = (1 + p2) x reel rate
        scale = lm.operating_point.state[lm.states.index("model_length")] \
            / lm.operating_point.cable_length
        reel = state_row("model_length_rate", 1.0 / scale)
    c = np.vstack([tip, tip @ lm.A, length, reel, state_row("speed")])
    d = np.vstack([np.zeros((2, lm.B.shape[1])), tip @ lm.B,
                   np.zeros((3, lm.B.shape[1]))])
    return c, d


def measurement_dict(lm: LinearModel) -> dict[str, Any]:
    """``linearize --json``'s ``measurements``: the rows of :data:`MEASUREMENTS` on the
    model's states and inputs (``y = C x + D u``, deviations), named as the controllers
    name their inputs."""
    c, d = measurement_rows(lm)
    return {"outputs": list(MEASUREMENTS), "C": c.tolist(), "D": d.tolist(),
            "sampling": "a controller at dt reads y at each sample with the command held "
                        "over the sample before it: zero-order hold of (A, B), the held "
                        "command a state feeding D"}


def measured_plant(lm: LinearModel, inputs: tuple[int, ...], dt: float,
                   reads: tuple[str, ...] = MEASUREMENTS) -> SampledPlant:
    """``lm`` from the commands ``inputs`` (indices) to the measurements ``reads`` (of
    :data:`MEASUREMENTS`, all by default), the states the commands reach and the
    measurements see, sampled with a zero-order hold; the command held over the last
    sample is a state (it feeds the measured rates)."""
    c, d = measurement_rows(lm)
    rows = [MEASUREMENTS.index(r) for r in reads]
    c, d = c[rows], d[rows]
    b = lm.B[:, list(inputs)]
    d = d[:, list(inputs)]
    keep = minimal_states(lm.A, b, c)
    a_d, b_d = zero_order_hold(lm.A[np.ix_(keep, keep)], b[keep], dt)
    m, n = len(inputs), keep.size
    # x+ = A_d x + B_d u_k, h+ = u_k (the command held), y_k = C x_k + D h_k
    a_full = np.block([[a_d, np.zeros((n, m))], [np.zeros((m, n)), np.zeros((m, m))]])
    b_full = np.vstack([b_d, np.eye(m)])
    c_full = np.hstack([c[:, keep], d])
    return SampledPlant(a_full, b_full, c_full, np.zeros((c.shape[0], m)), dt)


def estimate_rows(states: tuple[str, ...], steady_tip: tuple[float, float],
                  length_scale: float = 1.0) -> FloatArray:
    """A simple model's state estimate per measurement deviation, one row per state name
    (:class:`~towcable.control.lqr.TipHeightLQR`'s estimate, the MPC's too), about the
    steady tip ``(behind, below)`` the loop starts in; ``length_scale`` is the model's
    ``1 + p2`` for its ``model_length`` states."""
    behind, below = steady_tip
    r2 = behind**2 + below**2
    index = {name: k for k, name in enumerate(MEASUREMENTS)}

    def row(**weights: float) -> FloatArray:
        out = np.zeros(len(MEASUREMENTS))
        for name, weight in weights.items():
            out[index[name]] = weight
        return out

    s = length_scale
    rows = {"speed": row(speed=1.0), "lagged_speed": row(speed=1.0),
            "model_length": row(cable_length=s), "model_length_rate": row(reel_rate=s),
            "cable_length": row(cable_length=1.0), "reel_rate": row(reel_rate=1.0),
            # theta = atan2(behind, below) and its rate, linearised at the steady tip
            "theta": row(tip_behind=below / r2, tip_below=-behind / r2),
            "theta_rate": row(tip_behind_rate=below / r2, tip_below_rate=-behind / r2)}
    return np.array([rows[name] for name in states])


def _estimate_rows(design: Design, steady_tip: tuple[float, float]) -> FloatArray:
    """The LQR's state estimate (its kept states) per measurement deviation."""
    return estimate_rows(tuple(design.linear.states[k] for k in design.keep), steady_tip,
                         design.length_scale)


def controller_state_space(design: Any, steady_tip: tuple[float, float]
                           ) -> ControllerStateSpace:
    """The design's controller about the steady tip it starts at (module docstring):
    the error integral a state (the rectangle rule), and for a reduced model's design
    the Kalman filter's balanced states too (current form: corrected by the measurement,
    then the LQR, then the prediction with the command)."""
    from towcable.control.observer import ObservedDesign

    observed = design if isinstance(design, ObservedDesign) else None
    lqr: Design = design.lqr if observed is not None else design
    ts = lqr.sample_time
    names = tuple(lqr.linear.inputs[j] for j in lqr.inputs)
    below = MEASUREMENTS.index("tip_below")
    k_x, k_q = lqr.gain[:, :-1], lqr.gain[:, -1:]
    if observed is None and "thrust" in lqr.linear.inputs:
        return _thrust_state_space(lqr, steady_tip)
    if observed is None:
        d = -k_x @ _estimate_rows(lqr, steady_tip)
        return ControllerStateSpace(np.eye(1), ts * np.eye(len(MEASUREMENTS))[[below]],
                                    -k_q, d, ts, MEASUREMENTS, names,
                                    ("tip_below_error_integral",))
    # the reduced design: kept states = balanced (from the filter) and integrators
    lm = lqr.linear
    kept = [lm.states[k] for k in lqr.keep]
    z_cols = [kept.index(lm.states[k]) for k in observed.balanced if lm.states[k] in kept]
    i_cols = [kept.index(lm.states[k]) for k in observed.integrators if lm.states[k] in kept]
    index = {name: k for k, name in enumerate(MEASUREMENTS)}
    pick = np.zeros((len(observed.integrators), len(MEASUREMENTS)))
    for r, k in enumerate(observed.integrators):
        pick[r, index[lm.states[k]]] = 1.0
    tip = np.zeros((2, len(MEASUREMENTS)))
    tip[0, 0] = tip[1, 1] = 1.0
    nz = observed.balanced.size
    gain = observed.gain
    # corrected z_c = (I - L C_z) z + L (y_tip - C_i dx_i)
    z_from_z = np.eye(nz) - gain @ observed.c_z
    z_from_y = gain @ (tip - observed.c_i @ pick)
    integ_kept = [k for k in observed.integrators if lm.states[k] in kept]
    k_z = k_x[:, z_cols]
    k_i = k_x[:, i_cols]
    pick_kept = pick[[list(observed.integrators).index(k) for k in integ_kept]]
    # u = -K_z z_c - K_i dx_i - K_q q
    c = np.hstack([-k_z @ z_from_z, -k_q])
    d = -k_z @ z_from_y - k_i @ pick_kept
    # z+ = a_d z_c + b_d u, q+ = q + T y_below
    b_used = observed.b_d[:, list(lqr.inputs)]
    a = np.block([[observed.a_d @ z_from_z + b_used @ c[:, :nz], b_used @ c[:, nz:]],
                  [np.zeros((1, nz)), np.eye(1)]])
    b = np.vstack([observed.a_d @ z_from_y + b_used @ d,
                   ts * np.eye(len(MEASUREMENTS))[[below]]])
    return ControllerStateSpace(a, b, c, d, ts, MEASUREMENTS, names,
                                (*(f"filter_{lm.states[k]}" for k in observed.balanced),
                                 "tip_below_error_integral"))


def _thrust_state_space(lqr: Design, steady_tip: tuple[float, float]
                        ) -> ControllerStateSpace:
    """A thrust design's controller (:class:`~towcable.control.lqr.TipHeightLQR`): its
    states are the error integral and its estimate of the thrust's change, the engine's
    lag run on the thrust it commands, ``T+ = a T + (1 - a) u_T`` with ``a = exp(-T_s /
    tau)``; the rest of its state estimate comes from the measurement."""
    lm = lqr.linear
    ts = lqr.sample_time
    names = tuple(lm.inputs[j] for j in lqr.inputs)
    kept = [lm.states[k] for k in lqr.keep]
    column = kept.index("thrust")
    measured = [k for k in range(len(kept)) if k != column]
    rows = estimate_rows(tuple(kept[k] for k in measured), steady_tip, lqr.length_scale)
    k_x, k_q = lqr.gain[:, :-1], lqr.gain[:, -1:]
    k_t = k_x[:, [column]]
    # u = -K_m E y - K_T T - K_q q
    c = np.hstack([-k_q, -k_t])
    d = -k_x[:, measured] @ rows
    row = names.index("thrust")
    rate = lm.A[lm.states.index("thrust"), lm.states.index("thrust")]  # -1 / tau
    a = math.exp(rate * ts)
    below = MEASUREMENTS.index("tip_below")
    a_c = np.array([[1.0, 0.0], [(1.0 - a) * c[row, 0], a + (1.0 - a) * c[row, 1]]])
    b_c = np.vstack([ts * np.eye(len(MEASUREMENTS))[[below]], (1.0 - a) * d[[row]]])
    return ControllerStateSpace(a_c, b_c, c, d, ts, MEASUREMENTS, names,
                                ("tip_below_error_integral", "thrust_estimate"))


def robust_state_space(design: Any) -> ControllerStateSpace:
    """A :class:`~towcable.control.robust.RobustDesign`'s controller on every one of
    :data:`MEASUREMENTS` (zero columns for those it does not read)."""
    from towcable.control.robust import COMMAND, READS

    k = design.controller
    cols = [MEASUREMENTS.index(r) for r in READS]
    b = np.zeros((k.A.shape[0], len(MEASUREMENTS)))
    d = np.zeros((k.C.shape[0], len(MEASUREMENTS)))
    b[:, cols], d[:, cols] = k.B, k.D
    states = ("tip_below_error_integral",
              *(f"loop_shaping_{j}" for j in range(k.A.shape[0] - 1)))
    return ControllerStateSpace(k.A, b, k.C, d, k.dt, MEASUREMENTS, (COMMAND,), states)


@dataclass(frozen=True)
class Loop:
    """A design's loop as its certificate reads it (sampled, positive feedback)."""

    controller: ControllerStateSpace  # K: MEASUREMENTS -> commands, the one flown
    core: SampledPlant  # the controller b(P, K) is taken with (K_inf for a robust design)
    own: SampledPlant  # the design model, as the margin and the gap see it
    truth: SampledPlant  # the cable, the same way
    on_cable: SampledPlant  # the cable from the commands to MEASUREMENTS
    plant: str  # which plants ``own`` and ``truth`` are


def loop_on(design: Any, cable: LinearModel) -> Loop:
    """The :class:`Loop` of ``design`` closed on the cable's linearisation ``cable``.

    An LQR's margin and gap are those of the plants from its commands to every one of
    :data:`MEASUREMENTS`, its controller taken about the cable's steady tip (where it
    starts); a robust design's are those of its shaped plants ``W2 P W1`` from the reel to
    what it reads (:mod:`towcable.control.robust`), whose controller is ``K_inf``:
    ``K = W1 K_inf W2`` stabilises the cable when ``K_inf`` stabilises its shaped plant;
    an MPC's, those of its unconstrained equivalent
    (:class:`~towcable.control.mpc_linear.MPCEquivalent`) as an LQR's."""
    from towcable.control.mpc_linear import MPCEquivalent
    from towcable.control.observer import ObservedDesign
    from towcable.control.robust import READS, RobustDesign

    cable_tip = (cable.operating_point.tip_behind, cable.operating_point.tip_below)
    if isinstance(design, MPCEquivalent):
        ts, inputs = design.sample_time, design.inputs
        on_cable = measured_plant(cable, inputs, ts)
        controller = design.state_space(cable_tip)
        return Loop(controller, controller.sampled(), measured_plant(design.linear, inputs,
                                                                     ts),
                    on_cable, on_cable, "measured, the MPC's unconstrained equivalent: the "
                    "commands to " + ", ".join(MEASUREMENTS))
    if isinstance(design, RobustDesign):
        ts, inputs = design.sample_time, design.inputs
        return Loop(robust_state_space(design), design.core, design.shaped(design.linear),
                    design.shaped(cable), measured_plant(cable, inputs, ts),
                    "shaped: W2 P W1 from the reel command to " + ", ".join(READS))
    lqr: Design = design.lqr if isinstance(design, ObservedDesign) else design
    ts, inputs = lqr.sample_time, lqr.inputs
    controller = controller_state_space(design, cable_tip)
    on_cable = measured_plant(cable, inputs, ts)
    return Loop(controller, controller.sampled(), measured_plant(lqr.linear, inputs, ts),
                on_cable, on_cable, "measured: the commands to " + ", ".join(MEASUREMENTS))


def design_margin(loop: Loop) -> float:
    """``b(P, K)`` of the loop on its design model."""
    return stability_margin(loop.own, loop.core, sampled_axis(loop.controller.dt),
                            discrete=True)


def certificate_at(loop: Loop, margin: float) -> dict[str, Any]:
    """The certificate's verdict with the design's margin ``margin``: the gap to the
    cable, ``certified``, and the loop's poles on the cable."""
    gap = nu_gap(loop.own, loop.truth)
    poles = np.linalg.eigvals(closed_loop_matrix(loop.on_cable, loop.controller.sampled()))
    return {"plant": loop.plant, "stability_margin": margin, "nu_gap": gap.value,
            "nu_gap_winding_condition": gap.winding_condition,
            "certified": bool(margin > gap.value),
            "stable_on_cable": bool(np.all(np.abs(poles) < 1.0)),
            "closed_loop_poles_on_cable": [[float(p.real), float(p.imag)] for p in poles],
            "largest_pole_modulus_on_cable": float(np.max(np.abs(poles)))}


def certify(design: Any, cable: LinearModel) -> dict[str, Any]:
    """The design's certificate (module docstring, :func:`loop_on`) against the cable's
    linearisation ``cable`` at the same steady tow, with the loop's margins on the cable;
    and its controller's state space."""
    loop = loop_on(design, cable)
    certificate = certificate_at(loop, design_margin(loop))
    gm, pm, delay = loop_margins(loop.controller.sampled(), loop.on_cable)
    certificate.update({"gain_margin": gm, "phase_margin_deg": pm, "delay_margin_s": delay})
    return {"controller_state_space": loop.controller.to_dict(), "certificate": certificate}


#: Frequencies of the loop's response for its margins, per decade (from 1e-4 rad/s to
#: just below the Nyquist frequency).
MARGIN_POINTS_PER_DECADE = 1000


def loop_margins(controller: SampledPlant, plant: SampledPlant
                 ) -> tuple[float | None, float | None, float | None]:
    """``(gain margin, phase margin [deg], delay margin [s])`` of the sampled loop
    ``u = K y`` broken at the plant's (single) input, the worst over every crossing:

    * the gain margin is the factor on the loop gain, at a phase crossover, nearest 1 in
      ratio (below 1 for a conditionally stable loop: the gain may fall that far);
    * the phase margin is the smallest over the gain crossovers, and the delay margin
      the smallest ``PM_i / omega_i``.

    From the loop's response on a dense grid (python-control's ``stability_margins`` on
    an ``frd``; its polynomial method is not accurate for loops of tens of states).
    ``None`` where there is no crossing."""
    import control

    dt = plant.dt
    loop = -(control.ss(controller.A, controller.B, controller.C, controller.D, dt)
             * control.ss(plant.A, plant.B, plant.C, plant.D, dt))
    top = 0.999 * math.pi / dt
    omega = np.geomspace(1e-4, top, int(MARGIN_POINTS_PER_DECADE * math.log10(top / 1e-4)))
    gm, pm, _, _, w_gain, _ = control.stability_margins(control.frd(loop, omega),
                                                          returnall=True)
    gm, pm, w_gain = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (gm, pm, w_gain))
    gm = gm[np.isfinite(gm) & (gm > 0)]
    keep = np.isfinite(pm) & (w_gain > 0)
    pm, w_gain = pm[keep], w_gain[keep]
    gain = float(gm[np.argmin(np.abs(np.log(gm)))]) if gm.size else None
    phase = float(pm.min()) if pm.size else None
    positive = pm > 0
    delay = float(np.min(np.radians(pm[positive]) / w_gain[positive])) \
        if positive.any() else None
    return gain, phase, delay
