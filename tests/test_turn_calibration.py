"""The turn calibration: p1, its gain, p2 and the turn-drag fraction scheduled over speed,
length and turn radius, the gain factor and swing-drag fraction fitted over training
turns, validated on held-out turns (docs/calibration.md)."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from towcable.case.case import builtin_case
from towcable.kernels import spherical_pendulum as sp
from towcable.matching.turn_calibration import load_turn_calibration
from towcable.systems.pendulum_3d import (
    PendulumParameters,
    SphericalPendulumSystem,
    TurnSchedule,
    pendulum_orbit,
)


@pytest.fixture
def turns(turn_calibration):
    return turn_calibration


def test_the_calibrated_turn_model_beats_the_turn_matched_one_on_held_out_turns(turns):
    """docs/calibration.md: into and out of a turn, the largest tip error against the 3-D
    cable; held out: 3000 m at the case's 45 m/s and 1500 m, calibrated 4.87 m against
    23.98 m for the pendulum turn-matched to that very orbit, and 3000 m at 49.5 m/s and
    1312.5 m (off the schedule's grid) 3.78 m against 19.36 m; the calibrated model's
    steady orbit there is 0.19 m from the cable's.  Training turns (1000, 2000, 4000 m):
    21.57, 7.40, 3.65 m against 78.56, 36.28, 17.93 m, the slowest mode's decay rate +8.4,
    -5.9 and -1.9 % from the cable's.  Fitted: the gain 1.076 times eq. 21's, the
    swing-drag fraction 0.841."""
    rows = [(r["calibrated_max_tip_error_m"], r["turn_matched_max_tip_error_m"],
             r["calibrated_orbit_tip_error_m"]) for r in turns.validation]
    for got, want in zip(rows, [(4.87, 23.98, 0.02), (3.78, 19.36, 0.19)], strict=True):
        assert got == pytest.approx(want, abs=0.01)
        assert got[0] < 0.25 * got[1]
    np.testing.assert_allclose([(r["speed_m_s"], r["cable_length_m"], r["turn_radius_m"])
                                for r in turns.validation],
                               [(45.0, 1500.0, 3000.0), (49.5, 1312.5, 3000.0)], rtol=1e-12)
    for row, want in zip(turns.training, ((21.57, 78.56), (7.40, 36.28), (3.65, 17.93)),
                         strict=True):
        assert (row["calibrated_max_tip_error_m"], row["turn_matched_max_tip_error_m"]) \
            == pytest.approx(want, abs=0.01)
    assert [round(r["calibrated_orbit_tip_error_m"], 2) for r in turns.training] \
        == [0.0, 0.0, 0.01]
    np.testing.assert_allclose([r["swing_decay_rate_error"] for r in turns.training],
                               [0.084, -0.059, -0.019], atol=0.002)
    assert turns.gain_factor == pytest.approx(1.076, abs=0.002)
    assert turns.parameters.swing_drag_fraction == pytest.approx(0.841, abs=0.002)


def test_the_scheduled_link_rate_is_the_time_derivative_of_its_length(turns):
    """The link's ldot (chain rule through p2's schedule) against a central difference
    of its l along a path of speed, deployed length and turn rate: to 1e-7 relative."""
    system = SphericalPendulumSystem(builtin_case(), turns.parameters)

    def inputs(t: float) -> tuple[float, ...]:
        return (45.0 + 2.0 * math.sin(0.1 * t), 0.2 * math.cos(0.1 * t),
                1500.0 + 30.0 * math.sin(0.05 * t), 1.5 * math.cos(0.05 * t),
                0.03 * math.sin(0.07 * t), 0.0021 * math.cos(0.07 * t))

    for t in (3.0, 11.0, 25.0):
        h = 1e-4
        rate = system.link(*inputs(t))[4]
        numeric = (system.link(*inputs(t + h))[3] - system.link(*inputs(t - h))[3]) / (2 * h)
        assert rate == pytest.approx(numeric, rel=1e-7)


def test_the_swing_drag_fraction_leaves_the_steady_orbit_alone():
    """s_v scales only the swing's velocity, zero at rest: the same orbit to 1e-9 m."""
    case = builtin_case().updated({"tow": {"path": "circle", "turn_radius": 2000.0}})
    orbits = [pendulum_orbit(SphericalPendulumSystem(
        case, PendulumParameters(p1=3.9, p2=-0.02, turn_drag_fraction=0.81,
                                 swing_drag_fraction=sv))).payload for sv in (1.0, 0.7)]
    np.testing.assert_allclose(orbits[0], orbits[1], atol=1e-9)


