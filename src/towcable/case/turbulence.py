"""Dryden and von Kármán turbulence (MIL-F-8785C, MIL-HDBK-1797) as a frozen field.

The standards' forms (docs/turbulence.md states them):

* below 1000 ft: ``L_w = h``, ``L_u = L_v = h / (0.177 + 0.000823 h)^1.2`` (h in ft),
  ``sigma_w = 0.1 W20``, ``sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4``;
* above 2000 ft: ``L_u = L_v = L_w = 1750 ft`` and ``sigma_u = sigma_v = sigma_w`` from
  the probability-of-exceedance curves (light 1e-2, moderate 1e-3, severe 1e-5);
* between, both linear in height between their values at 1000 and 2000 ft.

These are MIL-F-8785C's scale lengths; MIL-HDBK-1797 writes ``L_v`` and ``L_w`` as half
of them and puts ``2 L`` in its spectra, so the two editions give the same field and
differ only in what ``scale_length`` means.  Internally everything is in MIL-F-8785C's
convention.

The field is frozen in the air mass (Taylor): a function of the along-track coordinate
and of height, generated on a grid by filtering white noise in the wavenumber domain
with the square root of the one-sided spectrum (exact for both Dryden and von Kármán;
no rational approximation).  Layers every ``layer_spacing`` metres carry each height's
own sigma and L; their driving noises are correlated with the exponential coherence
``exp(-dz sqrt(Omega^2 + 1 / L_w^2))`` between neighbours, so large eddies reach down
further than small ones.  Seeded: the same settings and seed give the same field, bit
for bit.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from towcable.case.params import SystemParameters, Turbulence
from towcable.case.profile import InputProfile

FloatArray = NDArray[np.float64]

FOOT = 0.3048  # [m]
KNOT = 1852.0 / 3600.0  # [m/s]
LOW_ALTITUDE = 1000.0 * FOOT  # below: the boundary-layer forms [m]
HIGH_ALTITUDE = 2000.0 * FOOT  # above: isotropic, the exceedance curves [m]
HIGH_SCALE = 1750.0 * FOOT  # [m]
MIN_HEIGHT = 10.0 * FOOT  # the low-altitude forms are not used closer to the ground [m]
W20 = {"light": 15.0 * KNOT, "moderate": 30.0 * KNOT, "severe": 45.0 * KNOT}
#: The probability-of-exceedance curves (MIL-F-8785C fig. 10; MIL-HDBK-1797): sigma [ft/s]
#: at these altitudes [ft].
EXCEEDANCE_ALTITUDE_FT = np.array([500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0,
                                   45000.0, 55000.0, 65000.0, 75000.0, 80000.0])
EXCEEDANCE_SIGMA_FT_S = {
    "light": np.array([6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0]),
    "moderate": np.array([8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0]),
    "severe": np.array([15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2,
                        5.1]),
}
#: von Kármán's constant, ``Gamma(1/3) / (sqrt(pi) Gamma(5/6))`` (1.339 in the standards).
VON_KARMAN_A = math.gamma(1.0 / 3.0) / (math.sqrt(math.pi) * math.gamma(5.0 / 6.0))
#: Wavelengths shorter than this many samples are left out (the cubic along the track
#: reproduces longer ones to better than 1 %).
SHORTEST_WAVELENGTH_SAMPLES = 4.0


def _low(h: FloatArray, w20: float) -> tuple[FloatArray, FloatArray]:
    hf = np.maximum(h, MIN_HEIGHT) / FOOT
    factor = 0.177 + 0.000823 * hf
    sigma_w = 0.1 * w20 * np.ones_like(hf)
    sigma_u = sigma_w / factor**0.4
    scale_u = hf / factor**1.2 * FOOT
    return (np.stack([sigma_u, sigma_u, sigma_w], -1),
            np.stack([scale_u, scale_u, hf * FOOT], -1))


def _high(h: FloatArray, intensity: str) -> tuple[FloatArray, FloatArray]:
    sigma = np.interp(h / FOOT, EXCEEDANCE_ALTITUDE_FT,
                      EXCEEDANCE_SIGMA_FT_S[intensity]) * FOOT
    return np.stack([sigma] * 3, -1), np.full((h.shape[0], 3), HIGH_SCALE)


def standard_forms(settings: Turbulence, heights: FloatArray
                   ) -> tuple[FloatArray, FloatArray]:
    """Intensities and scale lengths at ``heights`` [m]: ``(sigma (n, 3) [m/s], L (n, 3)
    [m])``, components u, v, w, in MIL-F-8785C's convention."""
    h = np.asarray(heights, dtype=float).ravel()
    intensity = settings.intensity or "moderate"  # with sigma given only L is used
    w20 = settings.wind_speed_20ft if settings.wind_speed_20ft is not None \
        else W20[intensity]
    low_sigma, low_scale = _low(np.minimum(h, LOW_ALTITUDE), w20)
    high_sigma, high_scale = _high(np.maximum(h, HIGH_ALTITUDE), intensity)
    scale = _blend(h, low_scale, high_scale)
    if settings.sigma is not None:
        sigma = np.tile(np.asarray(settings.sigma, dtype=float), (h.shape[0], 1))
    else:
        sigma = _blend(h, low_sigma, high_sigma)
    if settings.scale_length is not None:
        given = np.asarray(settings.scale_length, dtype=float)
        if settings.edition == "MIL-HDBK-1797":
            given = given * np.array([1.0, 2.0, 2.0])
        scale = np.tile(given, (h.shape[0], 1))
    return sigma, scale


