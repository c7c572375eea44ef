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
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case import gust_box
from towcable.case.errors import CaseFileError
from towcable.case.gust_box import VON_KARMAN_A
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


#: The generation's peak memory is held under this [bytes]: a larger box is made
#: periodic over a shorter period (never under :data:`MIN_PERIOD_SCALES`).
FIELD_MEMORY = 1 << 30
#: Peak bytes per grid point while a component is generated (its noise, the noise's
#: transform, the mode gains, the output) beside the stored single-precision field.
BYTES_PER_POINT = 26
#: Points this many scale lengths apart are nearly uncorrelated (``e^-4``): the margin
#: past the flight that keeps a periodic box's seam out of the correlations that matter.
MARGIN_SCALES = 4.0
#: The vertical period is the depth plus this many scale lengths (twice as many on a
#: field that does not vary north): a plane's images a period away then change its
#: variance by under 1 % (2 g(6 L) = -1 % for Dryden's components across the vertical).
VERTICAL_MARGIN_SCALES = 6.0
#: A box made periodic to fit in memory is at least this many scale lengths across.
MIN_PERIOD_SCALES = 8.0
#: Extra along-track length generated beyond a straight flight (a controller may fly
#: faster than the schedule; beyond the field's period it repeats).
SPAN_FACTOR = 1.5


