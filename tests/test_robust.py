"""The robust tip-height design (Glover-McFarlane loop shaping): the synthesis against
closed forms, its certificate on the cable, how it flies, and the envelope map."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import towcable as tc
from towcable.control.certificate import certify, loop_margins, loop_on, measured_plant
from towcable.control.gap import StateSpacePlant
from towcable.control.linearize import linearize
from towcable.control.margins import closed_loop_matrix, stability_margin
from towcable.control.robust import design_robust, loop_shaping_controller, reference_filter
from towcable.studies.control import run_study

from .conftest import assert_certificate, case_with

ROBUST = {"controller": "robust"}


def test_the_synthesis_reaches_the_closed_form_margin_of_an_integrator():
    """For P = 1/s the best margin is 1/sqrt(2) (both Riccati solutions are 1,
    gamma_min = sqrt(2)); for P = k/(s + a) it is 1/sqrt(1 + XZ) with
    X = (sqrt(a^2 + k^2) - a) / k^2 and Z = sqrt(a^2 + k^2) - a (the scalar Riccati
    equations solved by hand).  The central controller's margin, evaluated independently
    on a frequency sweep, is at least 1 / gamma and the loop is stable in positive
    feedback."""
    omega = np.geomspace(1e-4, 1e4, 4000)
    for k, a_pole in ((1.0, 0.0), (2.0, 0.5), (0.3, 3.0)):
        a, b, c = np.array([[-a_pole]]), np.array([[k]]), np.array([[1.0]])
        ak, bk, ck, gamma_min = loop_shaping_controller(a, b, c, 1.1)
        # X: -2 a X - k^2 X^2 + 1 = 0 and Z: -2 a Z - Z^2 + k^2 = 0, the positive roots
        x = (math.sqrt(a_pole**2 + k**2) - a_pole) / k**2
        z = math.sqrt(a_pole**2 + k**2) - a_pole
        assert gamma_min == pytest.approx(math.sqrt(1.0 + x * z), rel=1e-9)
        if a_pole == 0.0:
            assert 1.0 / gamma_min == pytest.approx(1.0 / math.sqrt(2.0), rel=1e-12)
        plant = StateSpacePlant(a, b, c, np.zeros((1, 1)))
        controller = StateSpacePlant(ak, bk, ck, np.zeros((1, 1)))
        poles = np.linalg.eigvals(closed_loop_matrix(plant, controller))
        assert np.all(poles.real < 0)
        margin = stability_margin(plant, controller, omega)
        assert 1.0 / (1.1 * gamma_min) - 1e-6 <= margin <= 1.0 / gamma_min + 1e-6


def test_the_reference_filter_is_the_third_order_step():
    """1 / (T s + 1)^3: the step response 1 - e^-x (1 + x + x^2 / 2), x = t / T, checked
    against python-control's simulation of the filter."""
    import control

    t = np.linspace(0.0, 60.0, 601)
    _, y = control.step_response(control.tf([1.0], [7.0, 1.0]) ** 3, t)
    ours = np.array([reference_filter(v, 7.0) for v in t])
    assert np.max(np.abs(ours - np.asarray(y).ravel())) < 1e-6
    assert reference_filter(-1.0, 7.0) == 0.0 and reference_filter(3.0, 0.0) == 1.0


def test_the_gain_margin_puts_a_pole_on_the_unit_circle():
    """The certificate's gain margin, read off the loop's frequency response, is where the
    closed loop on the cable (its eigenvalues, computed apart) reaches the unit circle:
    scaled by the margin the largest pole has |z| = 1; a little inside it stays stable.
    Checked for the LQR on improved (a conditionally stable loop: the margin is a
    reduction) and the robust design on single."""
    case = tc.builtin_case()
    cable = linearize(case, "multi")
    from towcable.control.lqr import design

    for d in (design(case, "improved"),
              design_robust(case.updated({"control": ROBUST}), linearize(case, "single"))):
        loop = loop_on(d, cable)
        k = loop.controller.sampled()
        gm, pm, delay = loop_margins(k, loop.on_cable)
        assert gm is not None and pm is not None and delay is not None

        def largest(factor: float, k=k, loop=loop) -> float:
            scaled = type(k)(k.A, k.B, k.C * factor, k.D * factor, k.dt)
            return float(np.abs(np.linalg.eigvals(
                closed_loop_matrix(loop.on_cable, scaled))).max())

        assert largest(gm) == pytest.approx(1.0, abs=2e-4)
        inside = gm * 1.05 if gm < 1.0 else gm * 0.95
        assert largest(inside) < 1.0


