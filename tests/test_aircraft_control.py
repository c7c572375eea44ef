"""The tip-height LQR that commands the tow aircraft's thrust (`[control] inputs =
["thrust"]` with [aircraft]): designed with the aircraft in the loop, flown on the
design model and on the cable with the aircraft as a plant (docs/aircraft.md)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from towcable.case.errors import InputError
from towcable.cli import app
from towcable.control.aircraft_tow import AircraftTow
from towcable.control.lqr import design

from .conftest import case_with

THRUST_TASK = ('[aircraft]\n[control]\ninputs = ["thrust"]\nsample_time = 0.5\n'
               "duration = 90.0\n")


def test_the_thrust_lqr_raises_the_tip_by_the_speed_on_the_cable(tmp_path):
    """docs/aircraft.md: the 100 m raise by thrust alone (the tip rises as the aircraft
    speeds up), designed on improved with the aircraft in the loop: it settles in 34.0 s
    predicted and 39.0 s on the cable (within 1.3x), ends within 0.012 m (measured
    0.004 m), never commands thrust outside aircraft.thrust and reaches its top; the
    design on single, whose tip hardly moves with the speed, settles neither on itself
    (28 m off) nor on the cable (final error 169 m).
    Their certificates on the cable with the aircraft: both linear loops stable, neither
    certified (b(P, K) < 0.01 with the thrust in N); improved's gap 0.091, phase margin
    43.8 deg; over 40-55 m/s x 1200-1500 m (`--envelope`) both stable at every point,
    certified at none."""
    case_file = tmp_path / "case.toml"
    case_file.write_text(THRUST_TASK)
    out = tmp_path / "out"
    done = CliRunner().invoke(app, ["control", str(case_file), "--out", str(out),
                                    "--envelope", "--speeds", "40,45,55", "--lengths",
                                    "1200,1500"])
    assert done.exit_code == 0, done.output
    assert "note:" not in done.stderr
    summary = json.loads((out / "summary.json").read_text())
    s = summary["designs"]
    envelope = summary["envelope"]["designs"]  # the cable with the aircraft at each point
    for name in ("improved", "single"):
        assert np.all(envelope[name]["stable_on_cable"]), name
        assert not np.any(envelope[name]["certified"]), name
    assert envelope["improved"]["nu_gap"][1][1] == pytest.approx(0.0913, abs=1e-3)
    improved, single = s["improved"], s["single"]
    assert improved["predicted"]["settling_time_s"] == pytest.approx(34.0, abs=0.6)
    assert improved["truth"]["settling_time_s"] == pytest.approx(39.0, abs=0.6)
    assert improved["truth"]["settling_time_s"] < 1.3 * improved["predicted"]["settling_time_s"]
    assert improved["truth"]["final_error_m"] < 0.012
    assert single["truth"]["settling_time_s"] is None
    assert single["predicted"]["final_error_m"] == pytest.approx(28.0, abs=1.0)
    assert single["truth"]["final_error_m"] == pytest.approx(169.4, abs=1.0)
    for block, stable in ((improved, True), (single, True)):
        certificate = block["certificate"]
        assert certificate["stable_on_cable"] is stable
        assert certificate["certified"] is False  # b(P, K) in SI units: thrust in N
        assert certificate["stability_margin"] < 0.01
    for block, figures in ((improved, (0.0004, 0.091, 43.8)), (single, (0.0008, 0.570, 34.1))):
        certificate = block["certificate"]
        assert figures[0] / 3 < certificate["stability_margin"] < 3 * figures[0]
        assert certificate["nu_gap"] == pytest.approx(figures[1], abs=0.003)
        assert certificate["phase_margin_deg"] == pytest.approx(figures[2], abs=0.3)
    assert improved["controller_state_space"]["states"] == ["tip_below_error_integral",
                                                            "thrust_estimate"]
    assert set(improved["gains"]) == {"thrust"}
    lines = (out / "closed_loop.csv").read_text().splitlines()
    names = lines[0].split(",")
    data = np.array([[float(v) for v in row.split(",")] for row in lines[1:]])
    thrust = data[:, names.index("improved_design_truth_thrust_command_N")]
    assert thrust.min() >= 0.0 and thrust.max() == pytest.approx(9000.0)
    speed = data[:, names.index("improved_design_truth_speed_m_s")]
    assert 49.0 < speed[-1] < 51.0  # the raised tip is the faster tow's


@pytest.mark.parametrize("sections, words", [
    ({"control": {"inputs": ["thrust"]}}, "needs an [aircraft] section"),
    ({"aircraft": {}, "control": {"inputs": ["thrust", "aircraft_acceleration"]}},
     "by its thrust or by its acceleration, not both"),
    ({"aircraft": {}, "control": {"inputs": ["thrust"], "controller": "robust"}},
     "does not command thrust; the LQR and the MPC do"),
])
def test_a_thrust_task_that_cannot_be_flown_is_one_line(sections, words):
    with pytest.raises(InputError) as caught:
        case_with(**sections)
    assert words in str(caught.value)


def test_the_plant_refuses_a_reel_in_past_its_top_element():
    """The aircraft plant does not re-mesh the reeled cable: a maneuver that reels in more
    than 90 % of an element is refused in one line (a closed loop that reels in that far
    stops there, docs/aircraft.md); a link has nothing to re-mesh; a design may command
    the reel and the thrust together."""
    case = case_with(aircraft={}, maneuver={"duration": 100.0, "aircraft_acceleration": [],
                                            "reel_acceleration": [[10.0, 30.0, -0.5],
                                                                  [30.0, 50.0, 0.5]]})
    with pytest.raises(InputError, match="does not re-mesh the reeled cable yet"):
        AircraftTow(case, "multi")
    AircraftTow(case, "single")  # a link has no elements to re-mesh
    thrust_and_reel = case_with(aircraft={}, control={"inputs": ["reel_acceleration",
                                                                 "thrust"]})
    assert design(thrust_and_reel, "improved").inputs == (0, 1)


def test_a_speed_that_runs_away_is_a_failed_run_not_a_result(tmp_path):
    """With 3 kN less than the trimmed thrust, held, the cable's plant slows until its
    wing stalls (C_L above aircraft.max_lift_coefficient, 1.5: at 38.8 m/s, 19 s):
    `simulate` reports that in one line and writes nothing.  The stall speed written
    here: sqrt(2 (m g + P_down) / (rho S C_L,max)) within 1 m/s of the speed it names."""
    case_file = tmp_path / "case.toml"
    case_file.write_text('[aircraft]\nautopilot = "none"\n[maneuver]\nduration = 200.0\n'
                         "aircraft_acceleration = []\nthrust = [[10.0, 200.0, -3000.0]]\n")
    out = tmp_path / "out"
    done = CliRunner().invoke(app, ["simulate", str(case_file), "--model", "multi",
                                    "--out", str(out), "--no-plot"])
    assert done.exit_code != 0
    said = " ".join(done.output.split())
    assert "the aircraft stalls at t = 19 s: at 38.8 m/s" in said, said
    assert not out.exists()
    case = case_with(aircraft={})
    a, env = case.aircraft, case.environment
    down = 932.6  # the cable's pull down at the trim (docs/aircraft.md), near enough
    stall = math.sqrt(2 * (a.mass * env.gravity + down)
                      / (env.air_density * a.wing_area * a.max_lift_coefficient))
    assert abs(stall - 38.8) < 1.0


def test_the_thrust_designs_state_space_is_its_controller():
    """summary.json's controller_state_space of a thrust design (the error integral and
    the thrust estimate, the engine's lag run on its commands, as states) gives the
    commands the controller itself gives over 40 samples of measured deviations about
    the steady tip, to first order: the difference is the chord angle's second-order
    term (a quarter of the deviations leaves a sixteenth of it; measured 2e-5 of the
    commands at 2.5 cm)."""
    from towcable.control.certificate import MEASUREMENTS, controller_state_space
    from towcable.control.closed_loop import Measurement
    from towcable.control.lqr import controller_for

    case = case_with(aircraft={}, control={"inputs": ["thrust"], "sample_time": 0.5,
                                           "step_time": 100.0, "duration": 200.0})
    lqr = design(case, "improved")
    point = lqr.linear.operating_point
    space = controller_state_space(lqr, (point.tip_behind, point.tip_below))
    assert space.states == ("tip_below_error_integral", "thrust_estimate")
    trim = float(point.state[-1])
    base = dict(zip(MEASUREMENTS, (point.tip_behind, point.tip_below, 0.0, 0.0,
                                   case.cable.length, 0.0, case.tow.speed), strict=True))

    def mismatch(scale: float) -> tuple[float, float]:
        controller = controller_for(case, lqr)
        rng = np.random.default_rng(3)
        # tip [m], tip rates and speed [m/s]; this design has no reel
        scales = scale * np.array([1.0, 1.0, 0.1, 0.1, 0.0, 0.0, 0.1])
        x = np.zeros(2)
        worst = size = 0.0
        for k in range(40):
            y = np.zeros(7) if k == 0 else rng.normal(0.0, 1.0, 7) * scales
            v = {name: base[name] + y[i] for i, name in enumerate(MEASUREMENTS)}
            given = controller(Measurement(0.5 * k, *(v[name] for name in MEASUREMENTS)))
            u = space.C @ x + space.D @ y
            x = space.A @ x + space.B @ y
            worst = max(worst, abs(given[0] - trim - u[0]))
            size = max(size, abs(given[0] - trim))
        return worst, size

    worst, size = mismatch(0.025)
    smaller, _ = mismatch(0.025 / 4)
    assert 10.0 < size < 4000.0  # commands of some size, inside the thrust range
    assert worst < 1e-4 * size
    assert 8.0 < worst / smaller < 32.0  # second order
