"""The calibration true to the cable's dynamics (docs/calibration.md, "True to gusts"):
the swing-damping schedule puts the link's slowest mode on the cable's across speeds, the
gust terms put its gust response on the cable's (every row of the gust table is in
tests/test_gusts.py), and the held-out steps stay where the step fit had them."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

import towcable as tc
from towcable.analysis import gust_calibration as gc
from towcable.control.linearize import linearize
from towcable.matching import calibration as cb
from towcable.matching.schedule import SwingDamping

from .conftest import case_with


def test_the_swing_follows_the_cables_slowest_mode_across_speeds(full_calibration):
    """docs/calibration.md: the link's slowest swing mode within 10 % of the cable's
    slowest mode at 0.8-1.4 times the case's speed (measured -8.1, -6.7, -2.5 and +5.2 %)
    and at 60 m/s (+2.1 %); the same gains without the schedule are 18 % off at 60 m/s."""
    case = tc.builtin_case()
    assert full_calibration.damping.exponent == pytest.approx(0.548, abs=0.005)
    assert full_calibration.damping.reference_speed == case.tow.speed
    errors = np.exp(gc.CableSwing(case).residuals(full_calibration)) - 1.0
    np.testing.assert_allclose(errors, [-0.081, -0.067, -0.025, 0.052], atol=0.002)
    assert np.all(np.abs(errors) < 0.1)

    def off_at_60(calibration):
        return (gc.swing_mode(case, calibration, 60.0).real
                / gc.cable_slowest_mode(case, 60.0).real - 1.0)

    assert off_at_60(full_calibration) == pytest.approx(0.021, abs=0.002)
    assert off_at_60(replace(full_calibration, damping=SwingDamping())) > 0.15
    # the swing block's eigenvalue is one of the whole linear model's (nothing the block
    # feeds drives it back)
    lm = linearize(case, "improved", speed=60.0, calibration=full_calibration)
    swing = gc.swing_mode(case, full_calibration, 60.0)
    assert np.min(np.abs(lm.eigenvalues() - swing)) < 1e-9


def test_the_held_out_steps_stay_where_the_step_fit_had_them(full_calibration):
    """docs/calibration.md's table: the calibrated model's max tip error on the held-out
    maneuvers, % of L (0.381, 0.340, 0.186, 0.406; the step fit alone: 0.32, 0.38, 0.20,
    0.41), and the fit's figures."""
    rows = {r["maneuver"]: r["calibrated"]["max_error_percent"]
            for r in full_calibration.validation}
    measured = [rows["deceleration -10 m/s"], rows["large step +20 m/s"],
                rows["doublet +-5 m/s"], rows["reel payout 100 m"]]
    np.testing.assert_allclose(measured, [0.381, 0.340, 0.186, 0.406], atol=0.002)
    fit = full_calibration.fit
    assert (fit.k1, fit.k2, fit.lag) == (pytest.approx(-6.92, abs=0.01),
                                         pytest.approx(3.78e4, abs=50.0),
                                         pytest.approx(8.55, abs=0.01))
    assert fit.rms_m == pytest.approx(0.798, abs=0.002)
    assert "swing exponent n = 0.548" in fit.message


def test_the_gust_fit_meets_the_cables_rms_at_its_speeds(full_calibration):
    """docs/calibration.md: the gust terms, and the calibrated model's stationary tip RMS
    against the cable's at the fit's speeds (moderate Dryden at 3000 m) within 0.5 %
    (measured -0.5, +0.2, +0.4 and -0.1 %)."""
    g = full_calibration.gust
    assert g is not None
    assert (g.admittance_u, g.admittance_w) == (pytest.approx(0.737, abs=0.002),
                                                pytest.approx(0.936, abs=0.002))
    assert (g.breathing_u, g.breathing_w) == (pytest.approx(5.9e-4, abs=2e-5),
                                              pytest.approx(2.66e-3, abs=2e-5))
    assert g.breathing_frequency == pytest.approx(0.258, abs=0.002)
    report = full_calibration.gust_fit
    assert report is not None and report["altitude_m"] == 3000.0
    for row in report["speeds_m_s"].values():
        for output in ("tip_behind", "tip_below"):
            ratio = row[f"{output}_rms_m"] / row[f"cable_{output}_rms_m"]
            assert abs(ratio - 1.0) < 0.005, (output, ratio)


def test_still_air_does_not_see_the_gust_terms(full_calibration):
    """In still air the breathing stays at rest: the calibrated run with its gust terms is
    the run without them (the kernel's mode 2 against mode 1; they differ only in the
    error norm's unused states: measured 1.3e-4 m of 1200 m)."""
    case = tc.builtin_case()
    with_terms = tc.run(case, "improved", calibration=full_calibration)
    without = tc.run(case, "improved", calibration=replace(full_calibration, gust=None))
    assert with_terms.success and without.success
    for name in ("tip_behind", "tip_below"):
        assert np.max(np.abs(with_terms.outputs[name] - without.outputs[name])) < 1e-3
    assert np.ptp(with_terms.tip_behind) > 10.0  # the maneuver moved it