def test_a_schedule_of_constants_is_the_constant_model():
    """A schedule whose only coefficients are c[0, 0, 0] = (p1, gain, p2, s) gives the
    right-hand side of the unscheduled pendulum to round-off, and its link."""
    case = builtin_case().updated({"tow": {"path": "circle", "turn_radius": 1500.0}})
    plain = PendulumParameters(p1=3.9, p1_gain=40.0, p2=-0.02, turn_drag_fraction=0.81)
    c = np.zeros((4, 1, 1, 1))
    c[:, 0, 0, 0] = 3.9, 40.0, -0.02, 0.81
    scheduled = PendulumParameters(schedule=TurnSchedule.from_array(45.0, 1500.0, c))
    q = np.array([0.6, 0.01, 0.2, -0.02])
    rhs = [SphericalPendulumSystem(case, p).rhs(1.0, q) for p in (plain, scheduled)]
    np.testing.assert_allclose(rhs[0], rhs[1], rtol=1e-14)
    assert sp.link(c, np.array([45.0, 1500.0]), 0.0, 0.0, 0.0, 0.0, 45.0, 0.0, 1500.0, 0.0,
                   0.03, 0.0)[3] == pytest.approx(0.98 * 1500.0, rel=1e-15)


def test_a_turn_calibration_file_round_trips(turns, tmp_path):
    path = tmp_path / "turns.json"
    path.write_text(turns.to_json())
    again = load_turn_calibration(path)
    assert again.parameters == turns.parameters
    assert again.validation == turns.validation


def test_calibrate_on_a_circle_writes_the_turn_calibration(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    case = tmp_path / "circle.toml"
    case.write_text('[tow]\npath = "circle"\nturn_radius = 2000.0\n[cable]\nelements = 5\n')
    out = tmp_path / "turns.json"
    runner = CliRunner()
    result = runner.invoke(app, ["calibrate", str(case), "--out", str(out),
                                 "--turn-radii", "1000,2000,4000", "--held-out", "3000"])
    assert result.exit_code == 0, result.output
    data = json.loads(out.read_text())
    assert data["format"] == "towcable-turn-calibration"
    assert np.array(data["parameters"]["schedule"]["coefficients"]).shape == (4, 3, 3, 3)
    # the swing's figures per training circle, in the file and on the screen
    assert [set(row) >= {"swing_decay_rate_error"} for row in data["training"]] == [True] * 3
    printed = " ".join(result.output.split())
    assert "slowest mode's decay rate against the cable's:" in printed
    for row in data["training"]:
        assert f"{100 * row['swing_decay_rate_error']:+.1f} % on " \
            f"{row['turn_radius_m']:g} m" in printed
    for args, message in ((["--turn-radii", "1000,x"], "must be radii"),
                          (["--turn-radii", "1000,2000"], "at least three"),
                          (["--turn-radii", "1000,2000,3000", "--held-out", "3000"],
                           "both a training and a held-out radius"),
                          (["--turn-speeds", "40,x"], "must be speeds [m/s], comma-separated"),
                          (["--turn-lengths", "0,1500"], "must be lengths [m] > 0")):
        bad = runner.invoke(app, ["calibrate", str(case), "--out", str(tmp_path / "x.json"),
                                  *args])
        assert bad.exit_code == 2 and message in bad.output, bad.output
    assert not (tmp_path / "x.json").exists()


def test_the_api_flies_a_turn_calibration_on_3d_cases_only(turn_calibration):
    """``run(case, "improved", calibration=turns)`` on a circle is the scheduled pendulum
    (``calibrated``), which starts on its own steady orbit; a plane case, another model,
    a speed off the grid and an orbit tighter than the calibrated ``L / R`` are refused
    in one line each."""
    import towcable as tc
    from towcable.case.errors import CalibrationError

    circle = builtin_case().updated({"tow": {"path": "circle", "turn_radius": 2000.0},
                                     "maneuver": {"duration": 20.0,
                                                  "aircraft_acceleration": []}})
    run = tc.run(circle, "improved", calibration=turn_calibration)
    assert run.success and run.model == "calibrated"
    assert np.ptp(run["tip_lateral"]) < 1e-6  # at rest on its orbit
    with pytest.raises(ValueError, match="this case stays in the plane"):
        tc.run(builtin_case(), "improved", calibration=turn_calibration)
    with pytest.raises(ValueError, match="a turn calibration adjusts improved"):
        tc.run(circle, "single", calibration=turn_calibration)
    with pytest.raises(CalibrationError, match=re.escape(
            "tow.speed = 80 m/s: outside the calibrated 36..56.25 m/s")):
        tc.run(circle.updated({"tow": {"speed": 80.0}}), "improved",
               calibration=turn_calibration)
    with pytest.raises(CalibrationError, match=re.escape("beyond the calibrated 1.88")):
        tc.run(circle.updated({"tow": {"turn_radius": 700.0}}), "improved",
               calibration=turn_calibration)
