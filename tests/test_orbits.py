"""Branch diagrams and orbit design: the continuation's orbits are the exact ones, its
folds are where the number of orbits changes, stability flips at the folds, and a
designed turn radius gives the asked payload radius."""

from __future__ import annotations

import json

import numpy as np
import pytest

from towcable.orbit_design import DesignError, design_orbit
from towcable.orbits import COLUMNS, branch_diagram, check_range
from towcable.spatial.orbit import orbit_branches

from .conftest import case_with

STEADY = {"aircraft_acceleration": []}


def _thin(**tow) -> object:
    """Table 1 in thin air (0.01 kg/m^3), L = 3000 m, 45 m/s: three orbits between two
    folds near R = 395 m and 576 m (light drag)."""
    return case_with(tow={"path": "circle", "turn_radius": 500.0, **tow},
                     cable={"elements": 10, "length": 3000.0},
                     environment={"air_density": 0.01}, maneuver=STEADY)


def test_the_diagrams_folds_are_where_the_number_of_orbits_changes():
    """Thin air, R from 300 to 800 m: two folds; just outside each the orbit count is 1,
    just inside 3 (orbit_branches, from the straight tow each time); the middle piece is
    unstable and the outer two stable, so stability changes exactly at the folds."""
    case = _thin()
    diagram = branch_diagram(case, "turn_radius", 300.0, 800.0, 40)
    folds = sorted(f.value for f in diagram.folds)
    assert len(folds) == 2
    for fold in folds:
        counts = [len(orbit_branches(case.updated({"tow": {"turn_radius": r}})))
                  for r in (fold * 0.99, fold * 1.01)]
        assert sorted(counts) == [1, 3]
    assert folds[0] == pytest.approx(394.3, rel=0.005)  # n = 20: 395.1 m
    assert folds[1] == pytest.approx(575.7, rel=0.005)
    # away from the folds, where the leading eigenvalue passes through zero (within
    # 0.1 %, it is 1.6e-5 1/s at the continuation point nearest the first fold)
    clear = [p for p in diagram.points
             if min(abs(p.turn_radius_m / f - 1.0) for f in folds) > 1e-3]
    stable = {b: {p.stable for p in clear if p.branch == b} for b in (0, 1, 2)}
    assert stable == {0: {True}, 1: {False}, 2: {True}}


def test_the_diagrams_orbits_are_the_exact_orbits():
    """Every tenth orbit of a Table 1 diagram (L = 1500 m, 45 m/s, R 700..7000 m) is the
    orbit equilibrium solves at that radius, to 1e-6 m."""
    case = case_with(tow={"path": "circle", "turn_radius": 2000.0},
                     cable={"elements": 10}, maneuver=STEADY)
    diagram = branch_diagram(case, "turn_radius", 700.0, 7000.0, 20)
    assert not diagram.folds and all(p.stable for p in diagram.points)
    for p in diagram.points[::10]:
        (orbit,) = orbit_branches(case.updated({"tow": {"turn_radius": p.turn_radius_m}}))
        assert p.payload_radius_m == pytest.approx(orbit.payload_radius, abs=1e-6)
        assert p.payload_depth_m == pytest.approx(orbit.payload_depth, abs=1e-6)


