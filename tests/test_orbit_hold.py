"""Holding the payload on its orbit: the LQR designed in the turning frame on the
turn-matched pendulum, flown on it and on the 3-D cable through a crosswind gust and in
moderate turbulence (docs/orbits.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import towcable as tc
from towcable.case.wind import WindTable
from towcable.control.orbit_hold import OrbitHoldLQR, design_orbit_hold
from towcable.studies.orbit_hold import orbit_errors, run_orbit_hold_study

from .conftest import case_with

#: 10 m/s across the orbit (north) for 30 s, with 2 s ramps.
CROSSWIND = WindTable(time=(0.0, 50.0, 52.0, 80.0, 82.0, 400.0), east=(0.0,) * 6,
                      north=(0.0, 0.0, 10.0, 10.0, 0.0, 0.0), up=(0.0,) * 6)


def _circle(**sections) -> tc.Case:
    return case_with(tow={"path": "circle", "turn_radius": 2000.0, **sections.pop("tow", {})},
                     maneuver={"duration": 300.0, "aircraft_acceleration": [],
                               **sections.pop("maneuver", {})},
                     control={"sample_time": 0.5}, **sections)


def test_in_still_air_the_held_orbit_does_not_move():
    """No disturbance: the LQR started on the cable's orbit commands nothing that moves
    it (radius and depth within 1e-6 m over 60 s)."""
    case = _circle(maneuver={"duration": 60.0})
    design = design_orbit_hold(case)
    run = tc.run(case, "multi", controller=OrbitHoldLQR(design, case.control.limits))
    assert run.success, run.message
    radius, depth = orbit_errors(run, design.payload_radius, design.payload_depth)
    assert np.max(np.abs(radius)) < 1e-6 and np.max(np.abs(depth)) < 1e-6


FIGURES = {  # docs/orbits.md: max |radius error|, max |depth error| [m]
    "crosswind": {"predicted": {"open_loop": (23.82, 14.28), "lqr": (14.54, 5.85)},
                  "truth": {"open_loop": (33.54, 16.36), "lqr": (16.24, 5.65)}},
    "turbulence": {"predicted": {"open_loop": (119.91, 85.09), "lqr": (9.62, 8.20)},
                   "truth": {"open_loop": (99.05, 38.91), "lqr": (6.43, 11.98)}},
}


@pytest.mark.parametrize("air", ["crosswind", "turbulence"])
def test_the_orbit_holding_lqr_of_docs_orbits_md(air):
    """Table 1 at R = 2000 m, 45 m/s (n = 9): the largest payload orbit-radius and depth
    errors over 300 s, each model with and without the LQR, to the docs' digits; on the
    cable the LQR at least halves the radius error."""
    sections = ({"environment": {"wind": CROSSWIND}} if air == "crosswind" else
                {"tow": {"altitude": 3000.0},
                 "environment": {"turbulence": {"model": "dryden", "intensity": "moderate",
                                                "seed": 1}}})
    summary = run_orbit_hold_study(_circle(**sections)).summary()
    for kind, pair in FIGURES[air].items():
        for name, (radius, depth) in pair.items():
            block = summary["runs"][kind][name]
            assert block["success"]
            assert block["max_radius_error_m"] == pytest.approx(radius, abs=0.006)
            assert block["max_depth_error_m"] == pytest.approx(depth, abs=0.006)
    truth = summary["runs"]["truth"]
    assert truth["lqr"]["max_radius_error_m"] < 0.5 * truth["open_loop"]["max_radius_error_m"]


def test_the_orbit_holding_lqr_on_the_calibrated_turn_model(turn_calibration):
    """docs/orbits.md: designed on the turn calibration's model through the crosswind
    gust, the LQR's predicted largest radius and depth errors (16.88, 5.50 m) are within
    0.8 m of the cable's (17.26, 6.18 m); the turn-matched design's prediction
    (14.54, 5.85 m) is 1.7 m short of its cable's 16.24 m.  Open loop the calibrated
    model predicts 26.32, 16.89 m for the cable's 33.54, 16.36 m."""
    study = run_orbit_hold_study(_circle(environment={"wind": CROSSWIND}),
                                 calibration=turn_calibration)
    summary = study.summary()
    assert study.design.model == "calibrated" and summary["runs"]["predicted"]["model"] \
        == "calibrated"
    expected = {"predicted": {"open_loop": (26.32, 16.89), "lqr": (16.88, 5.50)},
                "truth": {"open_loop": (33.54, 16.36), "lqr": (17.26, 6.18)}}
    for kind, pair in expected.items():
        for name, (radius, depth) in pair.items():
            block = summary["runs"][kind][name]
            assert block["success"]
            assert (block["max_radius_error_m"], block["max_depth_error_m"]) \
                == pytest.approx((radius, depth), abs=0.006)
    predicted, truth = summary["runs"]["predicted"]["lqr"], summary["runs"]["truth"]["lqr"]
    for key in ("max_radius_error_m", "max_depth_error_m"):
        assert abs(predicted[key] - truth[key]) < 0.8


