"""The gust response of a linearised model in closed form: ``towcable gusts --method
spectral`` (docs/turbulence.md).

The model (the cable's linearisation, or a simple model's) meets the case's frozen field
at its gust points (every cable node and the aircraft, or the payload alone) as the
generator (:mod:`towcable.case.turbulence`) makes it, point for point:

* the field sits on planes ``dz`` apart; a point between planes reads the linear mix of
  its two planes' unit fields, rescaled to unit variance with their correlation, times
  the intensity interpolated to its height;
* each plane's unit field has, for every along-track wavenumber ``k`` up to the grid's
  cut, the cross-spectra of the isotropic field between heights ``dz`` apart
  (:func:`towcable.case.gust_box.line_cross_spectra`, the u-w cross terms included;
  below 2000 ft, where each component has its own scale length, without them);
* a point ``x`` ahead along the track meets the field ``x / V`` earlier, so two points'
  temporal cross-spectrum is ``Phi(omega / V, dz) exp(i omega (x_q - x_p) / V) / V``.

The output's two-sided spectrum is ``S_yy = sum_pq conj(H_p) S_pq H_q`` with ``H_p``
the point's gust response (:class:`~towcable.control.linear_model.Disturbance`) and
the variance its integral over frequency.  Straight tows only; a circle's field is met
along circles (a Monte Carlo covers it).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.control.frequency import whole
from towcable.control.linear_model import LinearModel

FloatArray = NDArray[np.float64]

#: Frequencies of the integral (log-spaced up to the grid's cut): the RMS is within
#: 2e-5 of 1500 points' on the gust table's first row.
POINTS = 600
#: The integral starts this far below the slowest scale's frequency ``V / L``.
LOW_FACTOR = 1e-4
#: The outputs whose RMS and PSD are reported.
OUTPUTS = ("tip_behind", "tip_below", "top_tension")


@dataclass(frozen=True)
class GustSpectrum:
    """A linear model's stationary response to the case's turbulence."""

    model: str
    rms: dict[str, float]  # per output, stationary [m, N]
    record_rms: dict[str, float]  # over records of ``record`` seconds about their mean
    record: float | None  # [s]
    frequency: FloatArray  # [Hz]
    psd: dict[str, FloatArray]  # one-sided [unit^2/Hz] per output
    seconds: float  # the computation's time

    def record_rms_error(self, output: str, seeds: int = 1) -> float:
        """The standard error of the RMS a Monte Carlo of ``seeds`` records measures
        [m, N], from this spectrum (Bartlett: a Gaussian record of ``T`` seconds has
        ``Var(var) = (2 pi / T) integral_0^inf S1^2 domega``, ``S1`` one-sided per
        rad/s), independent of the seeds' own scatter (which three seeds understate)."""
        if self.record is None:
            raise InputError("record_rms_error: the spectrum was computed without record=")
        omega = 2.0 * math.pi * self.frequency
        s1 = self.psd[output] / (2.0 * math.pi)
        var_var = 2.0 * math.pi / self.record * float(np.trapezoid(s1**2, omega)) / seeds
        rms = self.record_rms[output]
        return 0.5 * math.sqrt(var_var) / rms if rms > 0 else 0.0

    def summary(self) -> dict[str, Any]:
        """The RMS figures for ``summary.json``."""
        units = {"tip_behind": "m", "tip_below": "m", "top_tension": "N"}
        out: dict[str, Any] = {f"{k}_rms_{units[k]}": v for k, v in self.rms.items()}
        if self.record is not None:
            out.update({f"{k}_record_rms_{units[k]}": v for k, v in self.record_rms.items()})
            out.update({f"{k}_record_rms_error_{units[k]}": self.record_rms_error(k)
                        for k in self.record_rms})
            out["record_s"] = self.record
        return {**out, "method": "spectral", "seconds": self.seconds}


def _points_on_planes(heights: FloatArray, z: FloatArray
                      ) -> tuple[NDArray[np.intp], FloatArray]:
    """Each point's lower plane ``k`` and its weight ``a`` of plane ``k + 1`` (the edge
    plane holds beyond the planes, as in the kernel)."""
    dz = float(heights[1] - heights[0]) if heights.size > 1 else 1.0
    pos = (z - heights[0]) / dz
    k = np.clip(np.floor(pos).astype(np.intp), 0, max(heights.size - 2, 0))
    a = np.clip(pos - k, 0.0, 1.0) if heights.size > 1 else np.zeros_like(pos)
    return k, a


@dataclass(frozen=True)
class PointSpectra:
    """The two-sided temporal cross-spectra ``S[w, i, j]`` [(m/s)^2 per rad/s] of the
    gusts ``(u at every point, then w at every point)`` at ``omega`` [rad/s] (module
    docstring): ``E[g_i(t) g_j(t + tau)] = integral S_ij exp(i omega tau) domega``."""

    omega: FloatArray
    S: NDArray[np.complex128]


