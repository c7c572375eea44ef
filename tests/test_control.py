"""Closed loop and the LQR task: a known answer (the linear loop in python-control),
saturations at every sample, failures reported, the command's files."""

from __future__ import annotations

import json

import numpy as np
import pytest

import towcable as tc
from towcable.control.closed_loop import Limits, simulate_closed_loop
from towcable.control.lqr import DesignError, TipHeightLQR, design
from towcable.simulation.result import MANIFEST
from towcable.studies.control import run_study

from .conftest import assert_certificate, case_with

STEADY = {"aircraft_acceleration": []}


def _linear_loop(d, step, step_time, times):
    """The same sampled loop on the design's discretised linear model, in python-control."""
    import control

    ts, k = d.sample_time, d.gain
    lm = d.linear
    keep, used = list(d.keep), list(d.inputs)
    a, b = lm.A[np.ix_(keep, keep)], lm.B[np.ix_(keep, used)]
    c_y = lm.C[1, keep]
    plant = control.sample_system(control.ss(a, b, c_y[None, :], 0), ts, method="zoh")
    n = len(keep)
    ad = np.block([[np.asarray(plant.A), np.zeros((n, 1))], [ts * c_y[None, :], np.eye(1)]])
    bd = np.vstack([np.asarray(plant.B), np.zeros((1, len(used)))])
    kx = k[:, :n]
    b_ref = np.vstack([np.asarray(plant.B) @ kx @ d.set_point_shift[:, None], [[-ts]]])
    loop = control.ss(ad - bd @ k, b_ref, np.append(c_y, 0.0)[None, :], 0, ts)
    reference = np.where(times >= step_time, step, 0.0)
    return np.asarray(control.forced_response(loop, times, reference).outputs).ravel()


@pytest.mark.parametrize("model", ["single", "improved"])
def test_small_step_follows_python_controls_linear_loop(model):
    errors = []
    for step in (-0.5, -1.0):
        case = case_with(maneuver=STEADY, control={"tip_below_step": step, "duration": 80.0})
        d = design(case, model)
        controller = TipHeightLQR(d, step, case.control.step_time, case.control.limits)
        run = simulate_closed_loop(tc.make_system(case, model), controller, 80.0, 0.1)
        assert run.success, run.message
        linear = _linear_loop(d, step, case.control.step_time, run.t)
        deviation = run.tip_below - run.tip_below[0]
        assert np.max(np.abs(deviation)) == pytest.approx(abs(step), rel=0.5)
        errors.append(np.max(np.abs(deviation - linear)))
    # measured (docs/control.md): single 4.2e-6 / 1.7e-5 m, improved 6.4e-5 / 2.6e-4 m
    bound = {"single": (6e-6, 2.5e-5), "improved": (1e-4, 4e-4)}[model]
    assert errors[0] < bound[0] and errors[1] < bound[1], errors
    assert 3.5 < errors[1] / errors[0] < 4.5  # quadratic in the step size (measured 4.00)


def test_an_open_loop_schedule_flown_as_a_controller_is_tc_run():
    """Driving the closed loop with the case's own schedule (held over 0.5 s samples,
    exact for this piecewise-constant input) reproduces tc.run on the multi-link cable:
    measured 1.6e-8 m, docs/control.md says 1e-7 m."""
    case = case_with(maneuver={"duration": 100.0, "aircraft_acceleration": [[10.0, 30.0, 0.5]]})
    reference = tc.run(case, "multi", options=tc.SimulationOptions(output_interval=0.5))
    replay = case.profile()
    flown = simulate_closed_loop(
        tc.make_system(case, "multi"),
        lambda m: (float(replay.aircraft_acceleration(m.t + 0.25)), 0.0), 100.0, 0.5,
        Limits(speed=(1.0, 200.0)))
    assert flown.success, flown.message
    np.testing.assert_allclose(flown.t, reference.t, atol=1e-9)
    assert np.max(np.abs(flown.tip_below - reference.tip_below)) < 1e-7
    assert np.max(np.abs(flown.tip_behind - reference.tip_behind)) < 1e-7


