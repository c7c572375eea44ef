"""Standard turbulence held to the standards, written here: MIL-F-8785C's and
MIL-HDBK-1797's spectra and the isotropic correlation functions behind them, against the
generated field (every component, along, across and up, between grid points); the field
the aircraft meets on a circle; each kernel's forcing against a direct sample of the
field at its node; reproducibility and bad input (docs/turbulence.md)."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy import special
from scipy.integrate import quad
from scipy.signal import welch

import towcable as tc
from towcable.case.errors import CaseFileError
from towcable.case.params import Turbulence
from towcable.case.turbulence import (
    FOOT,
    generate,
    scale_lengths_in_edition,
    standard_forms,
)

from .conftest import case_with

#: The field tests share their generated fields (``_line_fields`` is cached in the
#: worker): one xdist worker runs them all (``--dist loadgroup``).
pytestmark = pytest.mark.xdist_group("turbulence-fields")

# -- the standards, written out (MIL-F-8785C section 3.7, MIL-HDBK-1797 appendix) --------

#: von Kármán's constant, 1.339 in both standards.
A = math.gamma(1.0 / 3.0) / (math.sqrt(math.pi) * math.gamma(5.0 / 6.0))


def mil_f_8785c(model: str, component: int, scale: float, omega):
    """MIL-F-8785C's one-sided spatial PSD of unit variance [m/rad] at Omega [rad/m]:
    component 0 is u (along the line), 1 and 2 are v and w (across it)."""
    x = scale * np.asarray(omega, dtype=float)
    if model == "dryden":
        if component == 0:
            return 2 * scale / math.pi / (1 + x**2)
        return scale / math.pi * (1 + 3 * x**2) / (1 + x**2) ** 2
    if component == 0:
        return 2 * scale / math.pi / (1 + (A * x) ** 2) ** (5 / 6)
    return scale / math.pi * (1 + 8 / 3 * (A * x) ** 2) / (1 + (A * x) ** 2) ** (11 / 6)


def mil_hdbk_1797(model: str, component: int, scale: float, omega):
    """MIL-HDBK-1797's forms, with its own scale lengths (``L_v``, ``L_w`` half
    MIL-F-8785C's, and ``2 L`` in the transverse spectra)."""
    if component == 0:
        return mil_f_8785c(model, 0, scale, omega)
    x = 2 * scale * np.asarray(omega, dtype=float)
    if model == "dryden":
        return 2 * scale / math.pi * (1 + 3 * x**2) / (1 + x**2) ** 2
    return 2 * scale / math.pi * (1 + 8 / 3 * (A * x) ** 2) / (1 + (A * x) ** 2) ** (11 / 6)


def longitudinal(model: str, scale: float, r):
    """The isotropic field's correlation ``f(r)`` of a component along its separation."""
    r = np.asarray(r, dtype=float)
    if model == "dryden":
        return np.exp(-r / scale)
    xi = np.maximum(r / (A * scale), 1e-300)
    return np.where(r > 0, 2 ** (2 / 3) / math.gamma(1 / 3) * xi ** (1 / 3)
                    * special.kv(1 / 3, xi), 1.0)


def transverse(model: str, scale: float, r):
    """``g(r)``: a component across its separation (``g = f + r f' / 2``)."""
    r = np.asarray(r, dtype=float)
    if model == "dryden":
        return np.exp(-r / scale) * (1 - r / (2 * scale))
    xi = np.maximum(r / (A * scale), 1e-300)
    return np.where(r > 0, 2 ** (2 / 3) / math.gamma(1 / 3) * xi ** (1 / 3)
                    * (special.kv(1 / 3, xi) - xi / 2 * special.kv(2 / 3, xi)), 1.0)


# -- fields --------------------------------------------------------------------------------

SIGMA = (2.0, 1.5, 1.0)
SCALE = (300.0, 200.0, 150.0)
SEEDS = range(8)
SPAN = 300_000.0  # [m] of track per seed: 1000 longitudinal scale lengths
DX = 10.0  # the default resolution [m]
CUTOFF = 2 * math.pi / (4 * DX)  # wavelengths under four samples are left out [rad/m]