@dataclass(frozen=True)
class GustField:
    """A generated field in the air mass: planes at ``heights`` [m, ascending, ``dz``
    apart], each a periodic grid of ``nx`` x ``ny`` B-spline coefficients from
    ``(x0, y0)`` east and north, ``dx`` and ``dy`` apart [m] (``ny = 1``: the field
    does not vary north); components east, north, up."""

    x0: float
    dx: float
    y0: float
    dy: float
    altitude: float
    heights: FloatArray
    unit: FloatArray  # (planes, ny, nx, 3), unit variance before the cut
    sigma: FloatArray  # (planes, 3) [m/s]
    scale: FloatArray  # (planes, 3) [m], MIL-F-8785C convention
    corr: FloatArray  # (planes, 3): plane k with k + 1
    retained: FloatArray  # (planes, 3): the fraction of sigma^2 the grid keeps

    @property
    def period_east(self) -> float:
        """Length after which the field repeats east [m]."""
        return self.dx * self.unit.shape[2]

    @property
    def period_north(self) -> float:
        """Length after which the field repeats north [m] (infinite on a plane field,
        which does not vary north)."""
        return self.dy * self.unit.shape[1] if self.unit.shape[1] > 1 else math.inf

    @property
    def nbytes(self) -> int:
        """Memory the field holds [bytes]."""
        return int(self.unit.nbytes)

    def kernel(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The tuple :mod:`towcable.kernels.gust_field` reads."""
        dz = float(self.heights[1] - self.heights[0]) if self.heights.size > 1 else 1.0
        meta = np.array([self.x0, self.dx, self.y0, self.dy, float(self.heights[0]), dz,
                         self.altitude])
        return (meta, self.unit, self.sigma, self.corr)

    def sample(self, east: Any, north: Any, height: Any) -> FloatArray:
        """Gusts at points of the air mass (east, north [m]) and heights [m]:
        ``(n, 3)`` [m/s], east, north, up."""
        from towcable.kernels.gust_field import gusts_at

        # copies: a broadcast view is no array to hand a kernel
        east, north, height = (np.array(a, dtype=float).ravel() for a in np.broadcast_arrays(
            np.asarray(east, dtype=float), np.asarray(north, dtype=float),
            np.asarray(height, dtype=float)))
        return gusts_at(self.kernel(), east, north, height)

    def sample_heading(self, east: Any, north: Any, heading: Any, forward: Any,
                       left: Any, up: Any) -> FloatArray:
        """Gusts ``(n, 3)`` [m/s] in the heading frame (forward, right, up) at points
        ``(forward, left, up)`` [m] from an aircraft at ``(east, north)`` in the air
        mass flying ``heading`` [rad from east, counter-clockwise]."""
        from towcable.kernels.gust_field import heading_gusts_at

        return heading_gusts_at(self.kernel(), *(
            np.array(a, dtype=float).ravel() for a in np.broadcast_arrays(
                *(np.asarray(v, dtype=float) for v in (east, north, heading, forward, left,
                                                       up)))))


def generate(settings: Turbulence, altitude: float, depth: float,
             east: tuple[float, float], north: tuple[float, float] | None = None
             ) -> GustField:
    """The field over heights ``altitude - depth .. altitude`` [m] and the air mass
    ``east[0] .. east[1]`` (and ``north[0] .. north[1]``; ``None``: a field that does
    not vary north, for a straight track east) [m], plus a margin of four scale lengths,
    periodic beyond."""
    box = (float(east[0]), float(east[1]))
    across = None if north is None else (float(north[0]), float(north[1]))
    return _generate(settings, float(altitude), float(depth), box, across)


def _sizes(settings: Turbulence, longest: float, planes: int, east: tuple[float, float],
           north: tuple[float, float] | None) -> tuple[int, int, int]:
    """``(nx, ny, nz)`` of the synthesis grid, within :data:`FIELD_MEMORY`."""
    from scipy import fft

    dx, dz = settings.resolution, settings.layer_spacing
    margin = MARGIN_SCALES * longest
    # a plane field is cheap: its vertical period is twice as long
    vertical = VERTICAL_MARGIN_SCALES * (2.0 if north is None else 1.0)
    nz = fft.next_fast_len(planes + math.ceil(vertical * longest / dz))
    nx = max(256, math.ceil((east[1] - east[0] + margin) / dx))
    ny = 1 if north is None else max(16, math.ceil((north[1] - north[0] + margin) / dx))
    horizontal = FIELD_MEMORY / (BYTES_PER_POINT * nz)
    if nx * ny > horizontal:  # periodic over less than the flight: shrink evenly
        shrink = math.sqrt(horizontal / (nx * ny)) if ny > 1 else horizontal / nx
        least = math.ceil(MIN_PERIOD_SCALES * longest / dx)
        nx = max(least, int(nx * shrink))
        ny = 1 if ny == 1 else max(least, int(ny * shrink))
        if nx * ny > horizontal:
            need = BYTES_PER_POINT * nz * nx * ny / 2**30
            raise CaseFileError(
                f"[environment.turbulence] resolution = {dx}: the field needs {need:.1f} "
                f"GiB to generate (at least {MIN_PERIOD_SCALES:g} scale lengths across, "
                f"{FIELD_MEMORY / 2**30:.0f} GiB allowed); raise resolution or "
                "layer_spacing")
    nx = fft.next_fast_len(nx, real=True)
    return nx, (1 if ny == 1 else fft.next_fast_len(ny, real=True)), nz


def _bands(scale: FloatArray) -> list[tuple[int, int, tuple[float, float, float]]]:
    """Runs of planes with one set of scale lengths: ``(first, stop, (L_u, L_v, L_w))``."""
    out: list[tuple[int, int, tuple[float, float, float]]] = []
    first = 0
    for k in range(1, scale.shape[0] + 1):
        if k == scale.shape[0] or np.any(np.abs(scale[k] - scale[first])
                                         > 1e-9 * scale[first]):
            out.append((first, k, (float(scale[first, 0]), float(scale[first, 1]),
                                   float(scale[first, 2]))))
            first = k
    return out


@functools.lru_cache(maxsize=4)
def _band(forms: tuple[gust_box.SpectrumForm, gust_box.SpectrumForm, gust_box.SpectrumForm],
          grid: gust_box.Grid) -> tuple[gust_box.ModeFactors, FloatArray, FloatArray]:
    """A band's mode factors, its planes' correlation and the variance it keeps: the
    same for every seed (a seed sweep generates only the noise)."""
    factors = gust_box.mode_factors(forms, grid)
    return (factors, gust_box.plane_correlations(factors, factors, grid),
            gust_box.retained_variance(factors, grid))


def plane_layout(settings: Turbulence, altitude: float, depth: float
                 ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The field's planes for heights ``altitude - depth .. altitude`` [m]: their
    heights (ascending, ``layer_spacing`` apart, the top at the aircraft), and the
    standard's intensities and scale lengths there ``(planes, 3)`` [m/s, m]."""
    dz = settings.layer_spacing
    planes = max(1, math.ceil(depth / dz) + 1)
    heights: FloatArray = altitude - dz * np.arange(planes, dtype=float)[::-1]
    sigma, scale = standard_forms(settings, heights)
    return heights, sigma, scale


def field_depth(settings: Turbulence, longest: float) -> float:
    """The depth of field a cable of ``longest`` deployed metres flies through [m]: the
    longest length stretched 2 %, and a plane more."""
    return longest * 1.02 + settings.layer_spacing


@functools.lru_cache(maxsize=8)
def _generate(settings: Turbulence, altitude: float, depth: float,
              east: tuple[float, float], north: tuple[float, float] | None) -> GustField:
    dx, dz = settings.resolution, settings.layer_spacing
    heights, sigma, scale = plane_layout(settings, altitude, depth)
    planes = heights.size
    nx, ny, nz = _sizes(settings, float(np.max(scale)), planes, east, north)
    grid = gust_box.Grid(nx, dx, ny, dx, nz, dz)
    # stored in double precision: the kernels read it fastest so (single precision
    # costs the cable's right-hand side three times as much in turbulence)
    unit = np.empty((planes, ny, nx, 3))
    corr = np.zeros((planes, 3))
    retained = np.zeros((planes, 3))
    rng = np.random.default_rng(settings.seed)
    noise = None
    below: gust_box.ModeFactors | None = None
    for first, stop, lengths in _bands(scale):
        forms = tuple(gust_box.spectrum_form(settings.model, length) for length in lengths)
        factors, within, kept = _band(forms, grid)
        if noise is None:  # the same noise for every band (the kept modes are the same)
            noise = gust_box.white_noise(rng, grid, factors)
        for c in range(3):
            unit[first:stop, :, :, c] = gust_box.synthesize(noise, factors, grid, c,
                                                            stop)[first:]
        corr[first:stop - 1] = within
        retained[first:stop] = kept
        if below is not None:
            corr[first - 1] = gust_box.plane_correlations(below, factors, grid)
        below = factors
    field = GustField(x0=east[0], dx=dx, y0=north[0] if north else 0.0, dy=dx,
                      altitude=altitude, heights=heights, unit=unit, sigma=sigma,
                      scale=scale, corr=corr, retained=retained)
    for array in (field.heights, field.unit, field.sigma, field.scale, field.corr,
                  field.retained):
        array.setflags(write=False)
    return field


def case_field(case: SystemParameters, profile: InputProfile) -> GustField | None:
    """The field a case's run flies through (``None`` in still air): heights from the
    aircraft down past the longest deployed length; in the air mass, a cable length
    around the aircraft's whole track (a straight track: from a cable length behind the
    start to past the distance flown)."""
    settings = case.environment.turbulence
    if settings is None:
        return None
    assert case.tow.altitude is not None  # the case layer requires it
    times = np.union1d(np.linspace(0.0, profile.duration, 2001), profile.breakpoints())
    depth = field_depth(settings, float(np.max(profile.length(times))))
    longest = float(np.max(profile.length(times))) * 1.02  # stretch
    if profile.turns:
        east, north = profile.air_track(times)
        return generate(settings, case.tow.altitude, depth,
                        (float(east.min()) - longest, float(east.max()) + longest),
                        (float(north.min()) - longest, float(north.max()) + longest))
    span = float(profile.distance(profile.duration)) * SPAN_FACTOR
    return generate(settings, case.tow.altitude, depth, (-longest, span))


def gust_outputs(field: GustField | None, east: Any, north: Any, heading: Any,
                 forward: Any, left: Any, up: Any) -> dict[str, FloatArray]:
    """The gust at the aircraft and at the payload over a run [m/s] (``gust_u``,
    ``gust_v``, ``gust_w``, ``payload_gust_u``, ...; u forward, v right, w up); nothing
    in still air.  The aircraft's position in the air mass (east, north [m]) and heading
    [rad], and the payload's forward, left and up of it [m]."""
    if field is None:
        return {}
    east = np.asarray(east, dtype=float)
    zero = np.zeros(east.shape)
    at_aircraft = field.sample_heading(east, north, heading, zero, zero, zero)
    at_payload = field.sample_heading(east, north, heading, forward, left, up)
    out: dict[str, FloatArray] = {}
    for c, name in enumerate("uvw"):
        out[f"gust_{name}"] = at_aircraft[:, c]
        out[f"payload_gust_{name}"] = at_payload[:, c]
    return out