def test_saturations_hold_at_every_sample():
    case = case_with(maneuver=STEADY, cable={"elements": 6}, control={
        "tip_below_step": -200.0, "duration": 90.0,
        "inputs": ["reel_acceleration", "aircraft_acceleration"],
        "limits": {"reel_acceleration": 0.3, "reel_rate": 6.0, "aircraft_acceleration": 0.2,
                   "speed": [40.0, 50.0]}})
    lim = case.control.limits
    d = design(case, "improved")
    for model in ("improved", "multi"):
        controller = TipHeightLQR(d, -200.0, 10.0, lim)
        run = simulate_closed_loop(tc.make_system(case, model), controller, 90.0, 0.1, lim)
        assert run.success, run.message
        assert np.max(np.abs(run["reel_acceleration"])) <= lim.reel_acceleration + 1e-12
        assert np.max(np.abs(run["aircraft_acceleration"])) <= lim.aircraft_acceleration + 1e-12
        assert np.max(np.abs(run["reel_rate"])) <= lim.reel_rate + 1e-9
        assert run["speed"].min() >= 40.0 - 1e-9 and run["speed"].max() <= 50.0 + 1e-9
        assert np.max(np.abs(run["reel_rate"])) > 0.9 * lim.reel_rate  # the limit was hit


def test_a_users_controller_and_its_failures():
    case = case_with(maneuver=STEADY)

    def proportional(m):  # reel in when the tip is low, a user's own law
        return 0.0, float(np.clip(-0.01 * (m.tip_below - 1000.0) - 0.2 * m.reel_rate,
                                  -0.5, 0.5))

    run = simulate_closed_loop(tc.make_system(case, "multi"), proportional, 60.0, 0.2)
    assert run.success and abs(run.tip_below[-1] - 1000.0) < abs(run.tip_below[0] - 1000.0)
    run = simulate_closed_loop(tc.make_system(case, "single"),
                               lambda m: (0.0, float("nan")), 10.0)
    assert not run.success and run.status == tc.Status.CONTROLLER_FAILED
    assert "nan" in run.message

    def broken(m):
        if m.t >= 2.0:
            raise KeyError("sensor")
        return 0.0, 0.0

    run = simulate_closed_loop(tc.make_system(case, "multi"), broken, 10.0)
    assert not run.success and "KeyError" in run.message and "t = 2" in run.message
    with pytest.raises(ValueError, match="sample_time"):
        simulate_closed_loop(tc.make_system(case, "single"), broken, 10.0, sample_time=0.0)
    with pytest.raises(tc.CaseFileError, match="step_time"):
        case_with(control={"step_time": 500.0})
    with pytest.raises(tc.CaseFileError, match=r"control\.limits\.reel_rate"):
        case_with(control={"limits": {"reel_rate": -1.0}})


def test_a_design_that_cannot_stabilise_is_refused():
    """No reel and no air: the length cannot be moved and nothing damps it."""
    case = case_with(environment={"air_density": 0.0}, maneuver=STEADY,
                     control={"inputs": ["aircraft_acceleration"], "design_model": "single"})
    with pytest.raises(DesignError, match="single"):
        design(case)
    assert Limits().saturate(5.0, -5.0, 45.0, 9.99, 0.1) == (1.0, -0.5)


