"""How far each simple model can be trusted, in frequency (docs/fidelity.md).

Every model is linearised exactly at the case's steady state (the straight tow, or the
steady orbit in the turning frame), and each one's frequency response from every input
(control inputs and gusts, :mod:`towcable.control.frequency`) to every output is set
beside the cable's (``multi``, the truth) on a log grid from 1e-3 rad/s to ten times the
cable's third mode.  For each simple model and channel:

* the relative error ``|G - G_multi| / |G_multi|`` at each frequency, its largest value
  up to the bandwidth (default: the cable's first mode, its swing) and the band
  ``[1e-3, omega_10]`` over which it stays within 10 %;
* Vinnicombe's nu-gap to the cable (:mod:`towcable.control.gap`), each channel alone
  and over the control inputs to the tip outputs together (MIMO), with the winding
  condition checked.

Models: ``single``, ``improved`` (on a circle the turn-matched pendulum, which may not
exist: then it is listed as unavailable with the reason), ``calibrated`` (with a
calibration), ``reduced`` (the cable truncated to ``reduce`` balanced states,
:mod:`towcable.control.reduction`) and ``multi``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import CalibrationError, InputError, OperatingPointError
from towcable.case.names import REDUCED
from towcable.control.frequency import Channel, channel, integrator_states
from towcable.control.gap import NuGap, nu_gap
from towcable.control.linear_model import LinearModel

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

TRUTH = "multi"
#: The lowest frequency of the grid [rad/s].
LOWEST = 1e-3
#: The grid reaches this many times the cable's third mode.
TOP_FACTOR = 10.0
#: Grid points (log-spaced).
POINTS = 400
#: The relative error a band is measured at.
BAND_ERROR = 0.1


def channels_of(circle: bool) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """``(control inputs, gust inputs, outputs)`` of a plane or a circle case."""
    if circle:
        return (("aircraft_acceleration", "reel_acceleration", "turn_rate"),
                ("gust_u", "gust_v", "gust_w"),
                ("tip_behind", "tip_below", "tip_lateral", "top_tension"))
    return (("aircraft_acceleration", "reel_acceleration"), ("gust_u", "gust_w"),
            ("tip_behind", "tip_below", "top_tension"))


def tip_outputs(circle: bool) -> tuple[str, ...]:
    """The tip outputs of the MIMO gap."""
    return ("tip_behind", "tip_below", "tip_lateral") if circle else ("tip_behind",
                                                                       "tip_below")


def cable_modes_rad_s(lm: LinearModel) -> FloatArray:
    """``|lambda|`` [rad/s] of the cable's oscillatory modes (one per pair), ascending
    (the input integrators left out)."""
    integ = integrator_states(lm.A)
    ev = np.linalg.eigvals(lm.A[np.ix_(~integ, ~integ)])
    osc = ev[ev.imag > 1e-9 * np.maximum(np.abs(ev), 1.0)]
    return np.sort(np.abs(osc))


@dataclass(frozen=True)
class ModelFidelity:
    """One model's responses and, for a simple model, its distance to the cable."""

    model: str
    linear: LinearModel
    response: ComplexArray  # (frequencies, outputs, inputs)
    relative_error: FloatArray | None = None  # same shape
    max_error_in_band: FloatArray | None = None  # (outputs, inputs)
    band_within: FloatArray | None = None  # (outputs, inputs) [rad/s]; 0: not at 1e-3
    nu_gap: dict[tuple[str, str], NuGap] = field(default_factory=dict)  # (input, output)
    nu_gap_mimo: NuGap | None = None


