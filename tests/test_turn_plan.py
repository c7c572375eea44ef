"""Turn entries planned on the turn-matched pendulum (CasADi, IPOPT) and flown on the 3-D
cable: the CasADi model is the kernel's, the tracking LQR puts the cable on the target
orbit, and bad input is one line (docs/planning.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from towcable.kernels import spherical_pendulum as sp
from towcable.matching.orbit import orbit_match
from towcable.planning.ocp import PlanningError
from towcable.planning.turn_plan import plan_turn
from towcable.studies.turn_plan import run_turn_plan_study
from towcable.symbolic.pendulum_3d import evaluate, turn_model
from towcable.systems.pendulum_3d import SphericalPendulumSystem

from .conftest import case_with


def _turn_case(**plan) -> object:
    target = {"turn_radius": 2000.0, "speed": None, "cable_length": None,
              **plan.pop("target", {})}
    return case_with(maneuver={"aircraft_acceleration": []},
                     plan={"settle": 120.0, "target": target, **plan})


@pytest.mark.parametrize("scheduled", [False, True])
def test_the_casadi_turn_model_is_the_kernels_pendulum(scheduled):
    """f(x, u) on CasADi symbols equals pendulum_rhs (the compiled kernel) to round-off,
    with the turn rate and its rate, the reel and a speed change; also with p1, its gain,
    p2 and s scheduled over speed, length and L omega / V and a swing-drag fraction (a
    turn calibration), the scheduled link's length and rate included."""
    from dataclasses import replace

    from towcable.systems.pendulum_3d import TurnSchedule

    case = case_with(tow={"path": "circle", "turn_radius": 2000.0})
    params = orbit_match(case).parameters
    if scheduled:
        coefficients = np.zeros((4, 2, 2, 3))
        coefficients[:, 0, 0, 0] = params.p1, params.p1_gain, params.p2, 0.81
        coefficients[:, 1, 0, 0] = -0.5, 3.0, 0.01, 0.02
        coefficients[:, 0, 1, 0] = 0.3, 10.0, -0.004, 0.01
        coefficients[:, 1, 1, 1] = 0.1, 1.0, 0.002, 0.003
        coefficients[:, 0, 0, 1:] = [[0.2, -0.01], [2.0, 0.1], [-0.01, 0.001], [0.01, 0.002]]
        params = replace(params, swing_drag_fraction=0.8, schedule=TurnSchedule.from_array(
            40.0, 1400.0, coefficients))
    model = turn_model(case, params)
    kernel = SphericalPendulumSystem(case, params, name="improved").kernel_constants()
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = np.array([45.0 + rng.normal(), 0.5 + 0.1 * rng.normal(), 0.01 * rng.normal(),
                      0.1 * rng.normal(), 0.01 * rng.normal(), 1500.0 + rng.normal(), 0.3,
                      0.02])
        u = np.array([0.1, -0.2, 0.001])
        rows = np.zeros((10, 4))
        for row, value in ((0, x[0]), (1, u[0]), (2, x[5]), (3, x[6]), (4, x[7])):
            rows[row, -1] = value
        rows[4, -2] = u[2]  # the turn rate's rate
        expected = sp.pendulum_rhs(0.0, x[[1, 2, 3, 4]], rows, np.zeros(10), *kernel)
        got = evaluate(model, x, u)[[1, 2, 3, 4]]
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)
        system = SphericalPendulumSystem(case, params)
        length = system.link(x[0], u[0], x[5], x[6], x[7], u[2])[3]
        ux, uy, uz = sp.direction(x[1], x[3])
        np.testing.assert_allclose(np.array(model.tip(x)).ravel(),
                                   [-length * ux, -length * uy, -length * uz], rtol=1e-13)


