"""The tip-height control study: each design flown on its own model (the prediction) and
on the multi-link cable (the truth), with the step metrics of each run."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.control.closed_loop import simulate_closed_loop
from towcable.control.lqr import Design, controller_for, design_for
from towcable.control.observer import ObservedDesign
from towcable.control.robust import RobustDesign
from towcable.simulation.result import Result

if TYPE_CHECKING:
    from towcable.analysis.certificate_envelope import CertificateEnvelope
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]
SETTLE_BAND = 2.0  # m


def metrics(result: Result, reference: FloatArray, step: float, step_time: float,
            truth: bool) -> dict[str, Any]:
    """Final error, overshoot past the target, settling time (|error| < 2 m from then on),
    the RMS tip-height error from the step on (in turbulence: the gust regulation), and
    for the truth the top tension range."""
    if "tip_below" not in result.outputs:  # failed before its first sample
        return {"success": result.success, "message": result.message}
    error = result.tip_below - reference
    after = result.t >= step_time
    beyond = np.sign(step) * error[after] if step else np.abs(error[after])
    outside = np.flatnonzero(np.abs(error) >= SETTLE_BAND)
    settled: float | None
    if outside.size == 0:
        settled = 0.0
    elif outside[-1] == error.size - 1:
        settled = None  # still outside the band at the end
    else:
        settled = float(result.t[outside[-1] + 1] - step_time)
    out: dict[str, Any] = {
        "success": result.success, "message": result.message,
        "final_error_m": float(abs(error[-1])),
        "max_overshoot_m": float(max(0.0, beyond.max(initial=0.0))),
        "settling_time_s": settled,
        "tip_below_rms_error_m": float(np.sqrt(np.mean(error[after] ** 2)))
        if after.any() else math.nan,
        "max_reel_rate_m_s": float(np.max(np.abs(result["reel_rate"]))),
    }
    if truth and "top_tension" in result.outputs:
        out["max_top_tension_N"] = float(np.max(result["top_tension"]))
        out["min_top_tension_N"] = float(np.min(result["top_tension"]))
        out["top_tension_range_N"] = out["max_top_tension_N"] - out["min_top_tension_N"]
    return out


@dataclass(frozen=True)
class ControlStudy:
    """Each design flown on its own model (prediction) and on the multi-link model."""

    case: Case
    designs: dict[str, Design]
    runs: dict[str, dict[str, Result]]  # design -> "predicted" / "truth" -> result
    references: dict[str, dict[str, FloatArray]]
    #: an MPC's solve statistics per design and run (empty for the LQR)
    solves: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    #: per design: its controller's state space and its certificate on the cable (an
    #: MPC's: those of its unconstrained equivalent)
    #: (:func:`towcable.control.certificate.certify`)
    certificates: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: each linear design's certificate over speed x length (``--envelope``), or None
    envelope: CertificateEnvelope | None = None

    def summary(self) -> dict[str, Any]:
        """Each design's gains or solve times and its metrics, predicted and on the truth."""
        c = self.case.control
        gusts = self.case.environment.turbulence
        out: dict[str, Any] = {"task": c.model_dump(mode="json"),
                               "turbulence": None if gusts is None
                               else gusts.model_dump(mode="json"), "designs": {}}
        for name, design_ in self.designs.items():
            block: dict[str, Any] = {"controller": c.controller}
            if isinstance(design_, Design | ObservedDesign | RobustDesign):
                block.update({"gains": design_.gains(), "closed_loop_poles_abs_max":
                              float(np.abs(design_.closed_loop_poles).max()),
                              **self.certificates.get(name, {})})
            else:  # an MPC: its solves on the truth, each run's in its own block
                truth = self.solves[name]["truth"]
                block.update({k: truth[k] for k in ("solve_time_median_s",
                                                    "solve_time_max_s", "failed_solves")})
                block["design_model_start_tension_N"] = design_.start_tension
                block.update(self.certificates.get(name, {}))
            for kind in ("predicted", "truth"):
                block[kind] = metrics(self.runs[name][kind], self.references[name][kind],
                                      c.tip_below_step, c.step_time, kind == "truth")
                block[kind].update(self.solves.get(name, {}).get(kind, {}))
            out["designs"][name] = block
        if self.envelope is not None:
            out["envelope"] = self.envelope.to_dict()
        return out