@dataclass(frozen=True)
class Fidelity:
    """The fidelity of every model of one case at its steady state (module docstring)."""

    frequency: FloatArray  # [rad/s]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    mimo_inputs: tuple[str, ...]
    mimo_outputs: tuple[str, ...]
    models: dict[str, ModelFidelity]
    bandwidth: float  # [rad/s]
    cable_modes: FloatArray  # [rad/s], the first three
    scale: dict[str, float]
    unavailable: dict[str, str]
    speed: float
    cable_length: float
    turn_radius: float | None

    def simple_models(self) -> list[str]:
        """The models compared with the cable."""
        return [m for m in self.models if m != TRUTH]

    def to_dict(self) -> dict[str, Any]:
        """``fidelity.json`` (docs/outputs.md)."""
        def per_channel(get: Any) -> dict[str, Any]:
            return {m: {i: {o: get(m, i, o) for o in self.outputs} for i in self.inputs}
                    for m in self.models if get(m, self.inputs[0], self.outputs[0])
                    is not _SKIP}

        ii = {name: k for k, name in enumerate(self.inputs)}
        oo = {name: k for k, name in enumerate(self.outputs)}

        def response(m: str, i: str, o: str) -> Any:
            g = self.models[m].response[:, oo[o], ii[i]]
            return {"re": g.real.tolist(), "im": g.imag.tolist()}

        def rel(m: str, i: str, o: str) -> Any:
            e = self.models[m].relative_error
            return _SKIP if e is None else e[:, oo[o], ii[i]].tolist()

        def worst(m: str, i: str, o: str) -> Any:
            e = self.models[m].max_error_in_band
            return _SKIP if e is None else float(e[oo[o], ii[i]])

        def band(m: str, i: str, o: str) -> Any:
            e = self.models[m].band_within
            return _SKIP if e is None else float(e[oo[o], ii[i]])

        def gap(m: str, i: str, o: str) -> Any:
            g = self.models[m].nu_gap
            return _SKIP if not g else g[(i, o)].to_dict()

        return {
            "speed_m_s": self.speed, "cable_length_m": self.cable_length,
            **({"turn_radius_m": self.turn_radius} if self.turn_radius is not None else {}),
            "models": list(self.models), "unavailable": dict(self.unavailable),
            "inputs": list(self.inputs), "outputs": list(self.outputs),
            "scale": dict(self.scale), "bandwidth_rad_s": self.bandwidth,
            "cable_modes_rad_s": [float(w) for w in self.cable_modes],
            "frequency_rad_s": self.frequency.tolist(),
            "response": per_channel(response),
            "relative_error": per_channel(rel),
            "max_relative_error_in_band": per_channel(worst),
            "band_within_10_percent_rad_s": per_channel(band),
            "nu_gap": per_channel(gap),
            "mimo_inputs": list(self.mimo_inputs), "mimo_outputs": list(self.mimo_outputs),
            "nu_gap_mimo": {m: f.nu_gap_mimo.to_dict() for m, f in self.models.items()
                            if f.nu_gap_mimo is not None},
        }

    def gap_table(self) -> dict[str, dict[str, float]]:
        """``{model: {"input->output": nu-gap, ..., "mimo": ...}}`` (the CLI's table)."""
        out: dict[str, dict[str, float]] = {}
        for m in self.simple_models():
            f = self.models[m]
            row = {f"{i}->{o}": g.value for (i, o), g in f.nu_gap.items()}
            if f.nu_gap_mimo is not None:
                row["mimo"] = f.nu_gap_mimo.value
            out[m] = row
        return out


_SKIP = object()


def linear_models(case: Case, calibration: Any = None, reduce: int | None = None,
                  scale: Mapping[str, float] | None = None
                  ) -> tuple[dict[str, LinearModel], dict[str, str]]:
    """Every model's linearisation at the case's steady state, and the reasons of those
    that have none (a circle with no turn-matched pendulum)."""
    from towcable.control.reduction import reduce as truncate
    from towcable.registry import linearize

    models: dict[str, LinearModel] = {}
    unavailable: dict[str, str] = {}
    truth = linearize(case, TRUTH)
    for name in ("single", "improved"):
        try:
            models[name] = linearize(case, name)
        except OperatingPointError as exc:
            unavailable[name] = str(exc)
    if calibration is not None:
        try:
            models["calibrated"] = linearize(case, "calibrated", calibration=calibration,
                                             gust_states=True)
        except CalibrationError as exc:  # its schedule does not reach this point
            unavailable["calibrated"] = str(exc)
    if reduce is not None:
        models[REDUCED] = truncate(truth, reduce, scale)
    models[TRUTH] = truth
    return models, unavailable


