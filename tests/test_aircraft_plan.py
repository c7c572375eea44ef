"""A plan that commands thrust (``[plan.bounds] thrust`` with ``[aircraft]``): its model
against the plant and the statics' trim, its tracking LQR within the bound, and the
45 -> 55 m/s speed change planned on `calibrated` and flown on the cable."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from towcable.cli import app
from towcable.control.aircraft_tow import AircraftTow
from towcable.control.closed_loop import Measurement
from towcable.planning import fly as fl
from towcable.planning.ocp import solve_plan
from towcable.registry import aircraft_trim
from towcable.symbolic.plane import plan_model

from .conftest import case_with

BOUND = [0.0, 7000.0]


def _case(**more):
    return case_with(aircraft={}, plan={"bounds": {"thrust": BOUND}}, **more)


@pytest.mark.parametrize("model", ["single", "improved"])
def test_the_plan_models_aircraft_is_the_plants_and_rests_at_the_statics_trim(model):
    """At rest the plan model's thrust is the statics' trim (drag plus the cable's pull
    behind, towcable.statics.trim) to 1e-9; off rest, its speed and angle rates are the
    plant's (the fixed point on the link's tension in numpy) to 1e-9."""
    case = _case()
    plan = plan_model(case, model, aircraft=True)
    rest = plan.steady_state(45.0, 1500.0)
    assert rest[-1] == pytest.approx(aircraft_trim(case, model).thrust, rel=1e-9)
    assert np.max(np.abs(np.array(plan.f(rest, [rest[-1], 0.0])))) < 1e-9
    tow = AircraftTow(case, model)
    y = tow.initial_state()
    nudge = np.zeros_like(y)
    nudge[1], nudge[2], nudge[-2] = 0.05, 0.01, 300.0
    x = rest + np.append(nudge[:5], nudge[-2])
    planned = np.array(plan.f(x, [4000.0, 0.1])).ravel()
    plant = tow.rates(y + nudge, 4000.0, 0.1)
    scale = np.maximum(np.abs(plant[:3]), 1e-3)
    assert np.max(np.abs(planned[:3] - plant[:3]) / scale) < 1e-9
    assert planned[-1] == pytest.approx(plant[-2], rel=1e-12)  # the engine's lag


def test_the_tracking_lqr_never_commands_thrust_outside_the_bound():
    """Far off the plan (the tip 300 m out, the speed 8 m/s off either way) the tracking
    LQR's own thrust command stays within plan.bounds.thrust, pressed against each end."""
    case = _case()
    plan = solve_plan(case, plan_model(case, "improved", aircraft=True))
    gains = fl.tracking_gains(plan, fl.input_scales(case, plan))
    commands = []
    for speed, shift in ((37.0, 300.0), (63.0, -300.0)):
        lqr = fl.TrackingLQR(plan, gains, tuple(BOUND))
        for k in range(20):
            behind, below = (v + shift for v in plan.tip()[:, k])
            commands.append(lqr(Measurement(k * plan.step, behind, below, 0.0, 0.0, 1500.0,
                                            0.0, speed))[0])
    assert BOUND[0] <= min(commands) and max(commands) <= BOUND[1]
    assert min(commands) == BOUND[0] and max(commands) == BOUND[1]


def test_the_speed_change_planned_with_a_thrust_bound_ends_on_the_target(
        tmp_path, full_calibration):
    """45 -> 55 m/s planned on `calibrated` with the aircraft and thrust within [0, 7000]
    N (`towcable plan --calibration`), flown on the cable with the aircraft as a plant and
    its tracking LQR: the speed ends within 0.2 m/s of 55 m/s (measured 55.000), the
    thrust commanded stays within the bound and reaches it (the plan is minimum-time),
    the tip settles within 0.2 m of the cable's at 55 m/s (measured 0.11 m); open loop
    (docs/aircraft.md) the speed ends within 0.15 m/s (measured 55.05, the matched pull's
    trim) and the tip within 3 m (measured 0.97 m)."""
    case_file = tmp_path / "case.toml"
    case_file.write_text("[aircraft]\n[plan.bounds]\nthrust = [0.0, 7000.0]\n")
    calibration = tmp_path / "calibration.json"
    calibration.write_text(full_calibration.to_json())
    out = tmp_path / "plan"
    done = CliRunner().invoke(app, ["plan", str(case_file), "--calibration",
                                    str(calibration), "--out", str(out)])
    assert done.exit_code == 0, done.output
    s = json.loads((out / "summary.json").read_text())
    assert s["design_model"] == "calibrated"
    assert s["duration_s"] == pytest.approx(63.8, abs=0.1)
    assert all(f["success"] for f in s["flights"].values()), s["flights"]
    assert s["truth_closed_loop_final_speed_m_s"] == pytest.approx(55.0, abs=0.2)
    assert s["truth_closed_loop_max_thrust_N"] == BOUND[1]
    assert s["truth_closed_loop_min_thrust_N"] == BOUND[0]
    assert s["truth_closed_loop_settled_tip_error_m"] < 0.2
    assert s["truth_open_loop_final_speed_m_s"] == pytest.approx(55.0, abs=0.15)
    assert s["truth_open_loop_settled_tip_error_m"] < 3.0
    header = (out / "plan.csv").read_text().splitlines()[0].split(",")
    assert "thrust_command_N" in header and "thrust_N" in header


@pytest.mark.parametrize("text, words", [
    ("[aircraft]\n[plan.bounds]\nthrust = [0.0, 4800.0]\n",
     "no plan: the target's trimmed thrust 4899.46 N lies outside plan.bounds.thrust"),
    ("[plan.bounds]\nthrust = [0.0, 5500.0]\n",
     "plan.bounds.thrust = [0.0, 5500.0]: a thrust bound needs an [aircraft] section"),
    ("[aircraft]\n[plan.bounds]\nthrust = [0.0, 9500.0]\n",
     "must lie within aircraft.thrust = [0, 9000] N"),
    ("[aircraft]\n[plan.bounds]\nthrust = [6000.0, 5000.0]\n", "thrust = [6000.0, 5000.0]"),
])
def test_a_thrust_bound_that_cannot_plan_is_one_line(tmp_path, text, words):
    case_file = tmp_path / "case.toml"
    case_file.write_text(text)
    done = CliRunner().invoke(app, ["plan", str(case_file), "--out", str(tmp_path / "o")])
    assert done.exit_code != 0
    assert words in " ".join(done.output.split()), done.output
    assert "Traceback" not in done.output
    assert not (tmp_path / "o").exists()