def test_control_on_a_circle_writes_the_orbit_holding_study(tmp_path, turn_calibration,
                                                            full_calibration):
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "circle.toml"
    path.write_text('[tow]\npath = "circle"\nturn_radius = 2000.0\n[cable]\nelements = 5\n'
                    "[maneuver]\nduration = 20.0\n[control]\nsample_time = 0.5\n")
    out = tmp_path / "hold"
    result = CliRunner().invoke(app, ["control", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["runs"]) == {"predicted", "truth"}
    assert summary["design"]["model"] == "improved"
    # the table says what both loops flew
    assert "flown, open and closed loop alike: the steady orbit for 20 s in still air" \
        in " ".join(result.output.split())
    assert summary["flown"] == "the steady orbit for 20 s in still air"
    assert (out / "orbit_hold.png").stat().st_size > 10_000
    turns, plane = tmp_path / "turns.json", tmp_path / "plane.json"
    turns.write_text(turn_calibration.to_json())
    plane.write_text(full_calibration.to_json())
    for file, message in ((turns, "made for cable.elements = 9, but this case has 5"),
                          (plane, "a plane calibration; on a circle the LQR designs on a "
                                  "turn calibration's model")):
        cal = CliRunner().invoke(app, ["control", str(path), "--out", str(tmp_path / "x"),
                                       "--calibration", str(file)])
        assert cal.exit_code == 2 and message in cal.output, cal.output
    assert not (tmp_path / "x").exists()
    path.write_text(path.read_text().replace("elements = 5", "elements = 9"))
    result = CliRunner().invoke(app, ["control", str(path), "--out", str(out),
                                      "--calibration", str(turns)])
    assert result.exit_code == 0, result.output
    assert json.loads((out / "summary.json").read_text())["design"]["model"] == "calibrated"


def test_simulate_flies_the_orbit_holding_lqr_on_a_circle(tmp_path):
    """``simulate --controller lqr`` on a circle flies the same controller as the study
    (the gust run's largest radius error, 16.24 m); other controllers are refused."""
    from typer.testing import CliRunner

    from towcable.cli import app

    case = _circle(environment={"wind": CROSSWIND})
    path = tmp_path / "circle.toml"
    path.write_text('[tow]\npath = "circle"\nturn_radius = 2000.0\n[maneuver]\n'
                    'duration = 300.0\n[control]\nsample_time = 0.5\n'
                    '[environment.wind]\ntime = [0.0, 50.0, 52.0, 80.0, 82.0, 400.0]\n'
                    'east = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n'
                    'north = [0.0, 0.0, 10.0, 10.0, 0.0, 0.0]\n'
                    'up = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n')
    out = tmp_path / "run"
    runner = CliRunner()
    result = runner.invoke(app, ["simulate", str(path), "--controller", "lqr", "--out",
                                 str(out), "--no-plot"])
    assert result.exit_code == 0, result.output
    import csv

    with (out / "timeseries.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    column = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    centre = column["speed_m_s"] / np.radians(column["turn_rate_deg_s"])
    rho = np.hypot(column["tip_behind_m"], centre + column["tip_lateral_m"])
    design = design_orbit_hold(case)
    assert np.max(np.abs(rho - design.payload_radius)) == pytest.approx(16.24, abs=0.01)
    mpc = runner.invoke(app, ["simulate", str(path), "--controller", "mpc", "--out",
                              str(tmp_path / "m"), "--no-plot"])
    assert mpc.exit_code == 2 and "orbit-holding LQR" in mpc.output


def test_open_and_closed_loop_fly_the_same_disturbance():
    """A circle with no ``[maneuver]`` (the case study's speed step by default): the study
    flies neither loop through the schedule the LQR would replace, so in still air both
    hold the orbit within 1 mm, and the summary says what was flown."""
    case = case_with(tow={"path": "circle", "turn_radius": 2000.0}, cable={"elements": 5},
                     maneuver={"duration": 60.0, "aircraft_acceleration": [[10.0, 30.0, 0.5]]},
                     control={"sample_time": 0.5})
    summary = run_orbit_hold_study(case).summary()
    assert summary["maneuver_not_flown"] is True
    assert summary["flown"] == "the steady orbit for 60 s in still air"
    for kind in ("predicted", "truth"):
        for name in ("open_loop", "lqr"):
            block = summary["runs"][kind][name]
            assert block["max_radius_error_m"] < 1e-3, (kind, name)