def fidelity(case: Case, calibration: Any = None, reduce: int | None = None,
             scale: Mapping[str, float] | None = None, bandwidth: float | None = None,
             models: dict[str, LinearModel] | None = None,
             unavailable: dict[str, str] | None = None, points: int = POINTS,
             band: Sequence[float] | None = None) -> Fidelity:
    """The fidelity of every model of ``case`` (module docstring).

    ``bandwidth`` [rad/s] bounds the largest relative error reported (default: the
    cable's first mode); ``band`` is the grid's ``(lowest, highest)`` frequency [rad/s]
    (default: 1e-3 to ten times the cable's third mode); ``scale`` divides outputs and
    multiplies inputs by their scales (SI without); ``models`` (with ``unavailable``)
    skips the linearisations.
    """
    scale = dict(scale or {})
    if band is not None and not (len(band) == 2 and all(math.isfinite(b) and b > 0
                                                        for b in band) and band[0] < band[1]):
        raise InputError(f"band = {list(band)}: must be two finite frequencies > 0 [rad/s], "
                         "the lower first (an empty or reversed band has no grid)")
    circle = case.tow.circling
    controls, gusts, outputs = channels_of(circle)
    inputs = controls + gusts
    for key, value in scale.items():
        if key not in inputs + outputs:
            raise InputError(f"scale: {key!r} is not a signal; allowed: "
                             f"{', '.join(inputs + outputs)}")
        if not (value > 0 and math.isfinite(value)):
            raise InputError(f"scale: {key} = {value}: must be a finite number > 0")
    if models is None:
        models, unavailable = linear_models(case, calibration, reduce, scale)
    truth = models[TRUTH]
    modes = cable_modes_rad_s(truth)
    if modes.size < 3:
        raise OperatingPointError(f"the cable has {modes.size} oscillatory modes; the "
                                  "frequency grid needs three (more elements)")
    lowest, top = (LOWEST, TOP_FACTOR * float(modes[2])) if band is None else (
        float(band[0]), float(band[1]))
    width = float(modes[0]) if bandwidth is None else float(bandwidth)
    if not (lowest < width <= top and math.isfinite(width)):
        raise InputError(f"bandwidth = {bandwidth if bandwidth is not None else width:g}: "
                         f"must lie above the grid's start {lowest:g} rad/s and at most "
                         f"its end {top:.4g} rad/s")
    omega = np.geomspace(lowest, top, points)
    s: ComplexArray = (1j * omega).astype(complex)
    truth_channels = {(i, o): channel(truth, (i,), (o,), scale) for i in inputs
                      for o in outputs}
    truth_response = _response(truth_channels, s, inputs, outputs)
    mimo_truth = channel(truth, controls, tip_outputs(circle), scale)
    out: dict[str, ModelFidelity] = {}
    within = omega <= width * (1.0 + 1e-12)
    for name, lm in models.items():
        if name == TRUTH:
            continue
        chans = {(i, o): channel(lm, (i,), (o,), scale) for i in inputs for o in outputs}
        g = _response(chans, s, inputs, outputs)
        error = np.abs(g - truth_response) / np.maximum(np.abs(truth_response), 1e-300)
        gaps = {key: nu_gap(chans[key], truth_channels[key], omega) for key in chans}
        mimo = nu_gap(channel(lm, controls, tip_outputs(circle), scale), mimo_truth, omega)
        out[name] = ModelFidelity(name, lm, g, error, error[within].max(axis=0),
                                  _band(omega, error), gaps, mimo)
    out[TRUTH] = ModelFidelity(TRUTH, truth, truth_response)
    return Fidelity(omega, inputs, outputs, controls, tip_outputs(circle), out, width,
                    modes[:3], scale, dict(unavailable or {}), truth.operating_point.speed,
                    truth.operating_point.cable_length, truth.turn_radius)


def _response(chans: dict[tuple[str, str], Channel], s: ComplexArray,
              inputs: tuple[str, ...], outputs: tuple[str, ...]) -> ComplexArray:
    g = np.empty((s.size, len(outputs), len(inputs)), dtype=complex)
    for (i, o), ch in chans.items():
        g[:, outputs.index(o), inputs.index(i)] = ch.at(s)[:, 0, 0]
    return g


def _band(omega: FloatArray, error: FloatArray) -> FloatArray:
    """The largest ``omega_10`` with the error within :data:`BAND_ERROR` on every grid
    point up to it, per channel (0 where the first point is already outside)."""
    bad = error > BAND_ERROR
    first_bad = np.where(bad.any(axis=0), bad.argmax(axis=0), omega.size)
    return np.where(first_bad > 0, omega[np.maximum(first_bad - 1, 0)], 0.0)