def _grid(longest: float, speed: float, cut: float, points: int) -> FloatArray:
    """The integral's frequencies [rad/s]: log-spaced from :data:`LOW_FACTOR` below the
    slowest scale's ``V / L`` to the grid's cut."""
    return np.geomspace(LOW_FACTOR * speed / longest, speed * cut, points)


@functools.lru_cache(maxsize=16)
def _plane_spectra(form_u: Any, form_w: Any, isotropic: bool, longest: float, speed: float,
                   cut: float, points: int, planes: int, dz: float
                   ) -> dict[tuple[int, int], Any]:
    """Unit cross-spectra ``(W, lags)`` between plane heights ``lag`` planes apart (q
    above p), lags ``-(planes - 1) .. planes - 1``: the same for every model of a study
    (cached, read-only)."""
    from towcable.case import gust_box

    kx = _grid(longest, speed, cut, points) / speed
    lags: FloatArray = np.arange(-planes + 1, planes, dtype=float) * dz
    u = gust_box.line_cross_spectra(form_u, kx, lags)
    w = u if form_w == form_u else gust_box.line_cross_spectra(form_w, kx, lags)
    spectra = {(0, 0): u[0] + 0j, (2, 2): w[2] + 0j}
    if isotropic:  # entry 13 is i times the value; Phi_wu(dz) = conj(Phi_uw(-dz))
        spectra[(0, 2)] = 1j * u[4]
        spectra[(2, 0)] = np.conj(spectra[(0, 2)][:, ::-1])
    for value in spectra.values():
        value.setflags(write=False)
    return spectra


def clear_cache() -> None:
    """Forget the planes' spectra cached across a study's models (a benchmark's cold
    call)."""
    _plane_spectra.cache_clear()


def point_spectra(settings: Any, altitude: float, depth: float, forward: FloatArray,
                  up: FloatArray, speed: float, points: int = POINTS) -> PointSpectra:
    """The gusts' cross-spectra at points ``forward`` ahead and ``up`` above the
    aircraft [m] flying at ``speed`` [m/s] and ``altitude`` [m] through the field of
    ``settings`` generated ``depth`` [m] deep (module docstring)."""
    from towcable.case import gust_box
    from towcable.case.turbulence import plane_layout

    heights, sigma_planes, scale_planes = plane_layout(settings, altitude, depth)
    z = altitude + np.asarray(up, dtype=float)
    k, a = _points_on_planes(heights, z)
    comps = (0, 2)  # along track (east on a straight track) and up
    sigma = np.stack([np.interp(z, heights, sigma_planes[:, c]) for c in comps])  # (2, P)
    used = np.unique(np.concatenate([k, np.minimum(k + 1, heights.size - 1)]))
    scale = np.asarray(scale_planes, dtype=float)[used]
    if np.any(np.abs(scale - scale[0]) > 1e-9 * scale[0]):
        raise InputError("gusts --method spectral: the cable spans heights where the "
                         "standard's scale lengths change (below 2000 ft); use the Monte "
                         "Carlo (the default)")
    forms = [gust_box.spectrum_form(settings.model, float(scale[0, c])) for c in range(3)]
    isotropic = forms[0] == forms[1] == forms[2]
    cut = 2.0 * math.pi / (gust_box.SHORTEST_WAVELENGTH_SAMPLES * settings.resolution)
    dz = float(heights[1] - heights[0]) if heights.size > 1 else 1.0
    longest = float(np.max(scale[0]))
    omega = _grid(longest, speed, cut, points)
    kx = omega / speed
    lags = np.arange(-heights.size + 1, heights.size, dtype=float) * dz
    spectra = _plane_spectra(forms[0], forms[2], isotropic, longest, speed, cut, points,
                             heights.size, dz)
    centre = heights.size - 1
    # neighbouring planes' correlation over the kept band (the kernel's mix rescales by
    # it; the generator's, from its discrete modes, agrees to 1e-5)
    above = min(centre + 1, lags.size - 1)
    corr = {c: float(np.real(np.trapezoid(spectra[(c, c)][:, above], kx)
                             / np.trapezoid(spectra[(c, c)][:, centre], kx))) for c in comps}
    norm = np.stack([np.sqrt((1 - a) ** 2 + a**2 + 2 * a * (1 - a) * corr[c]) for c in comps])
    n_pts = z.size
    s_unit = np.zeros((omega.size, 2, n_pts, 2, n_pts), dtype=complex)
    for kp, wp in ((k, 1.0 - a), (k + 1, a)):
        for kq, wq in ((k, 1.0 - a), (k + 1, a)):
            lag = np.clip(centre + kq[None, :] - kp[:, None], 0, lags.size - 1)
            w = wp[:, None] * wq[None, :]
            for (ca, cb), spec in spectra.items():
                s_unit[:, comps.index(ca), :, comps.index(cb), :] += w * spec[:, lag]
    amplitude = sigma / norm  # (2, P)
    s_unit *= amplitude[None, :, :, None, None] * amplitude[None, None, None, :, :]
    phase = np.exp(1j * np.multiply.outer(omega, np.asarray(forward, dtype=float)) / speed)
    s_pts = s_unit * np.conj(phase)[:, None, :, None, None] * phase[:, None, None, None, :]
    return PointSpectra(omega, s_pts.reshape(omega.size, 2 * n_pts, 2 * n_pts) / speed)