@pytest.mark.slow
def test_the_robust_designs_of_docs_control_md():
    """docs/control.md's robust rows (Table 1, 45 m/s, the 100 m raise): both designs
    certified on the cable, the design on single settling within 1.3x of its own
    prediction (measured 1.01x; the LQR on single 2.9x), every printed figure."""
    summary = run_study(case_with(control=ROBUST)).summary()["designs"]
    rows = {"improved": ((42.3, 43.0), (0.49, 1.26), (0.308, 0.161, 0.9978, 0.130, 35.9,
                                                       1.45)),
            "single": ((43.5, 43.9), (0.08, 1.02), (0.319, 0.195, 0.9978, 0.166, 34.8,
                                                     1.53))}
    for name, (settling, overshoot, cert_figures) in rows.items():
        block = summary[name]
        for kind, s_value, o_value in zip(("predicted", "truth"), settling, overshoot,
                                          strict=True):
            assert block[kind]["settling_time_s"] == pytest.approx(s_value, abs=0.15)
            assert block[kind]["max_overshoot_m"] == pytest.approx(o_value, abs=0.051)
            assert block[kind]["final_error_m"] < 0.06
            assert block[kind]["max_reel_rate_m_s"] < 6.0  # within the 10 m/s limit
        cert = block["certificate"]
        assert_certificate(cert, cert_figures)
        assert cert["certified"] and cert["stable_on_cable"]
        assert cert["plant"].startswith("shaped")
    single = summary["single"]
    ratio = single["truth"]["settling_time_s"] / single["predicted"]["settling_time_s"]
    assert ratio < 1.3


def test_a_design_pushed_too_hard_is_not_certified_and_is_unstable_on_the_cable():
    """docs/control.md: a loop shape with a tight tip weight (2.5 m), a slow integral
    corner and a light reel-rate weight: b(P, K) on single is below its gap to the cable,
    so it is not certified, and closed on the cable's linearisation it is unstable (the
    certificate's warning was real)."""
    case = case_with(control={"controller": "robust", "robust": {
        "tip_error_scale": 2.5, "integral_corner": 0.1, "reel_rate_scale": 10.0}})
    cert = certify(design_robust(case, linearize(case, "single")),
                   linearize(case, "multi"))["certificate"]
    assert cert["stability_margin"] == pytest.approx(0.308, abs=6e-4)
    assert cert["nu_gap"] == pytest.approx(0.478, abs=6e-4)
    assert not cert["certified"] and not cert["stable_on_cable"]
    assert cert["largest_pole_modulus_on_cable"] == pytest.approx(1.0060, abs=6e-5)


def test_the_robust_design_in_turbulence_holds_the_tip_as_well_as_the_improved_lqr():
    """docs/control.md's turbulence rows (Table 1, 45 m/s, moderate Dryden, seed 1,
    n = 12, 400 s holding the tip): the robust design on single holds the cable's tip to
    5.88 m RMS, within 10 % of (here below) the improved LQR's 9.44 m (tested in
    test_control.py); its own prediction, 1.33 m, is as optimistic as the single model's
    gust response (docs/turbulence.md)."""
    case = case_with(tow={"altitude": 3000.0}, cable={"elements": 12},
                     environment={"turbulence": {"model": "dryden", "intensity": "moderate",
                                                 "seed": 1}},
                     control={"tip_below_step": 0.0, "duration": 400.0, **ROBUST},
                     maneuver={"duration": 400.0, "aircraft_acceleration": []})
    single = run_study(case).summary()["designs"]["single"]
    assert single["truth"]["tip_below_rms_error_m"] == pytest.approx(5.88, abs=0.01)
    assert single["predicted"]["tip_below_rms_error_m"] == pytest.approx(1.33, abs=0.01)
    assert single["truth"]["tip_below_rms_error_m"] < 1.1 * 9.44
    assert single["truth"]["top_tension_range_N"] == pytest.approx(577.3, abs=1.0)
    assert single["certificate"]["certified"]