def test_control_command_writes_the_study(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "case.toml"
    path.write_text("[control]\nduration = 60.0\n[cable]\nelements = 6\n")
    out = tmp_path / "ctl"
    result = CliRunner().invoke(app, ["control", str(path), "--out", str(out)],
                                env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.stderr
    # the table fits 80 columns with every cell whole
    assert "…" not in result.stdout
    assert max(len(line) for line in result.stdout.splitlines()) <= 80
    assert {p.name for p in out.iterdir() if p.name != MANIFEST} == {
       "closed_loop.csv", "summary.json",
                                               "tip_height.png", "reel_rate.png",
                                               "tension.png"}
    summary = json.loads((out / "summary.json").read_text())
    for name in ("improved", "single"):
        block = summary["designs"][name]
        assert {"gains", "predicted", "truth"} <= set(block)
        for kind in ("predicted", "truth"):
            assert {"final_error_m", "max_overshoot_m", "settling_time_s"} <= set(block[kind])
        assert {"max_top_tension_N", "min_top_tension_N"} <= set(block["truth"])


@pytest.mark.slow
def test_improved_design_predicts_its_truth_better_than_the_unadjusted_one():
    """The case study of docs/control.md and docs/usage.md: designed on improved, the
    predicted settling (59.7 s) is within 15 % of the cable's (51.4 s); designed on
    single, the prediction (58.5 s) is almost three times too optimistic (167.6 s);
    designed on the cable reduced to 12 states (with its Kalman filter), the prediction
    (46.4 s) is within 2 % of the cable's (45.6 s)."""
    summary = run_study(tc.builtin_case(), reduce=12).summary()["designs"]
    imp, single, reduced = summary["improved"], summary["single"], summary["reduced"]
    assert reduced["predicted"]["settling_time_s"] == pytest.approx(46.4, abs=0.15)
    assert reduced["truth"]["settling_time_s"] == pytest.approx(45.6, abs=0.15)
    assert reduced["predicted"]["max_overshoot_m"] == pytest.approx(26.6, abs=0.051)
    assert reduced["truth"]["max_overshoot_m"] == pytest.approx(23.6, abs=0.051)
    for kind in ("predicted", "truth"):
        assert reduced[kind]["final_error_m"] == pytest.approx(0.0, abs=0.006)
    assert reduced["truth"]["min_top_tension_N"] == pytest.approx(2012.0, abs=0.51)
    assert reduced["truth"]["max_top_tension_N"] == pytest.approx(2348.0, abs=0.51)
    # docs/control.md's certificate table, every cell
    for block, figures in ((imp, (0.062, 0.682, 0.9979, 0.084, 60.7, 1.79)),
                           (single, (0.081, 0.677, 0.9985, 0.101, 62.5, 1.84)),
                           (reduced, (0.026, 0.076, 0.9979, 0.068, 64.8, 2.35))):
        cert = block["certificate"]
        assert_certificate(cert, figures)
        assert cert["stable_on_cable"] and not cert["certified"]
    assert imp["predicted"]["settling_time_s"] == pytest.approx(59.7, abs=0.15)
    assert imp["truth"]["settling_time_s"] == pytest.approx(51.4, abs=0.15)
    assert single["predicted"]["settling_time_s"] == pytest.approx(58.5, abs=0.15)
    assert single["truth"]["settling_time_s"] == pytest.approx(167.6, abs=0.15)
    # every other cell of the table, to its digits
    for block, kind, final, overshoot in (
            (imp, "predicted", 0.01, 36.5), (imp, "truth", 0.09, 16.3),
            (single, "predicted", 0.00, 41.2), (single, "truth", 1.30, 0.0)):
        assert block[kind]["final_error_m"] == pytest.approx(final, abs=0.006)
        assert block[kind]["max_overshoot_m"] == pytest.approx(overshoot, abs=0.051)
    for block, low, high in ((imp, 2016.0, 2343.0), (single, 1991.0, 2333.0)):
        assert block["truth"]["min_top_tension_N"] == pytest.approx(low, abs=0.51)
        assert block["truth"]["max_top_tension_N"] == pytest.approx(high, abs=0.51)
    ratio = imp["truth"]["settling_time_s"] / imp["predicted"]["settling_time_s"]
    assert abs(ratio - 1.0) < 0.15  # measured 0.139
    assert single["truth"]["settling_time_s"] > 2.8 * single["predicted"]["settling_time_s"]


@pytest.mark.slow
def test_the_calibrated_design_of_docs_control_md(full_calibration):
    """docs/control.md's calibrated rows: 46.0 s predicted, 44.9 s on the cable,
    overshoot 28.2 m against 19.1 m; and the calibrated designs' certificates."""
    summary = run_study(tc.builtin_case(), calibration=full_calibration).summary()
    block = summary["designs"]["calibrated"]
    assert block["predicted"]["settling_time_s"] == pytest.approx(46.0, abs=0.15)
    assert block["truth"]["settling_time_s"] == pytest.approx(44.9, abs=0.15)
    assert block["predicted"]["max_overshoot_m"] == pytest.approx(28.2, abs=0.051)
    assert block["truth"]["max_overshoot_m"] == pytest.approx(19.1, abs=0.051)
    assert block["predicted"]["final_error_m"] == pytest.approx(0.16, abs=0.006)
    assert block["truth"]["final_error_m"] == pytest.approx(0.09, abs=0.006)
    # docs/control.md's certificate table: the LQR on calibrated, and the robust design
    # on calibrated (its certificate alone)
    from towcable.control.certificate import certify
    from towcable.control.linearize import linearize
    from towcable.control.robust import design_robust

    cable = linearize(tc.builtin_case(), "multi")
    robust_case = tc.builtin_case().updated({"control": {"controller": "robust"}})
    robust = certify(design_robust(robust_case, linearize(
        robust_case, "improved", calibration=full_calibration)), cable)["certificate"]
    for cert, figures, certified in (
            (block["certificate"], (0.064, 0.679, 0.9979, 0.087, 61.1, 1.79), False),
            (robust, (0.310, 0.160, 0.9982, 0.133, 36.5, 1.46), True)):
        assert_certificate(cert, figures)
        assert cert["certified"] == certified and cert["stable_on_cable"]


def test_scheduled_model_flies_in_closed_loop_as_it_runs_open_loop():
    """The calibrated model's vector field, driven by a replay of a schedule, follows the
    scheduled SingleLinkSystem through the same schedule."""
    from towcable.control.state_space import scheduled_state_space
    from towcable.matching import calibration as cb

    case = case_with(maneuver={"duration": 60.0, "aircraft_acceleration": [[5.0, 15.0, 0.3]]})
    cal = cb.calibrate(tc.builtin_case(), training_lengths=(1000.0, 2000.0),
                       maneuvers={"step": cb.TRAINING_MANEUVERS["step +10 m/s"]})
    scheduled = tc.run(case, "improved", calibration=cal,
                       options=tc.SimulationOptions(output_interval=0.5))
    replay = case.profile()
    system = scheduled_state_space(case, cal)
    flown = simulate_closed_loop(
        system, lambda m: (float(replay.aircraft_acceleration(m.t + 0.25)), 0.0), 60.0, 0.5,
        Limits(speed=(1.0, 200.0)),
        options=tc.SimulationOptions(rtol=1e-10, atol=1e-10))
    assert flown.success, flown.message
    np.testing.assert_allclose(flown.t, scheduled.t, atol=1e-9)
    assert np.max(np.abs(flown.tip_below - scheduled.tip_below)) < 0.05  # m
    assert np.max(np.abs(flown.tip_behind - scheduled.tip_behind)) < 0.05


def test_run_and_simulate_take_a_controller(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    case = case_with(maneuver={"duration": 40.0}, cable={"elements": 6})
    hold = tc.run(case, "multi", controller=lambda m: (0.0, 0.0))
    assert hold.success and np.ptp(hold.tip_below) < 1e-3  # no command, no motion
    with pytest.raises(ValueError, match="exact"):
        tc.run(case, "exact", controller=lambda m: (0.0, 0.0))
    path = tmp_path / "case.toml"
    path.write_text("[maneuver]\nduration = 40.0\n[cable]\nelements = 6\n")
    result = CliRunner().invoke(app, ["simulate", str(path), "--model", "multi",
                                      "--controller", "lqr", "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.stderr
    rows = (tmp_path / "o" / "timeseries.csv").read_text().splitlines()
    assert len(rows) == 1 + 401 and "reel_rate_m_s" in rows[0]


def test_a_closed_loop_on_the_cable_costs_what_it_did():
    """Regression on counts: the [control] task's LQR flown on the 9-element cable for
    60 s (600 holds).  Measured 28 846 RHS (32 578 before the kernels stopped
    recomputing a Jacobian taken at the same point after a Newton failure); asserted
    within 5 %.  The wall time is in benchmarks/closed_loop.py."""
    case = case_with(control={"duration": 60.0})
    c = case.control
    law = TipHeightLQR(design(case), c.tip_below_step, c.step_time, c.limits)
    run = simulate_closed_loop(tc.make_system(case, "multi"), law, c.duration,
                               c.sample_time, c.limits)
    assert run.success
    assert run.nfev <= 1.05 * 28_846, run.nfev


def test_the_lqr_holds_the_tip_in_turbulence_and_single_misjudges_it():
    """docs/control.md's turbulence rows: Table 1 at 45 m/s, moderate Dryden, seed 1,
    n = 12, 400 s holding the tip (no step).  Designed on improved, the LQR cuts the
    cable's tip-height RMS from 28.8 m (open loop) to 9.44 m against a predicted 6.72 m;
    designed on single it predicts 0.85 m and the cable does 14.75 m."""
    case = case_with(tow={"altitude": 3000.0}, cable={"elements": 12},
                     environment={"turbulence": {"model": "dryden", "intensity": "moderate",
                                                 "seed": 1}},
                     control={"tip_below_step": 0.0, "duration": 400.0},
                     maneuver={"duration": 400.0, "aircraft_acceleration": []})
    summary = run_study(case).summary()
    assert summary["turbulence"]["intensity"] == "moderate"
    imp, single = summary["designs"]["improved"], summary["designs"]["single"]
    assert imp["predicted"]["tip_below_rms_error_m"] == pytest.approx(6.72, abs=0.01)
    assert imp["truth"]["tip_below_rms_error_m"] == pytest.approx(9.44, abs=0.01)
    assert single["predicted"]["tip_below_rms_error_m"] == pytest.approx(0.85, abs=0.01)
    assert single["truth"]["tip_below_rms_error_m"] == pytest.approx(14.75, abs=0.01)
    # the tension range the regulation costs (measured 572 N; 499 N open loop)
    assert imp["truth"]["top_tension_range_N"] == pytest.approx(572.0, abs=1.0)
    assert single["truth"]["top_tension_range_N"] == pytest.approx(511.1, abs=1.0)
    open_loop = tc.run(case, "multi")
    keep = open_loop.t >= case.control.step_time
    drift = open_loop.tip_below[keep] - open_loop.tip_below[0]
    assert np.sqrt(np.mean(drift**2)) == pytest.approx(28.83, abs=0.01)
    assert np.ptp(open_loop["top_tension"]) == pytest.approx(498.8, abs=1.0)


def test_each_certificate_closes_the_loop_from_the_json_files(tmp_path):
    """docs/control.md: the loop of every design closes from `linearize --json`
    (the cable's A, B and its measurement rows) and the design's
    `controller_state_space` in `summary.json`, with python-control (minimal realisation,
    zero-order hold, positive feedback); it is stable exactly when the certificate says
    so, with the same slowest pole; the LQRs are not certified, the robust designs are;
    every loop is stable on the cable."""
    import control
    from typer.testing import CliRunner

    from towcable.cli import app

    runner = CliRunner()
    path = tmp_path / "case.toml"  # a short task on a 6-element cable: the same checks
    path.write_text("[control]\nduration = 60.0\n[cable]\nelements = 6\n")
    lin = runner.invoke(app, ["linearize", str(path), "--model", "multi", "--json"])
    assert lin.exit_code == 0, lin.output
    cable = json.loads(lin.stdout)
    done = runner.invoke(app, ["control", str(path), "--out", str(tmp_path / "ctl"),
                               "--reduce", "12"])
    assert done.exit_code == 0, done.output
    designs = json.loads((tmp_path / "ctl" / "summary.json").read_text())["designs"]
    assert set(designs) == {"improved", "single", "reduced"}
    path.write_text('[control]\nduration = 60.0\ncontroller = "robust"\n'
                    '[cable]\nelements = 6\n')
    done = runner.invoke(app, ["control", str(path), "--out", str(tmp_path / "robust")])
    assert done.exit_code == 0, done.output
    robust = json.loads((tmp_path / "robust" / "summary.json").read_text())["designs"]
    designs.update({f"robust {name}": block for name, block in robust.items()})
    for name, block in designs.items():
        k_json, cert = block["controller_state_space"], block["certificate"]
        meas = cable["measurements"]
        assert k_json["inputs"] == meas["outputs"]
        columns = [cable["inputs"].index(u) for u in k_json["outputs"]]
        a = np.array(cable["A"])
        b = np.array(cable["B"])[:, columns]
        c, d = np.array(meas["C"]), np.array(meas["D"])[:, columns]
        plant = control.minreal(control.ss(a, b, c, np.zeros_like(d)), tol=1e-9,
                                verbose=False)
        sampled = control.sample_system(plant, k_json["dt_s"], method="zoh")
        m, n = b.shape[1], sampled.nstates
        # the measurement sees the command held over the sample before (D x u_held)
        held = control.ss(np.block([[sampled.A, np.zeros((n, m))], [np.zeros((m, n + m))]]),
                          np.vstack([sampled.B, np.eye(m)]),
                          np.hstack([sampled.C, d]), np.zeros_like(d), k_json["dt_s"])
        k = control.ss(np.array(k_json["A"]), np.array(k_json["B"]), np.array(k_json["C"]),
                       np.array(k_json["D"]), k_json["dt_s"])
        loop = control.feedback(held, k, sign=+1)
        poles = np.abs(loop.poles())
        assert (poles.max() < 1.0) == cert["stable_on_cable"], name
        assert poles.max() == pytest.approx(cert["largest_pole_modulus_on_cable"], abs=1e-6)
        # the LQRs are not certified; the robust designs are (docs/control.md)
        assert cert["stable_on_cable"]
        assert cert["certified"] == name.startswith("robust")
        assert (cert["stability_margin"] > cert["nu_gap"]) == cert["certified"]
