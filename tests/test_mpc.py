"""Model predictive control: the LQR as its unconstrained long-horizon limit, constraints
held on the design model, the failure path, the command's files and refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import towcable as tc
from towcable.cli import app
from towcable.control.closed_loop import Measurement, simulate_closed_loop
from towcable.control.lqr import TipHeightLQR, design
from towcable.control.mpc import MPCError, TipHeightMPC, design_mpc
from towcable.studies.control import metrics

from .conftest import assert_certificate, case_with

STEADY = {"aircraft_acceleration": []}


def _steady_measurement(case: tc.Case, t: float) -> Measurement:
    eq = tc.equilibrium(case, "improved")
    return Measurement(t, eq.tip_behind, eq.tip_below, 0.0, 0.0, case.cable.length, 0.0,
                       case.tow.speed)


@pytest.mark.parametrize("inputs", [["reel_acceleration"],
                                    ["reel_acceleration", "aircraft_acceleration"]])
def test_unconstrained_long_horizon_mpc_moves_as_the_lqr(inputs):
    """Same weights (the MPC's integral term at the LQR's integral_scale), the shooting
    interval at the sample time, a 60 s horizon (three swing time constants), a 1 m
    step: the first move equals the LQR's to 1e-3 relative (measured 2.5e-5 with the reel
    alone, 1.9e-4 with both inputs; 1.4e-5 and 1.6e-4 at 100 s)."""
    case = case_with(maneuver=STEADY, control={
        "tip_below_step": -1.0, "sample_time": 0.5, "inputs": inputs,
        "mpc": {"horizon": 60.0, "intervals": 120, "substeps": 1,
                "integral_scale": 50.0}})
    c = case.control
    lqr = TipHeightLQR(design(case, "improved"), c.tip_below_step, c.step_time, c.limits)
    mpc = TipHeightMPC(design_mpc(case, "improved"), c.tip_below_step, c.step_time, c.limits)
    m = _steady_measurement(case, c.step_time)
    expected, got = np.array(lqr(m)), np.array(mpc(m))
    assert abs(expected[1]) > 1e-3  # a real move of the reel
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=1e-6 * abs(expected).max())


def test_constraints_hold_on_the_design_model():
    """Flown on its own model, every prediction keeps the overshoot within max_overshoot
    and the link tension above min_tension to the solver's tolerance (1e-6), and the
    flown tip stays within the limit plus the sampling between shooting nodes."""
    case = case_with(maneuver=STEADY, control={"duration": 80.0, "mpc": {
        "max_overshoot": 1.0, "min_tension": 2900.0, "horizon": 30.0, "intervals": 15}})
    c = case.control
    d = design_mpc(case, "improved")
    controller = TipHeightMPC(d, c.tip_below_step, c.step_time, c.limits, samples=800,
                              keep_predictions=True)
    run = simulate_closed_loop(tc.make_system(case, "improved"), controller, c.duration,
                               c.sample_time, c.limits)
    assert run.success, run.message
    # a few SQP solves stop short where the tension limit binds (measured 4 of 800);
    # the predictions checked are every successful solve's
    assert controller.failed_solves <= 0.02 * 800
    assert len(controller.predictions) == 800 - controller.failed_solves
    worst_over, worst_tension = -np.inf, np.inf
    for states, controls, refs in controller.predictions:
        below = np.array([float(d.tip(states[:d.nx, k])[1]) for k in range(states.shape[1])])
        worst_over = max(worst_over, float(np.max(d.sign * (below[1:] - refs[1:]))))
        tension = [float(d.tension(states[:d.nx, k], controls[:, k]))
                   for k in range(controls.shape[1])]
        worst_tension = min(worst_tension, min(tension))
    assert worst_over <= 1.0 + 1e-6
    assert worst_tension >= 2900.0 - 1e-4
    assert d.start_tension > 2900.0
    reference = np.array([controller.reference(t) for t in run.t])
    flown = metrics(run, reference, c.tip_below_step, c.step_time, False)
    assert flown["max_overshoot_m"] < 1.0 + 0.3  # between nodes 2 s apart
    assert flown["final_error_m"] < 0.5


def test_failed_solves_are_counted_and_a_run_past_its_budget_fails():
    case = case_with(maneuver=STEADY, control={"duration": 20.0})
    c = case.control
    starved = design_mpc(case, "improved", max_iterations=1)  # every solve stops early
    lenient = TipHeightMPC(starved, c.tip_below_step, c.step_time, c.limits, samples=200,
                           max_failed_fraction=0.99)
    run = simulate_closed_loop(tc.make_system(case, "improved"), lenient, c.duration,
                               c.sample_time, c.limits)
    # one SQP iteration cannot follow the step: every solve after it fails (measured 100)
    assert run.success and lenient.failed_solves >= 50  # held the previous plan's move
    strict = TipHeightMPC(starved, c.tip_below_step, c.step_time, c.limits, samples=200)
    run = simulate_closed_loop(tc.make_system(case, "improved"), strict, c.duration,
                               c.sample_time, c.limits)
    assert not run.success and run.status == tc.Status.MPC_FAILED
    assert "solves failed" in run.message and "\n" not in run.message


def test_bad_mpc_input_is_one_line(tmp_path):
    with pytest.raises(tc.CaseFileError, match=r"control: mpc\.horizon = 0\.05 s is shorter"):
        case_with(control={"mpc": {"horizon": 0.05}})
    with pytest.raises(tc.CaseFileError, match=r"unknown key 'control\.mpc\.weight'"):
        case_with(control={"mpc": {"weight": 1.0}})
    with pytest.raises(tc.CaseFileError, match=r"control\.controller"):
        case_with(control={"controller": "pid"})
    strong = case_with(control={"mpc": {"min_tension": 1e5}})
    with pytest.raises(MPCError, match=r"min_tension = 100000 N: the design model.s "
                                       r"tension in the steady tow is \d+ N"):
        design_mpc(strong, "improved")
    path = tmp_path / "case.toml"
    path.write_text('[control]\ncontroller = "mpc"\n[control.mpc]\nmin_tension = 1e5\n')
    result = CliRunner().invoke(app, ["control", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "min_tension" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


def test_control_and_simulate_fly_the_mpc(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text('[cable]\nelements = 6\n[control]\nduration = 40.0\ncontroller = "mpc"\n'
                    "[control.mpc]\nmax_overshoot = 5.0\nhorizon = 30.0\nintervals = 15\n")
    out = tmp_path / "ctl"
    result = CliRunner().invoke(app, ["control", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    for name in ("improved", "single"):
        block = summary["designs"][name]
        assert block["controller"] == "mpc"
        assert {"solve_time_median_s", "solve_time_max_s", "failed_solves"} <= set(block)
        assert {"final_error_m", "max_overshoot_m", "settling_time_s"} <= set(block["truth"])
    assert {p.name for p in out.iterdir()} >= {"closed_loop.csv", "tip_height.png"}
    run = tmp_path / "run"
    path.write_text('[cable]\nelements = 6\n[maneuver]\nduration = 30.0\n'
                    "[control.mpc]\nhorizon = 30.0\nintervals = 15\n")
    result = CliRunner().invoke(app, ["simulate", str(path), "--controller", "mpc",
                                      "--no-plot", "--out", str(run)])
    assert result.exit_code == 0, result.stderr
    assert len((run / "timeseries.csv").read_text().splitlines()) == 1 + 301


@pytest.mark.slow
def test_the_calibrated_mpc_on_the_cable_beats_the_lqr_within_its_overshoot(
        full_calibration, tmp_path, monkeypatch):
    """The issue's task: raise the tip 100 m with the reel, max_overshoot = 5 m, MPC
    designed on the calibrated model and flown on the cable: docs/control.md's calibrated
    rows (overshoot 0.69 m, settling 28.0 s against the LQR's 44.8 s, final error
    0.01 m, top tension 2062-2326 N; the LQR's overshoot 19.0 m, final error 0.09 m), to
    their digits.  The calibrated MPC is JIT-compiled (CasADi's shell compiler): its C
    source and library go to a temporary folder, removed with the solver; the folder the
    user runs in stays empty (one compilation serves both checks)."""
    import gc
    import tempfile
    from pathlib import Path

    from towcable.control.lqr import controller_for

    here = tmp_path / "cwd"
    here.mkdir()
    monkeypatch.chdir(here)
    # a temporary folder of this test's own: another worker's JIT may run meanwhile
    own = tmp_path / "tmp"
    own.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(own))
    before = set(Path(tempfile.gettempdir()).glob("towcable-jit-*"))
    case = tc.builtin_case().updated({"control": {"controller": "mpc",
                                                  "mpc": {"max_overshoot": 5.0}}})
    c = case.control
    mpc = design_mpc(case, "improved", full_calibration)
    made = set(Path(tempfile.gettempdir()).glob("towcable-jit-*")) - before
    assert len(made) == 1 and any(next(iter(made)).iterdir())  # the JIT's files are there
    assert list(here.iterdir()) == []
    results = {}
    for kind, designed in (("mpc", mpc), ("lqr", design(case, "improved", full_calibration))):
        controller = controller_for(case, designed)
        run = simulate_closed_loop(tc.make_system(case, "multi"), controller, c.duration,
                                   c.sample_time, c.limits)
        reference = np.array([controller.reference(t) for t in run.t])
        results[kind] = metrics(run, reference, c.tip_below_step, c.step_time, True)
        if kind == "mpc":
            assert controller.failed_solves <= 0.05 * 2000
        del controller
    truth, lqr = results["mpc"], results["lqr"]
    assert truth["success"], truth["message"]
    assert lqr["settling_time_s"] == pytest.approx(44.9, abs=0.15)
    # docs/control.md's calibrated rows, to their digits
    assert truth["max_overshoot_m"] == pytest.approx(0.66, abs=0.01)
    assert truth["settling_time_s"] == pytest.approx(28.0, abs=0.15)
    assert truth["final_error_m"] == pytest.approx(0.01, abs=0.005)
    assert truth["min_top_tension_N"] == pytest.approx(2062.0, abs=1.0)
    assert truth["max_top_tension_N"] == pytest.approx(2326.0, abs=1.0)
    assert lqr["max_overshoot_m"] == pytest.approx(19.1, abs=0.05)
    assert lqr["final_error_m"] == pytest.approx(0.09, abs=0.005)
    assert truth["settling_time_s"] <= 1.2 * lqr["settling_time_s"]
    assert list(here.iterdir()) == []
    del mpc, designed
    gc.collect()
    assert not next(iter(made)).exists()
    assert list(here.iterdir()) == []


@pytest.mark.slow
@pytest.mark.parametrize(("model", "figures"), [
    ("improved", (0.00, 0.0, 57.9, 2076.0, 2322.0)),
    ("single", (0.15, 1.0, 63.7, 2090.0, 2317.0)),
])
def test_the_mpc_rows_of_docs_control_md(model, figures):
    """docs/control.md's task table, the MPC designed on improved and on single and
    flown on the cable (raise the tip 100 m, max_overshoot = 5 m): final error, overshoot,
    settling and the top tension's range, to the table's digits."""
    from towcable.control.lqr import controller_for

    case = tc.builtin_case().updated({"control": {"controller": "mpc",
                                                  "mpc": {"max_overshoot": 5.0}}})
    c = case.control
    controller = controller_for(case, design_mpc(case, model))
    run = simulate_closed_loop(tc.make_system(case, "multi"), controller, c.duration,
                               c.sample_time, c.limits)
    reference = np.array([controller.reference(t) for t in run.t])
    flown = metrics(run, reference, c.tip_below_step, c.step_time, True)
    final, overshoot, settling, low, high = figures
    assert flown["final_error_m"] == pytest.approx(final, abs=0.006)
    assert flown["max_overshoot_m"] == pytest.approx(overshoot, abs=0.051)
    assert flown["settling_time_s"] == pytest.approx(settling, abs=0.051)
    assert flown["min_top_tension_N"] == pytest.approx(low, abs=0.51)
    assert flown["max_top_tension_N"] == pytest.approx(high, abs=0.51)


@pytest.mark.parametrize("settings", [{}, {"input_rate_scale": [0.05, 0.05],
                                           "integral_scale": 200.0}])
def test_the_unconstrained_equivalent_moves_as_the_mpc_does(settings):
    """The MPC's unconstrained equivalent (control/mpc_linear.py: the finite-horizon LQ
    on the linearised shooting map, with the MPC's bookkeeping as controller states)
    against the MPC itself, solved by CasADi: after a small disturbance held for 20
    samples, every command agrees within 1e-3 of its size (the rest is the problem's
    nonlinearity).  With the defaults (offset integral, no integral weight) and with
    input-rate and integral weights."""
    from towcable.control.certificate import MEASUREMENTS
    from towcable.control.linearize import linearize
    from towcable.control.lqr import controller_for
    from towcable.control.mpc_linear import mpc_equivalent

    case = tc.builtin_case().updated({"control": {"controller": "mpc", "mpc": settings}})
    cable = linearize(case, "multi")
    tip = (cable.operating_point.tip_behind, cable.operating_point.tip_below)
    d = design_mpc(case, "improved")
    k = mpc_equivalent(d, linearize(case, "improved"),
                       case.control.mpc.offset_time or None).state_space(tip)
    assert k.inputs == MEASUREMENTS and k.outputs == ("reel_acceleration",)
    controller = controller_for(case, d)
    dy = np.array([0.05, -0.04, 0.01, -0.008, 0.03, 0.01, 0.0])
    x = np.zeros(k.A.shape[0])
    ts = case.control.sample_time
    for j in range(21):
        y = np.zeros(len(MEASUREMENTS)) if j == 0 else dy
        m = Measurement(j * ts, tip[0] + y[0], tip[1] + y[1], y[2], y[3],
                        case.cable.length + y[4], y[5], case.tow.speed + y[6])
        u = controller(m)[1]
        ours = float((k.C @ x + k.D @ y)[0])
        x = k.A @ x + k.B @ y
        assert u == pytest.approx(ours, rel=1e-3, abs=1e-9), j


def test_the_mpc_certificates_of_docs_control_md():
    """docs/control.md's certificate table, the MPC rows (defaults): certified through
    the unconstrained equivalent, not certified (b 0.031 and 0.034 against gaps of 0.68)
    and stable on the cable."""
    from towcable.control.certificate import certify
    from towcable.control.linearize import linearize
    from towcable.control.mpc_linear import mpc_equivalent

    case = tc.builtin_case().updated({"control": {"controller": "mpc"}})
    cable = linearize(case, "multi")
    for model, figures in (("improved", (0.031, 0.682, 0.9979, 0.094, 59.0, 2.98)),
                           ("single", (0.034, 0.677, 0.9977, 0.084, 58.3, 2.99))):
        eq = mpc_equivalent(design_mpc(case, model), linearize(case, model), 20.0)
        cert = certify(eq, cable)["certificate"]
        assert_certificate(cert, figures)
        assert cert["stable_on_cable"] and not cert["certified"]
        assert "unconstrained equivalent" in cert["plant"]