def test_control_envelope_maps_every_certificate(tmp_path):
    """`towcable control --envelope`: the map's files, one CSV row per point and design,
    and (docs/control.md) the robust designs certified and stable at every point of the
    default grid; the LQRs (mapped without flying them) certified nowhere and stable
    everywhere; --speeds without --envelope is refused in one line, and nothing is
    written."""
    from typer.testing import CliRunner

    from towcable.analysis.certificate_envelope import certificate_envelope
    from towcable.cli import app
    from towcable.control.lqr import design

    runner = CliRunner()
    case = tmp_path / "case.toml"
    case.write_text('[control]\ncontroller = "robust"\nduration = 30.0\n')
    out = tmp_path / "robust"
    done = runner.invoke(app, ["control", str(case), "--out", str(out), "--envelope"])
    assert done.exit_code == 0, done.output
    assert {"certificate_envelope.csv", "certificate_envelope.png"} <= {
        p.name for p in out.iterdir()}
    env = json.loads((out / "summary.json").read_text())["envelope"]
    assert len(env["speeds_m_s"]) == 5 and len(env["cable_lengths_m"]) == 5
    for name in ("improved", "single"):
        block = env["designs"][name]
        assert np.all(np.array(block["certified"], dtype=bool)), name
        assert np.all(np.array(block["stable_on_cable"], dtype=bool))
    rows = (out / "certificate_envelope.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 25
    table1 = tc.builtin_case()
    lqr = certificate_envelope(table1, {m: design(table1, m) for m in ("improved", "single")})
    for name in ("improved", "single"):
        assert np.all(lqr.certified[name] == 0.0) and np.all(lqr.stable[name] == 1.0)
        assert 0.61 <= np.min(lqr.gaps[name]) and np.max(lqr.gaps[name]) <= 0.80
    single = json.loads((out / "summary.json").read_text())["envelope"]["designs"]["single"]
    gaps = np.array(single["nu_gap"], dtype=float)
    assert 0.125 <= gaps.min() and gaps.max() <= 0.275  # docs: 0.13-0.27 against 0.319
    bad = runner.invoke(app, ["control", str(case), "--out", str(tmp_path / "x"),
                              "--speeds", "40,50"])
    assert bad.exit_code != 0 and "--envelope" in bad.output
    assert len(bad.output.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


def test_bad_robust_settings_are_one_line(tmp_path):
    """The robust design commands the reel alone, and gamma_factor must exceed 1."""
    from typer.testing import CliRunner

    from towcable.cli import app

    runner = CliRunner()
    case = tmp_path / "case.toml"
    for text, words in (
            ('controller = "robust"\ninputs = ["reel_acceleration", '
             '"aircraft_acceleration"]\n', "reel alone"),
            ('controller = "robust"\n[control.robust]\ngamma_factor = 1.0\n',
             "gamma_factor")):
        case.write_text("[control]\n" + text)
        done = runner.invoke(app, ["control", str(case), "--out", str(tmp_path / "o")])
        assert done.exit_code != 0 and words in done.output, done.output
        assert len(done.output.strip().splitlines()) == 1, done.output


def test_the_measured_plant_reads_a_subset():
    """The robust design's plant reads the tip below and the reel rate: the rows of the
    full measured plant, the same sampled system."""
    case = tc.builtin_case()
    lm = linearize(case, "single")
    full = measured_plant(lm, (1,), 0.1)
    part = measured_plant(lm, (1,), 0.1, ("tip_below", "reel_rate"))
    s = np.array([0.3j, 0.05 + 0.01j])
    assert np.allclose(part.at(s), full.at(s)[:, [1, 5], :], rtol=1e-10, atol=1e-12)


def test_the_band_where_the_loop_crosses_over_is_where_the_models_agree():
    """docs/control.md, why the loop shape: the tip below per metre reeled, from each
    model's frequency response, is 0.83-1.02 in magnitude and within 16 deg in phase
    between 0.07 and 0.3 rad/s for single, improved and the cable; at rest the cable's is
    0.44 and single's 0.98 (the statics: the cable's tip also moves back)."""
    from towcable.control.frequency import frequency_response

    case = tc.builtin_case()
    omega = np.geomspace(0.07, 0.3, 40)
    for model in ("single", "improved", "multi"):
        h = frequency_response(linearize(case, model), omega, ("reel_acceleration",),
                               ("tip_below", "cable_length"))
        ratio = h[:, 0, 0] / h[:, 1, 0]
        assert np.all((np.abs(ratio) > 0.83) & (np.abs(ratio) < 1.02)), model
        assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 16.0, model
        rest = frequency_response(linearize(case, model), np.array([1e-4]),
                                  ("reel_acceleration",), ("tip_below", "cable_length"))
        at_rest = abs(rest[0, 0, 0] / rest[0, 1, 0])
        if model == "multi":
            assert at_rest == pytest.approx(0.44, abs=0.006)
        if model == "single":
            assert at_rest == pytest.approx(0.98, abs=0.006)


def test_simulate_flies_the_robust_controller(tmp_path):
    """`simulate --controller robust` flies the case's robust design on --model for the
    maneuver's duration: the tip rises toward the 100 m raise."""
    from typer.testing import CliRunner

    from towcable.cli import app

    case = tmp_path / "case.toml"
    case.write_text("[control]\nduration = 60.0\n[maneuver]\nduration = 60.0\n")
    out = tmp_path / "run"
    done = CliRunner().invoke(app, ["simulate", str(case), "--model", "single",
                                    "--controller", "robust", "--out", str(out),
                                    "--no-plot"])
    assert done.exit_code == 0, done.output
    rows = (out / "timeseries.csv").read_text().splitlines()
    header = rows[0].split(",")
    below = header.index("tip_below_m")
    first, last = float(rows[1].split(",")[below]), float(rows[-1].split(",")[below])
    assert first - last == pytest.approx(100.0, abs=3.0)  # settled near the raise by 60 s