def run_study(case: Case, calibration: Calibration | None = None,
              reduce: int | None = None,
              envelope: tuple[Sequence[float] | None, Sequence[float] | None] | None = None
              ) -> ControlStudy:
    """Design on ``improved`` (on ``calibrated``, the speed-scheduled model, when
    ``calibration`` is given) and on ``single`` (and with ``reduce``, on the cable
    reduced to that many states, with a Kalman filter of its balanced states: LQR only);
    fly each on itself and on the truth.  The study's keys are those model names.  With
    ``envelope = (speeds, lengths)`` (None: the default axis), each linear design's
    certificate is mapped over that grid
    (:func:`~towcable.analysis.certificate_envelope.certificate_envelope`)."""
    case.require_plane("the control study")
    from towcable.control.state_space import in_the_air, scheduled_state_space
    from towcable.registry import make_system

    c = case.control
    designs: dict[str, Any] = {}
    runs: dict[str, dict[str, Result]] = {}
    references: dict[str, dict[str, FloatArray]] = {}
    solves: dict[str, dict[str, dict[str, Any]]] = {}
    first = "improved" if calibration is None else "calibrated"
    reduced = None
    if reduce is not None:
        from towcable.case.errors import InputError
        from towcable.control.linearize import linearize
        from towcable.control.observer import observed_design
        from towcable.control.reduction import reduce as truncate

        if c.controller != "lqr":
            raise InputError("control --reduce: the reduced cable is designed on by the "
                             "LQR (with its Kalman filter); [control] controller = "
                             f"{c.controller!r}")
        reduced = truncate(linearize(case, "multi"), reduce)
    for name in (first, "single", *(("reduced",) if reduced is not None else ())):
        base = "single" if name == "single" else "improved"
        used = calibration if name == "calibrated" else None
        own: Any
        if reduced is not None and name == "reduced":
            designs[name] = observed_design(case, reduced)
            own = in_the_air(case, reduced, "reduced")
        else:
            designs[name] = design_for(case, base, used)
            own = (scheduled_state_space(case, calibration) if name == "calibrated"
                   else make_system(case, base))
        runs[name], references[name], solves[name] = {}, {}, {}
        truth: Any = make_system(case, "multi")
        fly: Any = simulate_closed_loop
        if "thrust" in c.inputs:  # the aircraft flown as a plant under the thrust command
            own, truth, fly = _aircraft_plants(case, base, used, name)
        for kind, system in (("predicted", own), ("truth", truth)):
            controller = controller_for(case, designs[name])
            result = fly(system, controller, c.duration, c.sample_time, c.limits)
            runs[name][kind] = result
            references[name][kind] = np.array([controller.reference(t) for t in result.t])
            solves[name][kind] = controller.statistics()
    from towcable.control.certificate import certify
    from towcable.control.linearize import linearize as plane

    linear = dict(designs)
    if c.controller == "mpc":  # certified by their unconstrained equivalents
        from towcable.control.mpc_linear import mpc_equivalent

        linear = {name: mpc_equivalent(d, plane(case, "single" if name == "single"
                                                else "improved",
                                                calibration=calibration
                                                if name == "calibrated" else None,
                                                aircraft="thrust" in c.inputs),
                                       c.mpc.offset_time or None)
                  for name, d in designs.items()}
    # a thrust design's loop closes on the cable with the aircraft in it
    cable = plane(case, "multi", aircraft="thrust" in c.inputs)
    certificates = {name: certify(d, cable) for name, d in linear.items()}
    mapped = None
    if envelope is not None:
        from towcable.analysis.certificate_envelope import certificate_envelope

        mapped = certificate_envelope(case, linear, *envelope)
    return ControlStudy(case, designs, runs, references, solves, certificates, mapped)


def _aircraft_plants(case: Case, base: str, calibration: Calibration | None, name: str
                     ) -> tuple[Any, Any, Any]:
    """``(own, truth, fly)``: the design model and the cable with the aircraft as plants,
    and :func:`~towcable.control.aircraft_loop.fly_aircraft` within the aircraft's thrust
    range."""
    from towcable.control.aircraft_loop import fly_aircraft
    from towcable.control.aircraft_tow import AircraftTow

    assert case.aircraft is not None
    bounds = case.aircraft.thrust

    def fly(system: Any, controller: Any, duration: float, sample_time: float,
            limits: Any) -> Result:
        return fly_aircraft(system, controller, duration, sample_time, bounds, limits)

    return (AircraftTow(case, base, calibration, name=name), AircraftTow(case, "multi"),
            fly)