def spectral_response(case: Case, lm: LinearModel, outputs: tuple[str, ...] = OUTPUTS,
                      points: int = POINTS, record: float | None = None) -> GustSpectrum:
    """The stationary RMS and PSDs of ``lm``'s outputs in the case's turbulence (module
    docstring); with ``record`` [s], also the RMS a record that long measures about its
    own mean, ``integral S (1 - sinc^2(omega T / 2))`` (a Monte Carlo's figure: the
    slowest motion is the record's mean)."""
    from towcable.case.turbulence import field_depth

    started = time.perf_counter()
    settings = case.environment.turbulence
    if settings is None:
        raise InputError("the gust response needs [environment.turbulence]")
    if case.tow.circling or lm.frame != "plane":
        raise InputError("gusts --method spectral: straight tows only (a circle meets the "
                         "field along circles); use the Monte Carlo (the default)")
    dist = lm.disturbance
    assert dist is not None and case.tow.altitude is not None
    # the generator's planes for this cable (as case_field: a steady tow's length)
    spectra = point_spectra(settings, case.tow.altitude,
                            field_depth(settings, case.cable.length), dist.forward,
                            dist.up, dist.speed, points)
    omega, s = spectra.omega, spectra.S
    # each point's response: H_p(omega) = C (i omega - A)^-1 B_p + D_p, no delay (the
    # field's phase carries it)
    rows = [lm.outputs.index(o) for o in outputs]
    b_pts = np.concatenate([dist.B[dist.inputs.index(g)] for g in ("gust_u", "gust_w")],
                           axis=1)  # (states, 2P)
    d_pts = np.concatenate([dist.D[dist.inputs.index(g)][rows] for g in ("gust_u",
                                                                          "gust_w")], axis=1)
    # (W, outputs, 2P)
    h = whole(lm, outputs).transfer((1j * omega).astype(complex), b_pts, d_pts)
    s_yy = np.real(np.einsum("wop,wpq,woq->wo", np.conj(h), s, h))
    s_yy = np.maximum(s_yy, 0.0)
    one_sided = 2.0 * s_yy  # per rad/s, omega >= 0
    variance = np.trapezoid(one_sided, omega, axis=0)
    rms = {o: float(math.sqrt(max(v, 0.0))) for o, v in zip(outputs, variance, strict=True)}
    record_rms: dict[str, float] = {}
    if record is not None:
        kept = 1.0 - np.sinc(omega * record / (2.0 * math.pi)) ** 2  # np.sinc: sin(pi x)/(pi x)
        part = np.trapezoid(one_sided * kept[:, None], omega, axis=0)
        record_rms = {o: float(math.sqrt(max(v, 0.0)))
                      for o, v in zip(outputs, part, strict=True)}
    psd = {o: one_sided[:, j] * 2.0 * math.pi for j, o in enumerate(outputs)}
    return GustSpectrum(lm.model, rms, record_rms, record, omega / (2.0 * math.pi), psd,
                        time.perf_counter() - started)


def spectral_study(case: Case, calibration: Any = None) -> dict[str, GustSpectrum]:
    """The spectral answer of a gust study's models (single, improved or calibrated,
    multi) for ``case``, each with its record: the maneuver's duration less the study's
    settling (what one seed of the Monte Carlo measures)."""
    from towcable.analysis.gusts import gust_settle, study_models
    from towcable.registry import linearize

    if case.tow.circling or case.spatial:
        raise InputError("gusts --method spectral: straight tows only (a circle meets the "
                         "field along circles); use the Monte Carlo (the default)")
    record = case.maneuver.duration - gust_settle(case.maneuver.duration)
    out: dict[str, GustSpectrum] = {}
    for model in study_models(calibration is not None):
        lm = linearize(case, "improved" if model == "calibrated" else model,
                       calibration=calibration if model == "calibrated" else None,
                     gust_states=True)
        out[model] = spectral_response(case, lm, record=record)
    return out