#: docs/planning.md's table after its first row: (start radius, target radius,
#: objective, horizon) -> plan [s], open loop at the end, LQR at the end, LQR's largest
#: after, the ramp's largest after [m].  The short form (CI) flies the first, the
#: quickest.
PLAN_ROWS = [
    ((2000.0, 1000.0, "time", 120.0), (35.1, 38.37, 2.60, 2.87, 111.61)),
    ((None, 2000.0, "effort", 90.0), (90.0, 11.90, 0.13, 0.13, 48.55)),
    ((None, 1000.0, "time", 120.0), (46.2, 61.51, 2.14, 2.57, 179.17)),
    ((None, 1000.0, "effort", 90.0), (90.0, 27.63, 1.34, 1.34, 93.68)),
    ((2000.0, 1000.0, "effort", 90.0), (90.0, 11.12, 0.67, 0.67, 44.41)),
]


@pytest.mark.slow
@pytest.mark.parametrize(("scenario", "figures"), PLAN_ROWS,
                         ids=lambda v: "-".join(map(str, v)) if len(v) == 4 else None)
def test_the_turn_plan_table_rows(scenario, figures):
    """docs/planning.md: the rows of the turn-plan table (Table 1 at 45 m/s, n = 9, 60
    intervals, settle 120 s), every row to the table's digits; each closed loop at most
    a quarter of the ramp's largest error."""
    start, radius, objective, horizon = scenario
    tow = {"speed": 45.0} if start is None else {"path": "circle", "turn_radius": start}
    case = case_with(tow=tow, maneuver={"aircraft_acceleration": []},
                     plan={"objective": objective, "horizon": horizon, "settle": 120.0,
                           "target": {"turn_radius": radius, "speed": None,
                                      "cable_length": None}})
    s = run_turn_plan_study(case).summary()
    duration, open_end, lqr_end, lqr_max, ramp_max = figures
    assert s["duration_s"] == pytest.approx(duration, abs=0.051)
    got = (s["truth_open_loop_final_tip_error_m"], s["truth_closed_loop_final_tip_error_m"],
           s["truth_closed_loop_settle_max_tip_error_m"], s["ramp_settle_max_tip_error_m"])
    assert got == pytest.approx((open_end, lqr_end, lqr_max, ramp_max), abs=0.006)
    assert got[2] <= 0.25 * got[3]


def test_the_planned_entry_into_2000_m_puts_the_cable_on_the_orbit():
    """docs/planning.md, straight tow at 45 m/s into R = 2000 m in minimum time (60
    intervals): a 20.72 s plan; on the cable the tracking LQR ends 1.83 m from the target
    orbit's tip and stays within 2.03 m over the next 120 s, against 173.04 m for the
    plain ramp of the turn rate over the same 20.72 s (the issue asks for under 5 m and a
    quarter of the ramp's); open loop the cable ends 66.24 m off."""
    summary = run_turn_plan_study(_turn_case()).summary()
    assert summary["duration_s"] == pytest.approx(20.72, abs=0.01)
    assert summary["predicted_final_tip_error_m"] < 1e-6
    assert summary["truth_closed_loop_final_tip_error_m"] == pytest.approx(1.83, abs=0.01)
    assert summary["truth_closed_loop_settle_max_tip_error_m"] == pytest.approx(2.03,
                                                                                abs=0.01)
    assert summary["ramp_settle_max_tip_error_m"] == pytest.approx(173.04, abs=0.01)
    assert summary["truth_open_loop_final_tip_error_m"] == pytest.approx(66.24, abs=0.01)
    assert summary["truth_closed_loop_final_tip_error_m"] < 5.0
    assert (summary["truth_closed_loop_settle_max_tip_error_m"]
            < 0.25 * summary["ramp_settle_max_tip_error_m"])