def test_the_calibration_file_carries_the_dynamics(full_calibration, tmp_path):
    """The JSON keeps the schedule and the gust terms: the loaded calibration flies the
    same run in turbulence; a version 2 file (before them) reads as eq. 21 as printed."""
    case = case_with(tow={"altitude": 3000.0},
                     maneuver={"duration": 200.0, "aircraft_acceleration": []},
                     environment={"turbulence": {"model": "dryden", "intensity": "moderate"}})
    path = tmp_path / "cal.json"
    path.write_text(full_calibration.to_json())
    loaded = cb.load_calibration(path)
    assert loaded.damping == full_calibration.damping
    assert loaded.gust == full_calibration.gust
    a = tc.run(case, "improved", calibration=full_calibration)
    b = tc.run(case, "improved", calibration=loaded)
    np.testing.assert_allclose(a.tip_below, b.tip_below, atol=1e-9)
    assert np.ptp(a.tip_below) > 10.0  # the gusts moved it
    old = json.loads(path.read_text())
    for key in ("swing_damping", "gust", "gust_fit"):
        del old[key]
    old["version"] = 2
    path.write_text(json.dumps(old))
    earlier = cb.load_calibration(path)
    assert earlier.damping == SwingDamping() and earlier.gust is None


def test_the_calibrate_command_reports_the_dynamics(full_calibration, tmp_path,
                                                    monkeypatch):
    """`towcable calibrate` prints the swing-damping schedule and the gust fit."""
    from typer.testing import CliRunner

    from towcable.cli import app

    monkeypatch.setattr(gc, "calibrate", lambda case, progress=None: full_calibration)
    result = CliRunner().invoke(app, ["calibrate", "--out", str(tmp_path / "cal.json")])
    assert result.exit_code == 0, result.stderr
    assert "n = 0.548" in result.stdout
    assert "gust RMS against the cable at 60 m/s" in result.stdout


def test_the_kernels_breathing_is_its_filter_of_the_payloads_gust(full_calibration):
    """The compiled run's chord ``l = l_s (1 + eta)`` in severe Dryden turbulence against
    ``eta`` integrated here by scipy from the run's own payload gusts (the filter of
    docs/calibration.md): within 1e-4 of the largest eta (measured 4e-5; eta reaches
    0.032, 48 m of chord)."""
    from scipy.integrate import solve_ivp

    case = case_with(tow={"altitude": 3000.0},
                     maneuver={"duration": 300.0, "aircraft_acceleration": []},
                     environment={"turbulence": {"model": "dryden", "intensity": "severe"}})
    run = tc.run(case, "improved", calibration=full_calibration,
                 options=tc.SimulationOptions(output_interval=0.1))
    assert run.success, run.message
    out, g = run.outputs, full_calibration.gust
    assert g is not None
    eta = out["chord_length"] / out["chord_length"][0] - 1.0
    w = g.breathing_frequency

    def rates(t: float, y: np.ndarray) -> list[float]:
        gust = g.breathing_u * np.interp(t, run.t, out["payload_gust_u"]) \
            + g.breathing_w * np.interp(t, run.t, out["payload_gust_w"])
        return [y[1], w * w * (gust - y[0]) - 2.0 * w * y[1]]

    ref = solve_ivp(rates, (0.0, run.t[-1]), [0.0, 0.0], t_eval=run.t, rtol=1e-10,
                    atol=1e-12, max_step=0.05).y[0]
    assert np.max(np.abs(eta)) > 0.02
    assert np.max(np.abs(ref - eta)) < 1e-4 * np.max(np.abs(eta))