def _blend(h: FloatArray, low: FloatArray, high: FloatArray) -> FloatArray:
    """Low-altitude values below 1000 ft, high above 2000 ft, linear in height between
    (``low`` evaluated at min(h, 1000 ft) and ``high`` at max(h, 2000 ft))."""
    f = np.clip((h - LOW_ALTITUDE) / (HIGH_ALTITUDE - LOW_ALTITUDE), 0.0, 1.0)[:, None]
    return (1.0 - f) * low + f * high


def scale_lengths_in_edition(settings: Turbulence, scale: FloatArray) -> FloatArray:
    """Scale lengths as the case's edition writes them (MIL-HDBK-1797: L_v, L_w halved)."""
    if settings.edition == "MIL-HDBK-1797":
        return scale * np.array([1.0, 0.5, 0.5])
    return scale


def unit_spectrum(model: str, component: int, scale: FloatArray, wavenumber: FloatArray
                  ) -> FloatArray:
    """One-sided spatial PSD of unit intensity [m/rad] at ``wavenumber`` Omega [rad/m]
    (``integral_0^inf = 1``); component 0 is longitudinal, 1 and 2 transverse."""
    x = scale * wavenumber
    if model == "dryden":
        if component == 0:
            return 2.0 * scale / math.pi / (1.0 + x * x)
        return scale / math.pi * (1.0 + 3.0 * x * x) / (1.0 + x * x) ** 2
    ax2 = (VON_KARMAN_A * x) ** 2
    if component == 0:
        return 2.0 * scale / math.pi / (1.0 + ax2) ** (5.0 / 6.0)
    return scale / math.pi * (1.0 + 8.0 / 3.0 * ax2) / (1.0 + ax2) ** (11.0 / 6.0)