@functools.cache
def _line_fields(model: str, depth: float = 1.0, scale: tuple = SCALE,
                 sigma: tuple = SIGMA) -> list:
    """Fields along a straight track east (they do not vary north), SEEDS seeds."""
    return [generate(Turbulence(model=model, seed=s, sigma=sigma, scale_length=scale),
                     altitude=2000.0, depth=depth, east=(0.0, SPAN)) for s in SEEDS]


def _along(field, c: int, height: float = 2000.0, offset: float = 0.0) -> np.ndarray:
    """Component ``c`` along the track at every sample (``offset`` samples on: 0.5 is
    midway between the spline's knots)."""
    east = field.x0 + field.dx * (np.arange(field.unit.shape[2]) + offset)
    return field.sample(east, 0.0, height)[:, c]


def _retained(model: str, c: int) -> float:
    """The standard's variance below the cutoff (what a band-limited field keeps)."""
    return 1.0 - quad(lambda w: mil_f_8785c(model, c, SCALE[c], w), CUTOFF, np.inf,
                      limit=400)[0]


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_the_field_has_the_standards_variance_between_grid_points(model):
    """Over 8 seeds x 1000 scale lengths, midway between the spline's knots and midway
    between two planes, the variance of each component is sigma^2 times the standard's
    spectrum integrated up to the cutoff (90-99 % here) within 3 % (the estimate's own
    scatter is about 1.6 % for u, less for v and w)."""
    fields = _line_fields(model)
    for c in range(3):
        values = np.concatenate([_along(f, c, height=1950.0, offset=0.5) for f in fields])
        assert values.var() == pytest.approx(SIGMA[c] ** 2 * _retained(model, c), rel=0.03)


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_the_field_has_the_standards_spectrum(model):
    """Welch estimates (8 seeds x 13 segments of 4096 samples), averaged over bands of
    16 bins, lie within 4 standard errors of MIL-F-8785C's one-sided spectrum from 4 bins
    up to half the cutoff (the standard error of a band, 1 / sqrt(segments x 8):
    adjacent Hann bins are correlated, so counted as half as many)."""
    fields = _line_fields(model)
    for c in range(3):
        spectra = []
        for f in fields:
            frequency, psd = welch(_along(f, c), fs=1.0 / DX, nperseg=4096)
            spectra.append(psd)
        wavenumber = 2 * math.pi * frequency  # [rad/m]; welch's PSD is per cycle/m
        estimate = np.mean(spectra, axis=0) / (2 * math.pi)
        segments = len(fields) * (2 * fields[0].unit.shape[2] // 4096 - 1)
        top = int(np.searchsorted(wavenumber, CUTOFF / 2))
        ratio = estimate[4:top] / (SIGMA[c] ** 2
                                   * mil_f_8785c(model, c, SCALE[c], wavenumber[4:top]))
        bands = ratio[: ratio.size // 16 * 16].reshape(-1, 16).mean(axis=1)
        assert np.max(np.abs(bands - 1.0)) < 4.0 / math.sqrt(segments * 8), c


def test_the_two_editions_are_one_field():
    """MIL-HDBK-1797's spectra with its halved L_v, L_w are MIL-F-8785C's; a field set in
    the handbook's scale lengths is the same field, bit for bit."""
    omega = np.geomspace(1e-4, 1.0, 50)
    for model in ("dryden", "von_karman"):
        for c in (1, 2):
            np.testing.assert_allclose(mil_hdbk_1797(model, c, SCALE[c] / 2, omega),
                                       mil_f_8785c(model, c, SCALE[c], omega), rtol=1e-12)
    handbook = generate(Turbulence(model="dryden", sigma=SIGMA, edition="MIL-HDBK-1797",
                                   scale_length=(SCALE[0], SCALE[1] / 2, SCALE[2] / 2)),
                        altitude=2000.0, depth=1.0, east=(0.0, 20_000.0))
    default = generate(Turbulence(model="dryden", sigma=SIGMA, scale_length=SCALE),
                       altitude=2000.0, depth=1.0, east=(0.0, 20_000.0))
    assert np.array_equal(handbook.unit, default.unit)


def _acf_integral(values: list[np.ndarray], lags: int) -> float:
    """The integral of the mean normalised autocorrelation over ``lags`` samples [m]."""
    acf = np.zeros(lags)
    for u in values:
        spectrum = np.fft.rfft(u - u.mean())
        full = np.fft.irfft(np.abs(spectrum) ** 2, n=u.size)[:lags] / u.size
        acf += full / full[0]
    acf /= len(values)
    return DX * (acf.sum() - 0.5 * acf[0])


def test_the_integral_scales_are_the_standards():
    """Dryden, out to 6 L: u's autocorrelation integrates to L_u (1 - e^-6) and v's and
    w's (the transverse form) to L (1/2 + 5/2 e^-6), each within 6 %, once divided by
    the variance the cutoff keeps (the lost wavelengths carry variance but no integral
    scale: 1.4 % for u, 4 % for w here; the estimate's scatter over 8 x 1000 scale
    lengths is about 3 %)."""
    fields = _line_fields("dryden")
    for c, share in ((0, 1 - math.exp(-6.0)), (1, 0.5 + 2.5 * math.exp(-6.0)),
                     (2, 0.5 + 2.5 * math.exp(-6.0))):
        integral = _acf_integral([_along(f, c) for f in fields], int(6 * SCALE[c] / DX))
        expected = SCALE[c] * share / _retained("dryden", c)
        assert integral == pytest.approx(expected, rel=0.06)


def _covariance(a: np.ndarray, b: np.ndarray, sigma_a: float, sigma_b: float) -> float:
    """The covariance over the set intensities: the standard's correlation at separations
    well beyond the grid spacing, where the wavelengths the cutoff leaves out no longer
    correlate (the sample's own variance would include the cutoff's loss)."""
    return float(np.mean(a * b) / (sigma_a * sigma_b))


def test_von_karman_falls_at_minus_five_thirds():
    """With L = 1 km, between 8 and 60 over L (below half the cutoff) the von Kármán
    spectra fall as Omega^(-5/3): a log-log fit to Welch estimates gives -5/3 within
    0.05 (the exact spectra's own mean slope there is -1.65)."""
    fields = _line_fields("von_karman", scale=(1e3,) * 3)
    for c in range(3):
        frequency, psd = welch(np.concatenate([_along(f, c) for f in fields]),
                               fs=1.0 / DX, nperseg=8192)
        wavenumber = 2 * math.pi * frequency
        band = (wavenumber * 1e3 > 8.0) & (wavenumber * 1e3 < 60.0)
        slope = np.polyfit(np.log(wavenumber[band]), np.log(psd[band]), 1)[0]
        assert slope == pytest.approx(-5.0 / 3.0, abs=0.05)


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(a * b) / math.sqrt(np.mean(a * a) * np.mean(b * b)))


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_heights_apart_have_the_isotropic_correlation(model):
    """Points 100-400 m apart in height, on the planes: u and v correlate as g(dz)
    (across their separation), w as f(dz) (along it), each with its own scale length,
    within 0.04 over 8 seeds x 1000 scale lengths.  Between planes the field is their
    rescaled linear mix (docs/turbulence.md): midway, its correlation with the plane
    above is ``(1 + rho) / sqrt(2 (1 + rho))`` with rho the two planes' correlation (the
    standard's, within 0.04), not the standard's at 50 m (for von Kármán u at L = 300 m,
    0.88 against 0.69): the mix is held to that, within 0.02."""
    fields = _line_fields(model, depth=600.0)
    top = [[_along(f, c) for f in fields] for c in range(3)]
    for dz in (100.0, 200.0, 400.0):
        for c, form in ((0, transverse), (1, transverse), (2, longitudinal)):
            a = np.concatenate(top[c])
            b = np.concatenate([_along(f, c, 2000.0 - dz) for f in fields])
            assert _covariance(a, b, SIGMA[c], SIGMA[c]) == pytest.approx(
                float(form(model, SCALE[c], dz)), abs=0.04), (dz, c)
    for c in range(3):
        a = np.concatenate(top[c])
        rho = _correlation(a, np.concatenate([_along(f, c, 1900.0) for f in fields]))
        mid = np.concatenate([_along(f, c, 1950.0) for f in fields])
        assert _correlation(a, mid) == pytest.approx((1 + rho) / math.sqrt(2 * (1 + rho)),
                                                     abs=0.02), c


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_components_correlate_as_isotropy_asks(model):
    """One scale length for all three (the standards above 2000 ft): the along-track and
    vertical gusts at points apart along the track and in height, ``r = (dx, dz)``,
    correlate as ``(f - g) dx dz / r^2`` (zero on the axes, largest on the diagonals),
    and u and v not at all (the field is a section of an isotropic one); within 0.03
    over 8 seeds x 1000 scale lengths."""
    scale = (300.0,) * 3
    sigma = (1.0, 1.0, 1.0)
    fields = _line_fields(model, depth=400.0, scale=scale, sigma=sigma)
    for shift, dz in ((10, 100.0), (10, -100.0), (30, 300.0), (20, 100.0), (0, 200.0)):
        dx = shift * DX
        r = math.hypot(dx, dz)
        u = np.concatenate([_along(f, 0, 1800.0) for f in fields])
        w = np.concatenate([np.roll(_along(f, 2, 1800.0 + dz), -shift) for f in fields])
        v = np.concatenate([np.roll(_along(f, 1, 1800.0 + dz), -shift) for f in fields])
        expected = (longitudinal(model, scale[0], r) - transverse(model, scale[0], r)) \
            * dx * dz / r**2
        assert _covariance(u, w, 1.0, 1.0) == pytest.approx(float(expected), abs=0.03), \
            (dx, dz)
        assert abs(_covariance(u, v, 1.0, 1.0)) < 0.03


def _box(model: str, seed: int, scale: float = 100.0, width: float = 3000.0):
    """A field that varies north too (a turning path's), ``width`` m square, one scale
    length and intensity for all components."""
    return generate(Turbulence(model=model, sigma=(1.5,) * 3, scale_length=(scale,) * 3,
                               seed=seed),
                    altitude=2000.0, depth=1.0, east=(0.0, width), north=(0.0, width))


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_points_apart_sideways_have_the_isotropic_correlation(model):
    """On a field that varies north: points 60-200 m apart north (off the grid, between
    its knots) correlate as g for the east and up components and as f for the north one;
    points apart along a diagonal as f for the component along it and g for the one
    across.  Within 0.05 over 8 seeds x 30 x 30 scale lengths (the estimate's scatter is
    about 0.02).  (Closer than a few cutoff wavelengths, 40 m, the wavelengths left out
    still correlate and the covariance falls short of the standard's.)"""
    scale = 100.0
    rng = np.random.default_rng(0)
    pairs: dict = {}
    for seed in range(8):
        field = _box(model, seed)
        east = rng.uniform(0.0, field.period_east, 40000)
        north = rng.uniform(0.0, field.period_north, 40000)
        here = field.sample(east, north, 2000.0)
        for d in (60.0, 100.0, 200.0):
            there = field.sample(east, north + d, 2000.0)
            diagonal = field.sample(east + d / math.sqrt(2), north + d / math.sqrt(2),
                                    2000.0)
            for key, a, b in (
                    ((d, 0, transverse), here[:, 0], there[:, 0]),
                    ((d, 1, longitudinal), here[:, 1], there[:, 1]),
                    ((d, 2, transverse), here[:, 2], there[:, 2]),
                    ((d, "along", longitudinal), here[:, 0] + here[:, 1],
                     diagonal[:, 0] + diagonal[:, 1]),
                    ((d, "across", transverse), here[:, 1] - here[:, 0],
                     diagonal[:, 1] - diagonal[:, 0])):
                pairs.setdefault(key, []).append((a, b))
    for (d, c, form), runs in pairs.items():
        a = np.concatenate([r[0] for r in runs])
        b = np.concatenate([r[1] for r in runs])
        sigma = 1.5 * (math.sqrt(2) if isinstance(c, str) else 1.0)
        assert _covariance(a, b, sigma, sigma) == pytest.approx(
            float(form(model, scale, d)), abs=0.05), (d, c)


def test_an_aircraft_on_a_circle_meets_its_own_air_again():
    """In still mean air the vertical gust met on a circle of radius r has the
    standard's transverse correlation of the chord, ``g(2 r |sin(Omega tau / 2)|)``:
    at half a circle ``g(2 r)`` = 0.184 (Dryden, r = 100 m, L = 200 m), and 1 after a
    whole one.  Pooled over 600 circles in 4 seeds, within 0.05."""
    radius, scale = 100.0, 200.0
    angle = np.linspace(0.0, 2 * math.pi, 64, endpoint=False)
    start, half, whole = [], [], []
    for seed in range(4):
        field = _box("dryden", seed, scale=scale, width=6000.0)
        centres = np.arange(radius + 50.0, field.period_east - radius, 2 * radius + 150.0)
        ce, cn = (a.ravel()[:, None] for a in np.meshgrid(centres, centres))
        for values, shift in ((start, 0.0), (half, math.pi), (whole, 2 * math.pi)):
            values.append(field.sample(ce + radius * np.cos(angle + shift),
                                       cn + radius * np.sin(angle + shift), 2000.0)[:, 2])
    first = np.concatenate(start)
    assert _correlation(first, np.concatenate(half)) == pytest.approx(
        float(transverse("dryden", scale, 2 * radius)), abs=0.05)
    assert _correlation(first, np.concatenate(whole)) == pytest.approx(1.0, abs=0.05)


def test_a_circling_run_meets_the_same_air_each_circle():
    """A run on a 206 m circle (Table 1 at 45 m/s, 1500 m of cable) in moderate
    turbulence, sampled 100 times a circle: the aircraft's gust one circle later is the
    same within 1e-6 m/s (it meets its own air again; a field laid along the distance
    flown would give a new gust); the payload, which orbits about 23 m from the axis,
    stays in one spot of the air: the vertical gust it meets varies with under half the
    spread the aircraft meets (0.33 measured; a field laid along the distance flown
    would sweep it through the air at 45 m/s, with the full spread)."""
    case = case_with(tow={"path": "circle", "turn_radius": 206.4, "altitude": 3000.0},
                     cable={"length": 1500.0},
                     maneuver={"duration": 150.0, "aircraft_acceleration": []},
                     environment={"turbulence": {"model": "dryden", "intensity": "moderate",
                                                 "seed": 1}})
    period = 2 * math.pi * 206.4 / case.tow.speed
    result = tc.run(case, "single", tc.SimulationOptions(output_interval=period / 100))
    assert result.success
    t = result.t[:-1]  # the grid (the last sample is the end, off the grid)
    pairs = (t[:-100] >= 60.0) & np.isclose(t[100:] - t[:-100], period)
    for name in ("gust_u", "gust_v", "gust_w"):
        values = result.outputs[name][:-1]
        assert np.max(np.abs(values[100:] - values[:-100])[pairs]) < 1e-6
    settled = result.t >= 60.0
    payload = np.std(result.outputs["payload_gust_w"][settled])
    assert payload < 0.5 * np.std(result.outputs["gust_w"][settled])


def test_the_standard_forms_at_low_and_high_altitude():
    """MIL-F-8785C: at 500 ft L_w = h, L_u = h / (0.177 + 0.000823 h)^1.2 and sigma_w =
    0.1 W20 (moderate: 30 kt); above 2000 ft L = 1750 ft and sigma from the moderate
    exceedance curve (10.6 ft/s at 3750 ft); MIL-HDBK-1797 halves L_v and L_w."""
    settings = Turbulence(model="dryden", intensity="moderate")
    h = np.array([500.0, 3750.0]) * FOOT
    sigma, scale = standard_forms(settings, h)
    factor = 0.177 + 0.000823 * 500.0
    assert scale[0, 2] == pytest.approx(500.0 * FOOT)
    assert scale[0, 0] == pytest.approx(500.0 / factor**1.2 * FOOT)
    assert sigma[0, 2] == pytest.approx(0.1 * 30 * 1852 / 3600)
    assert sigma[0, 0] == pytest.approx(sigma[0, 2] / factor**0.4)
    np.testing.assert_allclose(scale[1], 1750.0 * FOOT)
    np.testing.assert_allclose(sigma[1], 10.6 * FOOT)
    handbook = scale_lengths_in_edition(
        Turbulence(model="dryden", intensity="moderate", edition="MIL-HDBK-1797"), scale)
    np.testing.assert_allclose(handbook[:, 1:], scale[:, 1:] / 2)
    # between 1000 and 2000 ft both are linear in height
    mid = standard_forms(settings, np.array([1500.0 * FOOT]))
    ends = standard_forms(settings, np.array([1000.0, 2000.0]) * FOOT)
    np.testing.assert_allclose(mid[0][0], ends[0].mean(axis=0))
    np.testing.assert_allclose(mid[1][0], ends[1].mean(axis=0))


def _turbulent(tow: dict | None = None, **turbulence) -> tc.Case:
    """A steady tow (no speed step) through turbulence for 600 s."""
    settings = {"model": "dryden", "intensity": "moderate", "seed": 1, **turbulence}
    return case_with(tow={"altitude": 3000.0, **(tow or {})},
                     maneuver={"duration": 600.0, "aircraft_acceleration": []},
                     environment={"turbulence": settings})


def test_the_same_seed_gives_the_same_run_bit_for_bit():
    case = _turbulent()
    one, two = tc.run(case, "improved"), tc.run(case, "improved")
    assert np.array_equal(one.tip_below, two.tip_below)
    other = tc.run(case.updated({"environment": {"turbulence": {"seed": 2}}}), "improved")
    assert not np.array_equal(one.tip_below, other.tip_below)


@pytest.mark.parametrize(("turbulence", "tow", "message"), [
    ({"model": "drydn", "intensity": "light"}, {"altitude": 3000.0},
     "environment.turbulence.model = 'drydn'"),
    ({"model": "dryden", "intensity": "strong"}, {"altitude": 3000.0},
     "environment.turbulence.intensity = 'strong'"),
    ({"model": "dryden", "sigma": [1.0, 1.0]}, {"altitude": 3000.0},
     "environment.turbulence.sigma: [1.0, 1.0]: must be 3 positive numbers"),
    ({"model": "dryden", "sigma": [1.0, -1.0, 1.0]}, {"altitude": 3000.0},
     "sigma = [1.0, -1.0, 1.0]: must be 3 positive numbers"),
    ({"model": "dryden", "intensity": "light", "scale_length": [1.0, 0.0, 1.0]},
     {"altitude": 3000.0}, "scale_length = [1.0, 0.0, 1.0]: must be 3 positive numbers"),
    ({"model": "dryden", "intensity": "light", "sigma": [1.0, 1.0, 1.0]},
     {"altitude": 3000.0}, "intensity and sigma both given"),
    ({"model": "dryden", "intensity": "light"}, {}, "environment.turbulence needs "
     "tow.altitude"),
    ({"model": "dryden", "intensity": "light"}, {"altitude": -5.0},
     "tow.altitude = -5.0: Input should be greater than or equal to 0"),
])
def test_bad_turbulence_is_one_line_naming_the_key(turbulence, tow, message):
    with pytest.raises(CaseFileError) as info:
        case_with(tow=tow, environment={"turbulence": turbulence})
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_a_turning_grid_keeps_what_its_two_cutoffs_leave():
    """docs/turbulence.md: on a turning path's grid (10 m, von Kármán, L = 533 m, 1600 m
    deep, 3 km square plus margins; the periodic box shifts the figure by about 1 % with
    its size) the field keeps 94.9 % of u's variance (5.1 % lost) and 94.4 % of w's
    (5.6 %).  Held to the standard's own 1-D tails, written here: u loses its
    longitudinal tail beyond the cutoff along east and its transverse tail along north,
    so what it keeps lies between one minus their sum and one minus the larger (w: its
    transverse tail both ways)."""
    field = generate(Turbulence(model="von_karman", intensity="moderate", seed=1), 3000.0,
                     1600.0, (-1500.0, 1500.0), (-1500.0, 1500.0))
    scale = 1750.0 * FOOT

    def tail(c: int) -> float:
        return quad(lambda w: mil_f_8785c("von_karman", c, scale, w), CUTOFF, np.inf,
                    limit=400)[0]

    for c, along, across, printed in ((0, tail(0), tail(1), 0.949), (2, tail(2), tail(2),
                                                                      0.944)):
        kept = float(field.retained[-1, c])
        assert 1.0 - along - across <= kept <= 1.0 - max(along, across), c
        assert kept == pytest.approx(printed, abs=0.0006), c
