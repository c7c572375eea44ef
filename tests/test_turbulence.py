"""Standard turbulence: the generated field's statistics against the standards' spectra,
the frozen-field delay on a run, reproducibility and bad input (docs/turbulence.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

import towcable as tc
from towcable.case.errors import CaseFileError
from towcable.case.params import Turbulence
from towcable.case.turbulence import (
    FOOT,
    SHORTEST_WAVELENGTH_SAMPLES,
    generate,
    scale_lengths_in_edition,
    standard_forms,
    unit_spectrum,
)

from .conftest import case_with

SIGMA = (2.0, 1.5, 1.0)
SCALE = (300.0, 200.0, 150.0)
SEEDS = range(8)
SPAN = 300_000.0  # [m] of track per seed: 1000 longitudinal scale lengths


def _fields(model: str) -> list:
    """Single-height fields (the depth is within one layer) of SEEDS seeds."""
    return [generate(Turbulence(model=model, sigma=SIGMA, scale_length=SCALE, seed=s),
                     altitude=2000.0, depth=1.0, span=SPAN) for s in SEEDS]


def _values(field, c: int) -> np.ndarray:
    """Component ``c`` of the field at its samples (the B-spline through them)."""
    xi = field.start + field.spacing * np.arange(field.unit.shape[1])
    return field.sample(xi, np.full(xi.shape, field.altitude))[:, c]


def _retained(model: str, c: int, field) -> float:
    """The variance fraction the band limit keeps (the spectrum up to the cutoff)."""
    from scipy.integrate import quad

    cutoff = 2 * math.pi / (SHORTEST_WAVELENGTH_SAMPLES * field.spacing)
    return quad(lambda w: unit_spectrum(model, c, SCALE[c], np.array(w)), 0, cutoff,
                limit=200)[0]


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_the_field_has_the_set_variance(model):
    """Over 8 seeds x 1000 scale lengths the variance of each component is sigma^2 times
    the fraction below the cutoff (99.5-99.8 % here) within 3 % (the estimate's own
    scatter is about 1.6 % for u, less for v and w)."""
    fields = _fields(model)
    for c in range(3):
        values = np.concatenate([_values(f, c) for f in fields])
        expected = SIGMA[c] ** 2 * _retained(model, c, fields[0])
        assert values.var() == pytest.approx(expected, rel=0.03)


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_the_field_has_the_standards_spectrum(model):
    """Welch estimates (8 seeds x 13 segments of 4096 samples), averaged over bands of
    16 bins, lie within 4 standard errors of the one-sided spectrum from 4 bins up to
    half the cutoff (the standard error of a band, 1 / sqrt(segments x 8): adjacent Hann
    bins are correlated, so counted as half as many)."""
    fields = _fields(model)
    dx = fields[0].spacing
    for c in range(3):
        spectra = []
        for f in fields:
            omega_hz, psd = welch(_values(f, c), fs=1.0 / dx, nperseg=4096)
            spectra.append(psd)
        wavenumber = 2 * math.pi * omega_hz  # [rad/m]; welch's PSD is per cycle/m
        estimate = np.mean(spectra, axis=0) / (2 * math.pi)
        segments = len(fields) * (2 * fields[0].unit.shape[1] // 4096 - 1)
        top = int(np.searchsorted(wavenumber,
                                  math.pi / (SHORTEST_WAVELENGTH_SAMPLES * dx)))
        ratio = estimate[4:top] / (SIGMA[c] ** 2 * unit_spectrum(model, c, SCALE[c],
                                                                 wavenumber[4:top]))
        bands = ratio[: ratio.size // 16 * 16].reshape(-1, 16).mean(axis=1)
        assert np.max(np.abs(bands - 1.0)) < 4.0 / math.sqrt(segments * 8)


def test_the_along_track_integral_scale_is_L():
    """Dryden u: the integral of the autocorrelation out to 6 L is L (1 - e^-6) within
    6 % (the estimate's scatter over 2400 scale lengths is about 3 %)."""
    fields = _fields("dryden")
    f0 = fields[0]
    lags = int(6 * SCALE[0] / f0.spacing)
    acf = np.zeros(lags)
    for f in fields:
        u = _values(f, 0)
        spectrum = np.fft.rfft(u - u.mean())
        full = np.fft.irfft(np.abs(spectrum) ** 2, n=u.size)[:lags] / u.size
        acf += full / full[0]
    acf /= len(fields)
    integral = f0.spacing * (acf.sum() - 0.5 * acf[0])
    assert integral == pytest.approx(SCALE[0] * (1 - math.exp(-6.0)), rel=0.06)


def test_von_karman_falls_at_minus_five_thirds():
    """With L = 1 km, between 8 and 60 over L (below half the cutoff) the von Kármán
    spectra fall as Omega^(-5/3): a log-log fit to Welch estimates gives -5/3 within
    0.05 (the exact spectra's own mean slope there is -1.65)."""
    fields = [generate(Turbulence(model="von_karman", sigma=SIGMA, scale_length=(1e3,) * 3,
                                  seed=s), altitude=2000.0, depth=1.0, span=SPAN)
              for s in SEEDS]
    dx = fields[0].spacing
    for c in range(3):
        omega_hz, psd = welch(np.concatenate([_values(f, c) for f in fields]),
                              fs=1.0 / dx, nperseg=8192)
        wavenumber = 2 * math.pi * omega_hz
        band = (wavenumber * 1e3 > 8.0) & (wavenumber * 1e3 < 60.0)
        slope = np.polyfit(np.log(wavenumber[band]), np.log(psd[band]), 1)[0]
        assert slope == pytest.approx(-5.0 / 3.0, abs=0.05)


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


def test_gusts_reach_the_payload_at_the_frozen_field_delay():
    """On 600 s runs in moderate turbulence the cross-correlation of u at the aircraft
    and at the payload peaks (parabola through the largest sample) at the payload's
    distance behind over the airspeed, within 0.5 s, for each of three seeds.  A light
    payload at 80 m/s trails 1490 m behind and only 145 m below, so the two heights stay
    correlated (the vertical coherence exp(-145 / 533) ~ 0.76 at long wavelengths)."""
    for seed in range(3):
        case = _turbulent(tow={"speed": 80.0}, seed=seed).updated(
            {"payload": {"mass": 10.0}})
        result = tc.run(case, "single")
        assert result.success
        a, p = result.outputs["gust_u"], result.outputs["payload_gust_u"]
        a, p = a - a.mean(), p - p.mean()
        xcorr = np.array([np.dot(a[: a.size - k], p[k:]) / (a.size - k)
                          for k in range(80)])
        k = int(np.argmax(xcorr))
        y0, y1, y2 = xcorr[k - 1: k + 2]
        dt = result.t[1] - result.t[0]
        peak = (k + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)) * dt
        delay = float(np.mean(result.tip_behind)) / case.tow.speed
        assert delay == pytest.approx(18.66, abs=0.05)
        assert abs(peak - delay) < 0.5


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