@dataclass(frozen=True)
class GustField:
    """A generated field: layers at ``heights`` [m, ascending], samples every
    ``spacing`` m from ``start`` along the track (periodic), components u, v, w."""

    start: float
    spacing: float
    altitude: float
    heights: FloatArray
    unit: FloatArray  # (layers, samples, 3), unit variance
    sigma: FloatArray  # (layers, 3) [m/s]
    scale: FloatArray  # (layers, 3) [m], MIL-F-8785C convention
    corr: FloatArray  # (layers, 3): layer k with k + 1

    @property
    def period(self) -> float:
        """Length after which the field repeats along the track [m]."""
        return self.spacing * self.unit.shape[1]

    def kernel(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The tuple :mod:`towcable.kernels.gust_field` reads."""
        dh = float(self.heights[1] - self.heights[0]) if self.heights.size > 1 else 1.0
        meta = np.array([self.start, self.spacing, float(self.heights[0]), dh,
                         self.altitude])
        return (meta, self.unit, self.sigma, self.corr)

    def sample(self, xi: FloatArray, height: FloatArray) -> FloatArray:
        """Gusts at along-track coordinates ``xi`` and heights [m]: ``(n, 3)`` [m/s]."""
        from towcable.kernels.gust_field import gusts_at

        xi, height = np.broadcast_arrays(np.asarray(xi, dtype=float),
                                         np.asarray(height, dtype=float))
        return gusts_at(self.kernel(), np.ascontiguousarray(xi.ravel()),
                        np.ascontiguousarray(height.ravel()))


def generate(settings: Turbulence, altitude: float, depth: float, span: float,
             behind: float = 0.0) -> GustField:
    """The field over heights ``altitude - depth .. altitude`` and along-track
    coordinates ``-behind .. span`` [m] (a cable of length ``depth`` reaches ``behind``
    the aircraft at most; the aircraft flies ``span``)."""
    return _generate(settings, float(altitude), float(depth), float(span), float(behind))


@functools.lru_cache(maxsize=16)
def _generate(settings: Turbulence, altitude: float, depth: float, span: float,
              behind: float) -> GustField:
    from scipy import fft

    dx = settings.resolution
    dz = settings.layer_spacing
    layers = max(1, math.ceil(depth / dz) + 1)
    heights: FloatArray = altitude - dz * np.arange(layers, dtype=float)[::-1]
    sigma, scale = standard_forms(settings, heights)
    margin = 4.0 * float(np.max(scale))  # no correlation across the seam
    samples = fft.next_fast_len(max(256, math.ceil((span + behind + margin) / dx)),
                                real=True)
    wavenumber: FloatArray = np.asarray(2.0 * math.pi * np.fft.rfftfreq(samples, dx), dtype=float)
    d_omega = wavenumber[1]
    kept = (wavenumber > 0.0) & (wavenumber <= 2.0 * math.pi
                                 / (SHORTEST_WAVELENGTH_SAMPLES * dx))
    gain = np.zeros((layers, 3, wavenumber.size))
    for c in range(3):
        for k in range(layers):
            psd = unit_spectrum(settings.model, c, scale[k, c], wavenumber[kept])
            gain[k, c, kept] = np.sqrt(samples * psd * d_omega / 2.0)
    rng = np.random.default_rng(settings.seed)
    noise = fft.rfft(rng.standard_normal((layers, 3, samples)), axis=-1)
    corr = np.zeros((layers, 3))
    for k in range(1, layers):
        # exponential coherence with the neighbour above: AR(1) down the layers
        vertical = 0.5 * (scale[k - 1, 2] + scale[k, 2])
        rho = np.exp(-dz * np.sqrt(wavenumber**2 + 1.0 / vertical**2))
        noise[k] = rho * noise[k - 1] + np.sqrt(1.0 - rho**2) * noise[k]
        num = np.sum(rho * gain[k] * gain[k - 1], axis=-1)
        den = np.sqrt(np.sum(gain[k] ** 2, axis=-1) * np.sum(gain[k - 1] ** 2, axis=-1))
        corr[k - 1] = num / den
    # B-spline coefficients: the cubic B-spline's response at the samples is
    # (2 + cos(Omega dx)) / 3, divided out so that the spline interpolates the field
    spline = (2.0 + np.cos(wavenumber * dx)) / 3.0
    unit = fft.irfft(gain * noise / spline, n=samples, axis=-1)
    field = GustField(start=-behind, spacing=dx, altitude=altitude, heights=heights,
                      unit=np.ascontiguousarray(unit.transpose(0, 2, 1)), sigma=sigma,
                      scale=scale, corr=corr)
    for array in (field.heights, field.unit, field.sigma, field.scale, field.corr):
        array.setflags(write=False)
    return field


#: Extra along-track length generated beyond the planned flight (a controller may fly
#: faster than the schedule; beyond the field's period it repeats).
SPAN_FACTOR = 1.5


def case_field(case: SystemParameters, profile: InputProfile) -> GustField | None:
    """The field a case's run flies through (``None`` in still air): heights from the
    aircraft down past the longest deployed length, along the track from a cable length
    behind the start to past the distance flown."""
    settings = case.environment.turbulence
    if settings is None:
        return None
    assert case.tow.altitude is not None  # the case layer requires it
    times = np.union1d(np.linspace(0.0, profile.duration, 2001), profile.breakpoints())
    longest = float(np.max(profile.length(times))) * 1.02  # stretch
    span = float(profile.distance(profile.duration)) * SPAN_FACTOR
    return generate(settings, case.tow.altitude, longest + settings.layer_spacing, span,
                    behind=longest)


def gust_outputs(field: GustField | None, distance: FloatArray, tip_forward: FloatArray,
                 tip_up: FloatArray) -> dict[str, FloatArray]:
    """The gust at the aircraft and at the payload over a run [m/s] (``gust_u``,
    ``gust_v``, ``gust_w``, ``payload_gust_u``, ...; u forward, v right, w up); nothing
    in still air.  ``distance`` flown through the air mass, and the payload's position
    ahead of and above the aircraft [m]."""
    if field is None:
        return {}
    distance = np.asarray(distance, dtype=float)
    at_aircraft = field.sample(distance, np.full(distance.shape, field.altitude))
    at_payload = field.sample(distance + tip_forward, field.altitude + np.asarray(tip_up))
    out: dict[str, FloatArray] = {}
    for c, name in enumerate("uvw"):
        out[f"gust_{name}"] = at_aircraft[:, c]
        out[f"payload_gust_{name}"] = at_payload[:, c]
    return out
