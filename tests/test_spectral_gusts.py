"""The spectral gust response: its gust cross-spectra held to the isotropic correlation
functions written here, and its answer held to the Monte Carlo of the same field (the
gust table's rows, Dryden and von Kármán), with the standard error from the spectrum
(Bartlett) rather than from three seeds' scatter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from towcable.analysis.spectral_gusts import point_spectra, spectral_study
from towcable.case.params import Turbulence

from .conftest import assert_within_three_errors, case_with

L = 1750.0 * 0.3048  # the standard's scale above 2000 ft [m]


def dryden_f(r):
    return np.exp(-r / L)


def dryden_g(r):
    return (1.0 - r / (2.0 * L)) * np.exp(-r / L)


def covariance(spectra, i, j):
    """``E[g_i(t) g_j(t)]``: the two-sided cross-spectrum integrated (S(-w) = conj S(w))."""
    return 2.0 * float(np.real(np.trapezoid(spectra.S[:, i, j], spectra.omega)))


def test_the_point_cross_spectra_are_the_isotropic_correlations():
    # points on the planes (no mix), a 2 m grid (the cut leaves 0.15 % of the variance)
    settings = Turbulence(model="dryden", sigma=(1.0, 1.0, 1.0), resolution=2.0,
                          layer_spacing=50.0)
    forward = np.array([0.0, -200.0, 0.0, -200.0])
    up = np.array([-400.0, -400.0, -200.0, -200.0])
    spectra = point_spectra(settings, 3000.0, 600.0, forward, up, 45.0, points=4000)
    n = forward.size
    u, w = (lambda p: p), (lambda p: n + p)
    assert covariance(spectra, u(0), u(0)) == pytest.approx(1.0, abs=4e-3)
    assert covariance(spectra, w(0), w(0)) == pytest.approx(1.0, abs=4e-3)
    # along track 200 m (point 1 is 200 m behind point 0): f for u, g for w
    r = 200.0
    assert covariance(spectra, u(0), u(1)) == pytest.approx(dryden_f(r), abs=4e-3)
    assert covariance(spectra, w(0), w(1)) == pytest.approx(dryden_g(r), abs=4e-3)
    # vertical 200 m: g for u, f for w; no u-w correlation on the axes
    assert covariance(spectra, u(0), u(2)) == pytest.approx(dryden_g(r), abs=4e-3)
    assert covariance(spectra, w(0), w(2)) == pytest.approx(dryden_f(r), abs=4e-3)
    assert abs(covariance(spectra, u(0), w(2))) < 2e-3
    # diagonal: from point 1 to point 2 is 200 m ahead and 200 m up
    rr = math.hypot(200.0, 200.0)
    uw = (dryden_f(rr) - dryden_g(rr)) * 200.0 * 200.0 / rr**2
    assert uw > 0.05
    assert covariance(spectra, u(1), w(2)) == pytest.approx(uw, abs=4e-3)
    assert covariance(spectra, w(1), u(2)) == pytest.approx(uw, abs=4e-3)
    assert covariance(spectra, u(2), w(1)) == pytest.approx(uw, abs=4e-3)
    assert covariance(spectra, u(0), w(3)) == pytest.approx(-uw, abs=4e-3)


def _gust_case(speed, intensity, model="dryden"):
    return case_with(tow={"altitude": 3000.0, "speed": speed}, cable={"elements": 10},
                     maneuver={"duration": 600.0, "aircraft_acceleration": []},
                     environment={"turbulence": {"model": model, "intensity": intensity}})


def test_von_karman_spectral_answer_equals_its_monte_carlo(tmp_path):
    """docs/turbulence.md: the gust table's 45 m/s moderate row in von Kármán
    turbulence, 3 seeds x 600 s."""
    from towcable.sweeps.gust_study import run_gust_study

    case = _gust_case(45.0, "moderate", "von_karman")
    study = run_gust_study(case, tmp_path / "gusts", 3, workers=1)
    assert_within_three_errors(study, spectral_study(case), 3)


def test_the_planes_linear_mix_reddens_the_spectrum_between_planes():
    """docs/turbulence.md: at the default 100 m planes the simple model's payload (a third
    of the way between planes) meets u and w with 8.5 % and 5.8 % more power at long
    wavelengths than the standard's, and its tip RMS is 3.6 % above the prediction from
    the standard's spectrum (5.06 m against 4.88 m)."""
    from towcable.analysis.gusts import predict
    from towcable.analysis.spectral_gusts import spectral_response
    from towcable.api import linearize
    from towcable.case.turbulence import field_depth, standard_forms, unit_spectrum

    case = _gust_case(45.0, "light")
    lm = linearize(case, "single")
    settings = case.environment.turbulence
    dist = lm.disturbance
    spectra = point_spectra(settings, 3000.0, field_depth(settings, case.cable.length),
                            dist.forward, dist.up, 45.0)
    height = np.array([3000.0 + dist.up[0]])
    sigma, scale = (v[0] for v in standard_forms(settings, height))
    low = spectra.omega < 0.01
    for k, comp, excess in ((0, 0, 0.085), (1, 2, 0.058)):
        standard = sigma[comp] ** 2 * unit_spectrum("dryden", comp, scale[comp],
                                                    spectra.omega[low] / 45.0) / 45.0 / 2.0
        ratio = np.real(spectra.S[low, k, k]) / standard
        assert ratio == pytest.approx(1.0 + excess, abs=0.003)
    spectral = spectral_response(case, lm).rms["tip_below"]
    assert spectral == pytest.approx(5.06, abs=0.006)
    assert predict(case, "single").tip_below_rms == pytest.approx(4.88, abs=0.006)


def test_gusts_method_spectral_writes_its_summary_and_refuses_a_circle(tmp_path):
    import json

    from typer.testing import CliRunner

    from towcable.cli import app

    case = tmp_path / "case.toml"
    case.write_text('[tow]\naltitude = 3000.0\n[cable]\nelements = 10\n[maneuver]\n'
                    'duration = 600.0\naircraft_acceleration = []\n'
                    '[environment.turbulence]\nmodel = "dryden"\nintensity = "light"\n')
    out = tmp_path / "gusts"
    done = CliRunner().invoke(app, ["gusts", str(case), "--method", "spectral", "--out",
                                    str(out)])
    assert done.exit_code == 0, done.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == "spectral"
    cable = summary["models"]["multi"]
    assert cable["record_s"] == 500.0
    assert cable["tip_below_record_rms_m"] == pytest.approx(21.58, abs=0.006)
    assert cable["tip_below_record_rms_error_m"] > 0.0
    assert cable["top_tension_rms_N"] == pytest.approx(38.35, abs=0.006)
    assert (out / "gusts.png").stat().st_size > 10_000
    circle = tmp_path / "circle.toml"
    circle.write_text('[tow]\naltitude = 3000.0\npath = "circle"\nturn_radius = 2000.0\n'
                      '[environment.turbulence]\nmodel = "dryden"\nintensity = "light"\n')
    bad = CliRunner().invoke(app, ["gusts", str(circle), "--method", "spectral", "--out",
                                   str(tmp_path / "bad")])
    assert bad.exit_code == 2 and "straight tows only" in bad.output
    assert len(bad.output.strip().splitlines()) == 1
