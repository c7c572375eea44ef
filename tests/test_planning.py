"""Motion planning: a known optimum, consistency with the models, warm starts, refusals."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

import towcable as tc
from towcable.kernels import single_link as sl
from towcable.planning import fly as fl
from towcable.planning.ocp import PlanningError, solve_plan
from towcable.simulation.result import MANIFEST
from towcable.symbolic.plane import plan_model

from .conftest import case_with

TIP = {"speed": None, "cable_length": None, "tip_behind": 909.0, "tip_below": 814.0}


@pytest.fixture(scope="module")
def calibration():
    from towcable.matching import calibration as cb

    return cb.calibrate(tc.builtin_case(), training_lengths=(1000.0, 2000.0),
                        maneuvers={"step": cb.TRAINING_MANEUVERS["step +10 m/s"]})


@pytest.mark.parametrize("distance, expected", [
    (100.0, 2 * math.sqrt(100.0 / 0.5)),   # bang-bang on the acceleration: 28.28 s
    (400.0, 400.0 / 10.0 + 10.0 / 0.5),    # with the reel speed limit reached: 60 s
])
def test_minimum_time_reel_move_is_the_double_integrators_bang_bang(distance, expected):
    """Reel in ``distance`` from rest to rest, the swing left free: a double integrator
    with |reel speed| <= 10 m/s and |reel acceleration| <= 0.5 m/s^2."""
    case = case_with(plan={"objective": "time", "intervals": 60, "horizon": 200.0,
                           "target": {"speed": None, "cable_length": 1500.0 - distance,
                                      "at_rest": False},
                           "bounds": {"cable_length": [1000.0, 1500.0]}})
    plan = solve_plan(case, plan_model(case, "single"))
    assert plan.duration == pytest.approx(expected, rel=2e-3)
    assert np.max(np.abs(plan.controls[1])) == pytest.approx(0.5, rel=1e-6)


def test_casadi_model_is_the_compiled_kernel(calibration):
    rng = np.random.default_rng(5)
    case = tc.builtin_case()
    point = tc.match_equilibrium(case)
    drag = 0.5 * 1.225 * 0.75 * 0.47
    for name in ("improved", "single"):
        model = plan_model(case, name)
        for _ in range(20):
            x = np.array([rng.uniform(40, 60), rng.uniform(0.2, 1.0), rng.normal(0, 0.02),
                          rng.uniform(1000, 1500), rng.normal(0, 3)])
            u = rng.normal(0, 0.5, 2)
            scale = 1 + (point.p2 if name == "improved" else 0.0)
            length, ldot = scale * x[3], scale * x[4]
            p1 = point.p1e + length / (29.0 + 3e4 / length) * x[2] if name == "improved" \
                else 0.0
            expected = sl.theta_acceleration(x[0], x[1], x[2], length, ldot, u[0], 9.81,
                                             drag * (1 + p1),
                                             200.0 + case.lumped_mass_per_length * length)
            assert float(model.f(x, u)[2]) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    from towcable.control.linearize import linearize

    model = plan_model(case, calibration=calibration)
    field = linearize(case, "improved", calibration=calibration).nonlinear
    x0 = model.steady_state(45.0, 1500.0)
    for _ in range(20):
        x = x0 + rng.normal(0, [2, 0.05, 0.01, 50, 2, 2])
        u = rng.normal(0, 0.5, 2)
        np.testing.assert_allclose(np.array(model.f(x, u)).ravel(),
                                   np.real(field(x.astype(complex), u.astype(complex))),
                                   rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("design", ["improved", "scheduled"])
def test_plan_replayed_on_its_model_reaches_its_end(design, calibration):
    case = case_with(plan={"target": TIP, "settle": 0.0})
    cal = calibration if design == "scheduled" else None
    plan = solve_plan(case, plan_model(case, "improved", cal))
    from towcable.control.state_space import scheduled_state_space

    own = scheduled_state_space(case, cal) if cal is not None else tc.make_system(case,
                                                                                  "improved")
    flown = fl.fly(plan, own, fl.OpenLoop(plan), case)
    end = np.array([flown.tip_behind[-1], flown.tip_below[-1]])
    assert np.hypot(*(end - plan.tip()[:, -1])) < 0.1  # m
    assert np.hypot(*(end - [909.0, 814.0])) < 0.1


def test_warm_start_reduces_iterations(calibration):
    case = tc.builtin_case()
    model = plan_model(case, calibration=calibration)
    cold = solve_plan(case, model)
    warm = solve_plan(case, model, warm_start=cold)
    assert warm.iterations < cold.iterations / 3
    assert warm.duration == pytest.approx(cold.duration, rel=1e-6)
    nearby = case.updated({"plan": {"target": {"speed": 54.0}}})
    assert solve_plan(nearby, model, warm_start=cold).iterations < \
        solve_plan(nearby, model).iterations


def test_infeasible_bounds_are_reported(tmp_path):
    case = case_with(plan={"target": {"speed": 58.0},
                           "bounds": {"aircraft_acceleration": [-0.01, 0.01]},
                           "horizon": 60.0})
    with pytest.raises(PlanningError, match="no plan") as info:
        solve_plan(case, plan_model(case))
    message = str(info.value)
    assert "binding: control aircraft_acceleration at its upper bound 0.01 from t = 0 s" \
        in message, message
    path = tmp_path / "case.toml"
    path.write_text("[plan]\nhorizon = 60.0\n[plan.target]\nspeed = 58.0\n"
                    "[plan.bounds]\naircraft_acceleration = [-0.01, 0.01]\n")
    from towcable.cli import app

    result = CliRunner().invoke(app, ["plan", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 1 and "no plan" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()
    outside = case_with(cable={"length": 3000.0})
    with pytest.raises(PlanningError, match=r"plan\.bounds\.cable_length"):
        solve_plan(outside, plan_model(outside))
    with pytest.raises(tc.CaseFileError, match=r"plan\.target"):
        case_with(plan={"target": {"tip_behind": 900.0}})
    with pytest.raises(tc.CaseFileError, match=r"plan\.bounds"):
        case_with(plan={"bounds": {"speed": [60.0, 40.0]}})


def test_plan_command_writes_everything(tmp_path):
    from towcable.cli import app

    path = tmp_path / "case.toml"
    path.write_text("[plan]\nintervals = 30\nsettle = 20.0\n")
    out = tmp_path / "plan"
    result = CliRunner().invoke(app, ["plan", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.stderr
    assert {p.name for p in out.iterdir() if p.name != MANIFEST} == {
       "plan.csv", "flown.csv", "controls.png",
                                               "tip_path.png", "summary.json", "plan.json"}
    summary = json.loads((out / "summary.json").read_text())
    for key in ("status", "solve_time_s", "iterations", "duration_s", "objective_value",
                "predicted_final_tip_error_m", "truth_open_loop_final_tip_error_m",
                "truth_closed_loop_final_tip_error_m", "truth_min_top_tension_N",
                "truth_max_top_tension_N", "settle_time_s"):
        assert key in summary
    assert summary["status"] == "solved" and summary["truth_min_top_tension_N"] > 0
    again = CliRunner().invoke(app, ["plan", str(path), "--out", str(tmp_path / "p2"),
                                     "--warm-start", str(out / "plan.json")])
    assert again.exit_code == 0, again.stderr
    assert json.loads((tmp_path / "p2" / "summary.json").read_text())["iterations"] \
        < summary["iterations"]


def test_a_fixed_reel_is_a_plan_without_a_winch():
    """Equal bounds fix an actuator: reel_rate = [0, 0] (no winch) plans a speed change
    whose deployed length never moves, and the speed change still succeeds."""
    case = case_with(plan={"target": {"speed": 55.0, "cable_length": 1500.0},
                           "bounds": {"reel_rate": [0.0, 0.0],
                                      "reel_acceleration": [0.0, 0.0]}})
    plan = solve_plan(case, plan_model(case))
    # IPOPT's tolerance is 1e-8 (measured: length 1e-9 m, reel speed 1.2e-9 m/s off)
    assert np.max(np.abs(plan.states[3] - 1500.0)) < 1e-6
    assert np.max(np.abs(plan.states[4])) < 1e-8
    assert np.max(np.abs(plan.controls[1])) < 1e-8
    assert plan.states[0, -1] == pytest.approx(55.0, abs=1e-6)
    with pytest.raises(tc.CaseFileError, match=r"plan\.bounds: reel_rate = \[1\.0, 0\.0\]"):
        case_with(plan={"bounds": {"reel_rate": [1.0, 0.0]}})


def test_a_fixed_reel_plan_is_flown_with_its_reel_held(tmp_path, capfd):
    """``towcable plan`` with only the bounds ``reel_rate = [0.0, 0.0]``: planned and
    flown open and closed loop on the cable, the tracker holding the reel (its command
    stays zero); no message names a key the user did not write, and nothing of
    CasADi's or IPOPT's reaches the terminal."""
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "fixed.toml"
    path.write_text("[cable]\nelements = 8\n[plan.target]\nspeed = 55.0\n"
                    "cable_length = 1500.0\n[plan.bounds]\nreel_rate = [0.0, 0.0]\n")
    capfd.readouterr()
    result = CliRunner().invoke(app, ["plan", str(path), "--out", str(tmp_path / "p")])
    assert result.exit_code == 0, result.output
    captured = capfd.readouterr()
    for chatter in ("overconstrained", "Ipopt", "EXIT", "CasADi"):
        assert chatter not in captured.out + captured.err + result.output, chatter
    summary = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert summary["status"] == "solved"
    flown = (tmp_path / "p" / "flown.csv").read_text().splitlines()
    header = flown[0].split(",")
    reel = np.array([[float(v) for v in line.split(",")] for line in flown[1:]])[
        :, header.index("truth_closed_loop_reel_acceleration_m_s2")]
    assert np.max(np.abs(reel)) < 1e-6  # the tracker holds the reel


@pytest.mark.slow
def test_calibrated_plans_on_the_cable_within_their_documented_error(full_calibration):
    """docs/usage.md and docs/planning.md: planned on the calibrated model, the cable ends
    within 3.5 m of the target open loop for the speed change (measured 3.26 m; 1.15 m
    tracked) and within 1.0 m tracked for the tip move (measured 0.95 m)."""
    from towcable.studies.plan import run_plan_study

    speed = run_plan_study(tc.builtin_case(), full_calibration).summary()
    assert speed["truth_open_loop_final_tip_error_m"] < 3.5
    assert speed["truth_closed_loop_final_tip_error_m"] < 1.25
    tip_case = tc.builtin_case().updated({"plan": {"target": TIP}})
    tip = run_plan_study(tip_case, full_calibration).summary()
    assert tip["truth_closed_loop_final_tip_error_m"] < 1.0