def test_a_designed_turn_radius_gives_the_payload_radius(tmp_path):
    """payload_radius = 150 m at 50 m/s with 3000 m of cable: one solution, R = 489.36 m,
    stable; equilibrium at the solved radius confirms the payload radius to 0.01 m."""
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "design.toml"
    path.write_text('[tow]\npath = "circle"\npayload_radius = 150.0\nspeed = 50.0\n'
                    '[cable]\nlength = 3000.0\nelements = 10\n')
    result = CliRunner().invoke(app, ["equilibrium", str(path), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    (solution,) = data["solutions"]
    assert abs(solution["payload_radius_m"]) == pytest.approx(150.0, abs=1e-6)
    assert solution["stable"] is True
    assert solution["payload_speed_m_s"] == pytest.approx(
        150.0 * 50.0 / solution["turn_radius_m"], rel=1e-9)
    solved = tmp_path / "solved.toml"
    solved.write_text(f'[tow]\npath = "circle"\nturn_radius = {solution["turn_radius_m"]!r}\n'
                      'speed = 50.0\n[cable]\nlength = 3000.0\nelements = 10\n')
    check = CliRunner().invoke(app, ["equilibrium", str(solved), "--json", "--branch",
                                     str(solution["equilibrium_branch"])])
    assert check.exit_code == 0, check.output
    assert abs(json.loads(check.stdout)["payload_radius_m"]) == pytest.approx(150.0,
                                                                            abs=0.01)


def test_every_design_solution_in_thin_air():
    """Thin air, payload 2500 m from the axis: three turn radii give it (measured 2174.2,
    882.8 and 444.5 m), the last on the unstable middle branch (its equilibrium branch at
    444.5 m is 1); each has the payload at 2500 m to 1e-6 m."""
    case = _thin().updated({"tow": {"turn_radius": None, "payload_radius": 2500.0}})
    solutions = design_orbit(case)
    radii = [s.orbit.turn_radius for s in solutions]
    np.testing.assert_allclose(radii, [2174.24, 882.83, 444.46], atol=0.01)
    assert [s.stability.stable for s in solutions] == [True, True, False]
    assert [s.equilibrium_branch for s in solutions] == [0, 0, 1]
    for s in solutions:
        assert abs(s.orbit.payload_radius) == pytest.approx(2500.0, abs=1e-6)


def test_design_and_diagram_refuse_bad_input(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    far = case_with(tow={"path": "circle", "payload_radius": 1e8}, cable={"elements": 6})
    with pytest.raises(DesignError, match=r"payload_radius = 1e\+08 m: no orbit reaches it"
                                          r".*radius runs"):
        design_orbit(far)
    with pytest.raises(ValueError, match="--radius-min = 800 > --radius-max = 300"):
        check_range("radius", 800.0, 300.0)
    with pytest.raises(ValueError, match="the range is empty"):
        check_range("speed", 40.0, 40.0)
    path = tmp_path / "both.toml"
    path.write_text('[tow]\npath = "circle"\nturn_radius = 500.0\npayload_radius = 150.0\n')
    runner = CliRunner()
    both = runner.invoke(app, ["equilibrium", str(path)])
    assert both.exit_code == 2 and "give one or the other" in both.output
    circle = tmp_path / "circle.toml"
    circle.write_text('[tow]\npath = "circle"\nturn_radius = 500.0\n[cable]\nelements = 6\n')
    for args, message in ((["--radius-min", "900", "--radius-max", "300"], "reversed"),
                          (["--speed-min", "40"], "give both --speed-min and --speed-max"),
                          (["--speed-min", "40", "--speed-max", "50", "--radius-min", "5"],
                           "give one range")):
        bad = runner.invoke(app, ["orbits", str(circle), "--out", str(tmp_path / "o"),
                                  *args])
        assert bad.exit_code == 2 and message in bad.output, bad.output
    assert not (tmp_path / "o").exists()  # nothing written


def test_orbits_writes_its_csv_figure_and_summary(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "circle.toml"
    path.write_text('[tow]\npath = "circle"\nturn_radius = 500.0\nspeed = 50.0\n'
                    '[cable]\nlength = 3000.0\nelements = 6\n')
    out = tmp_path / "orbits"
    result = CliRunner().invoke(app, ["orbits", str(path), "--out", str(out),
                                      "--speed-min", "40", "--speed-max", "60",
                                      "--points", "8"])
    assert result.exit_code == 0, result.output
    lines = (out / "orbits.csv").read_text().splitlines()
    assert tuple(lines[0].split(",")) == COLUMNS
    speeds = np.array([float(r.split(",")[1]) for r in lines[1:]])
    assert speeds.min() == pytest.approx(40.0) and speeds.max() <= 60.0 + 1e-9
    summary = json.loads((out / "summary.json").read_text())
    assert summary["parameter"] == "speed_m_s" and summary["orbits"] == len(lines) - 1
    assert (out / "orbits.png").stat().st_size > 10_000


def test_a_slow_turn_rate_sweep_jumps_between_branches_with_hysteresis():
    """Thin air, n = 10: the turn tightened from R = 800 m to 300 m over 8000 s and
    opened again flies the 3-D cable.  At R = 480 m (between the folds) it is on the
    outer orbit going in (3054 m from the axis against the orbit's 3060 m) and on the
    inner one coming out (318 m against 328 m); it leaves the outer orbit past the fold
    at 394 m (measured at 377 m) and the inner one past the fold at 576 m (at 602 m)."""
    from towcable import api
    from towcable.maneuver import Table

    speed, sweep = 45.0, 8000.0
    wide, tight = np.degrees(speed / 800.0), np.degrees(speed / 300.0)
    times = [0.0, 200.0, 400.0, 400.0 + sweep, 400.0 + 2 * sweep, 600.0 + 2 * sweep]
    case = case_with(cable={"elements": 10, "length": 3000.0},
                     environment={"air_density": 0.01},
                     maneuver={"duration": times[-1], "aircraft_acceleration": [],
                               "turn_rate": Table(time=times, value=[0.0, wide, wide, tight,
                                                                     wide, wide])})
    run = api.run(case, "multi")
    assert run.success, run.message
    radius = speed / np.maximum(run["turn_rate"], 1e-9)  # turn_rate [rad/s]
    # the payload's distance from the turn's centre, (0, R) in the heading frame
    distance = np.hypot(-run.tip_behind, -run["tip_lateral"] - radius)
    going_in = (run.t > 400.0) & (run.t < 400.0 + sweep)
    coming_out = (run.t > 400.0 + sweep) & (run.t < 400.0 + 2 * sweep)
    at_480 = case.updated({"tow": {"path": "circle", "turn_radius": 480.0},
                           "maneuver": {"turn_rate": Table(time=[0.0, 1.0],
                                                           value=[0.0, 0.0])}})
    outer, _, inner = (abs(o.payload_radius) for o in orbit_branches(at_480))
    k_in = np.flatnonzero(going_in & (radius <= 480.0))[0]
    k_out = np.flatnonzero(coming_out & (radius >= 480.0))[0]
    assert distance[k_in] == pytest.approx(outer, rel=0.01)
    assert distance[k_out] == pytest.approx(inner, rel=0.1)
    jump_in = radius[np.flatnonzero(going_in & (distance < 2000.0))[0]]
    jump_out = radius[np.flatnonzero(coming_out & (distance > 2000.0))[0]]
    assert 350.0 < jump_in < 394.3 and 575.7 < jump_out < 630.0