def test_a_turn_plan_refuses_bad_input_in_one_line(tmp_path):
    from typer.testing import CliRunner

    from towcable.case.errors import CaseFileError
    from towcable.cli import app

    with pytest.raises(CaseFileError, match="give one turn target, not both"):
        _turn_case(target={"payload_radius": 150.0})
    with pytest.raises(CaseFileError, match="drop speed"):
        _turn_case(target={"speed": 50.0})
    with pytest.raises(PlanningError, match=r"the start's turn rate 0 deg/s lies outside "
                                            r"plan\.bounds\.turn_rate"):
        plan_turn(_turn_case(), 2000.0, bounds=_turn_case(
            bounds={"turn_rate": [0.5, 3.0]}).plan.bounds)
    with pytest.raises(ValueError, match="turn-matched pendulum"):
        run_turn_plan_study(_turn_case(design_model="single"))
    path = tmp_path / "turn.toml"
    path.write_text("[plan.target]\nturn_radius = 2000.0\n")
    runner = CliRunner()
    for args, message in ((["--calibration", str(path)], "not a readable turn calibration"),
                          (["--warm-start", str(path)], "no --warm-start")):
        bad = runner.invoke(app, ["plan", str(path), "--out", str(tmp_path / "o"), *args])
        assert bad.exit_code == 2 and message in bad.output, bad.output
    narrow = tmp_path / "narrow.toml"
    narrow.write_text("[plan.target]\nturn_radius = 2000.0\n"
                      "[plan.bounds]\nturn_rate = [-1.0, 1.0]\n")
    out = runner.invoke(app, ["plan", str(narrow), "--out", str(tmp_path / "o")])
    assert out.exit_code == 1 and "target's turn rate 1.289 deg/s" in out.output, out.output
    assert not (tmp_path / "o").exists()


def test_plan_with_a_turn_target_writes_its_summary(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "turn.toml"
    path.write_text('[cable]\nelements = 5\n[plan]\nobjective = "effort"\nhorizon = 60.0\n'
                    "intervals = 20\nsettle = 20.0\n[plan.target]\nturn_radius = 2000.0\n")
    out = tmp_path / "plan"
    result = CliRunner().invoke(app, ["plan", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    for key in ("truth_open_loop_settle_max_tip_error_m",
                "truth_closed_loop_settle_max_tip_error_m", "ramp_settle_max_tip_error_m",
                "solve_time_s", "target_tip_lateral_m"):
        assert key in summary
    assert summary["duration_s"] == 60.0
    assert (out / "turn_plan.png").stat().st_size > 10_000


def test_a_payload_orbit_target_plans_into_its_designed_turn_radius():
    """``payload_radius = 1000`` (Table 1, 45 m/s): the plan's target is the orbit design's
    turn radius (1106.32 m), and the tracking LQR ends on it (1.01 m; least swing, 90 s)."""
    from towcable.analysis.orbit_design import design_orbit

    case = _turn_case(objective="effort", horizon=90.0, settle=60.0,
                      target={"turn_radius": None, "payload_radius": 1000.0})
    summary = run_turn_plan_study(case).summary()
    designed = design_orbit(case.updated({"tow": {"path": "circle",
                                                  "payload_radius": 1000.0}}))[0]
    assert summary["target_turn_radius_m"] == pytest.approx(designed.orbit.turn_radius,
                                                            rel=1e-12)
    assert summary["target_turn_radius_m"] == pytest.approx(1106.32, abs=0.01)
    assert summary["truth_closed_loop_final_tip_error_m"] == pytest.approx(1.01, abs=0.01)


def test_a_turn_plan_on_the_calibrated_turn_model(turn_calibration):
    """``plan --calibration turns.json`` with a turn target plans on the turn
    calibration's scheduled model (``calibrated``): into R = 2000 m in minimum time
    (21.26 s) open loop the cable ends 15.76 m from the orbit (the turn-matched model's
    plan: 66.24 m); the tracking LQR ends 2.69 m off and stays within 2.95 m (the
    turn-matched model's: 1.83 m and 2.03 m)."""
    summary = run_turn_plan_study(_turn_case(), turn_calibration).summary()
    assert summary["design_model"] == "calibrated"
    assert summary["duration_s"] == pytest.approx(21.26, abs=0.01)
    assert summary["truth_open_loop_final_tip_error_m"] == pytest.approx(15.76, abs=0.01)
    assert summary["truth_closed_loop_final_tip_error_m"] == pytest.approx(2.69, abs=0.01)
    assert summary["truth_closed_loop_settle_max_tip_error_m"] == pytest.approx(2.95,
                                                                                abs=0.01)