def test_the_turn_calibrations_swing_against_the_cables_slowest_orbit_mode(
        turn_calibration):
    """docs/calibration.md: the turn calibration (fitted to the tips and to the cable's
    slowest orbit modes on 1000, 2000 and 4000 m) against the cable's slowest orbit mode,
    decay rates: +8.4, -5.9, -2.3 and -1.9 % on the 1000, 2000, 3000 and 4000 m circles,
    within 10 % (the tips-only fit: +9.7, -11.2, -4.7, -4.1 %); the cable's is a pair on
    the two tighter ones, the pendulum's on 1000 m only."""
    from towcable.registry import linearize as any_linearize

    measured = []
    for radius in (1000.0, 2000.0, 3000.0, 4000.0):
        case = tc.builtin_case().updated({"tow": {"path": "circle", "turn_radius": radius}})
        cable = gc.slowest_mode(any_linearize(case, "multi"))
        link = gc.slowest_mode(any_linearize(case, "improved", calibration=turn_calibration))
        measured.append(link.real / cable.real - 1.0)
        if radius <= 2000.0:
            assert abs(cable.imag) > 1e-3
        if radius == 1000.0:  # both pairs: -0.060 +- 0.039i and -0.065 +- 0.042i 1/s
            assert (cable.real, abs(cable.imag)) == pytest.approx((-0.060, 0.039), abs=6e-4)
            assert (link.real, abs(link.imag)) == pytest.approx((-0.065, 0.042), abs=6e-4)
        if radius == 2000.0:  # the cable's a pair (-0.065 +- 0.009i), the pendulum's real
            assert (cable.real, abs(cable.imag)) == pytest.approx((-0.065, 0.009), abs=6e-4)
            assert link.imag == 0.0
    np.testing.assert_allclose(measured, [0.084, -0.059, -0.023, -0.019], atol=0.003)
    assert max(abs(m) for m in measured) < 0.10


def test_the_state_space_forms_meet_the_case_gusts(full_calibration):
    """docs/control.md: in turbulence the closed loop's state-space forms meet the case's
    field through their linearisation's gust entry.  Moderate Dryden at 3000 m, 200 s
    with no command (the last 150 s), against the nonlinear runs in the same air
    (independent: the compiled kernels sample the field at the moving payload and nodes):
    the calibrated form against the calibrated model's own run, tip RMS within 4 %
    (measured -0.7 % below, -1.4 % behind), correlation above 0.99 (0.997); the 12-state
    reduced cable against the cable, within 15 % (+6.3 %, -4.5 %), correlation above 0.97
    (0.990, 0.983).  Still air: no field, no breathing states."""
    from towcable.control.closed_loop import simulate_closed_loop
    from towcable.control.linearize import linearize
    from towcable.control.reduction import reduce as truncate
    from towcable.control.state_space import in_the_air, scheduled_state_space

    duration = 200.0
    case = tc.builtin_case().updated({
        "tow": {"altitude": 3000.0},
        "maneuver": {"duration": duration, "aircraft_acceleration": []},
        "environment": {"turbulence": {"model": "dryden", "intensity": "moderate",
                                       "seed": 1}}})
    c = case.control
    pairs = [(tc.run(case, "improved", calibration=full_calibration),
              scheduled_state_space(case, full_calibration), 0.04, 0.99),
             (tc.run(case, "multi"), in_the_air(case, truncate(linearize(case, "multi"), 12),
                                                "reduced"), 0.15, 0.97)]
    for nonlinear, form, rms_bound, correlation in pairs:
        assert nonlinear.success, nonlinear.message
        # no command: held for 0.5 s at a time (the field is met at every step all the same)
        flown = simulate_closed_loop(form, lambda m: (0.0, 0.0), duration, 0.5,
                                     c.limits)
        assert flown.success, flown.message
        keep = flown.t > 50.0
        for output in ("tip_below", "tip_behind"):
            a = np.interp(flown.t, nonlinear.t, nonlinear[output])[keep]
            b = flown[output][keep]
            a, b = a - a.mean(), b - b.mean()
            assert abs(np.std(b) / np.std(a) - 1.0) < rms_bound, (form.name, output)
            assert np.corrcoef(a, b)[0, 1] > correlation, (form.name, output)
    still = scheduled_state_space(tc.builtin_case(), full_calibration)
    assert still.gust_field is None and "breathing" not in still.linear.states


def test_the_admittances_hold_with_or_without_the_breathing_states(full_calibration):
    """A calibrated linearisation meets gusts through its admittances whether or not it
    keeps the breathing's states: the swing's gust entry is the same in both (to
    round-off), the admittance-free link's times ``a_u`` and ``a_w``."""
    from towcable.control.linearize import linearize
    from towcable.systems.single import GustTerms

    case = tc.builtin_case()
    swing = ("theta", "theta_rate")

    def entry(lm):
        d = lm.disturbance
        return np.array([d.B[d.inputs.index(g)][[lm.states.index(s) for s in swing], -1]
                         for g in ("gust_u", "gust_w")])

    kept = entry(linearize(case, "improved", calibration=full_calibration, gust_states=True))
    left = entry(linearize(case, "improved", calibration=full_calibration))
    np.testing.assert_allclose(left, kept, rtol=1e-9, atol=1e-15)
    unit = entry(linearize(case, "improved", calibration=replace(full_calibration,
                                                                 gust=GustTerms())))
    # the drag's gust entry scales with the admittance (a_u, a_w) of each component
    terms = full_calibration.gust
    np.testing.assert_allclose(left[0], terms.admittance_u * unit[0], rtol=1e-6, atol=1e-15)
    np.testing.assert_allclose(left[1], terms.admittance_w * unit[1], rtol=1e-6, atol=1e-15)
