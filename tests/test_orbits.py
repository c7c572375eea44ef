"""Branch diagrams and orbit design: the continuation's orbits are the exact ones, its
folds are where the number of orbits changes, stability flips at the folds, and a
designed turn radius gives the asked payload radius."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from towcable.analysis.branches import COLUMNS, branch_diagram, check_range
from towcable.analysis.orbit_design import DesignError, design_orbit
from towcable.statics.orbit import orbit_branches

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
    """payload_radius = 150 m at 50 m/s with 3000 m of cable (n = 10): one solution,
    R = 486.81 m, stable; equilibrium at the solved radius confirms the payload radius to 0.01 m."""
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "design.toml"
    path.write_text('[tow]\npath = "circle"\npayload_radius = 150.0\nspeed = 50.0\n'
                    '[cable]\nlength = 3000.0\nelements = 10\n')
    result = CliRunner().invoke(app, ["equilibrium", str(path), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    (solution,) = data["solutions"]
    assert solution["turn_radius_m"] == pytest.approx(486.81, abs=0.01)  # n = 10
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
    from towcable.case.maneuver import Table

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


def test_the_orbit_at_500_m_of_docs_orbits_md():
    """R = 500 m, 50 m/s, L = 3000 m, n = 30: the cable's one orbit is stable (leading
    -0.02528 + 0.09720i 1/s), the unadjusted pendulum's too (-0.01774 + 0.14928i); no
    turn-matched pendulum exists (the only root has a negative drag, p1 = -34.98), nor
    at 45 m/s."""
    from towcable.api import orbit_report
    from towcable.case.errors import OperatingPointError

    case = case_with(tow={"path": "circle", "turn_radius": 500.0, "speed": 50.0},
                     cable={"elements": 30, "length": 3000.0})
    multi = orbit_report(case, "multi")
    assert multi["stable"] and len(multi["branches"]) == 1
    np.testing.assert_allclose(multi["leading_eigenvalue"], [-0.02528, 0.09720], atol=1e-5)
    assert multi["payload_radius_m"] == pytest.approx(-157.27, abs=0.01)
    single = orbit_report(case, "single")
    assert single["stable"]
    np.testing.assert_allclose(single["leading_eigenvalue"], [-0.01774, 0.14928], atol=1e-5)
    with pytest.raises(OperatingPointError, match=re.escape(
            "no pendulum matches the orbit at R = 500.0 m: the only root found has a "
            "negative drag (p1 = -34.98)")):
        orbit_report(case, "improved")
    with pytest.raises(OperatingPointError, match="no pendulum matches the orbit"):
        orbit_report(case.updated({"tow": {"speed": 45.0}}), "improved")


CHART = [  # docs/orbits.md: V, L, payload radius [m], payload speed [m/s], depth, tension
    (40.0, 1500.0, 19.21, 4.71, 1489, 2103), (40.0, 3000.0, 5.97, 1.46, 2996, 2227),
    (40.0, 4500.0, 2.83, 0.69, 4506, 2361), (45.0, 1500.0, 31.96, 6.97, 1477, 2110),
    (45.0, 3000.0, 9.58, 2.09, 2985, 2224), (45.0, 4500.0, 4.39, 0.96, 4495, 2357),
    (60.0, 1500.0, 117.22, 19.17, 1399, 2175), (60.0, 3000.0, 33.11, 5.41, 2916, 2219),
    (60.0, 4500.0, 14.01, 2.29, 4430, 2344),
]


def test_the_recovery_chart_of_docs_orbits_md():
    """The 45 deg bank chart (n = 30): every cell's payload radius, speed, depth and top
    tension to the table's digits, every orbit stable; and the payload is farther from
    the axis at 1.5 and 3 times the chart's turn radius (it falls as the turn
    tightens)."""
    from towcable.analysis.orbit_design import recovery_chart
    from towcable.statics.orbit import orbit_equilibrium

    base = case_with(cable={"elements": 30})
    rows = recovery_chart(base, (40.0, 45.0, 60.0), (1500.0, 3000.0, 4500.0), 45.0)
    for row, (speed, length, radius, speed_p, depth, tension) in zip(rows, CHART,
                                                                     strict=True):
        assert (row["speed_m_s"], row["cable_length_m"]) == (speed, length)
        assert row["turn_radius_m"] == pytest.approx(speed**2 / 9.81, rel=1e-3)
        assert row["payload_radius_m"] == pytest.approx(radius, abs=0.006)
        assert row["payload_speed_m_s"] == pytest.approx(speed_p, abs=0.006)
        assert row["payload_depth_m"] == pytest.approx(depth, abs=0.51)
        assert row["top_tension_N"] == pytest.approx(tension, abs=0.51)
        assert row["stable"]
        wider = [abs(orbit_equilibrium(base.updated(
            {"tow": {"path": "circle", "speed": speed,
                     "turn_radius": factor * row["turn_radius_m"]},
             "cable": {"length": length}})).payload_radius) for factor in (1.5, 3.0)]
        assert row["payload_radius_m"] < wider[0] < wider[1]


@pytest.mark.slow
@pytest.mark.parametrize("length", [1500.0, 3000.0])
def test_the_table1_diagrams_have_one_stable_branch(length):
    """docs/orbits.md: Table 1 at 45 m/s, n = 30, R from 0.1 L to 3 L: one branch, no
    fold, every orbit stable (15 steps here; the example's figure takes 60)."""
    case = case_with(tow={"path": "circle", "turn_radius": 1000.0},
                     cable={"elements": 30, "length": length})
    diagram = branch_diagram(case, "turn_radius", 0.1 * length, 3.0 * length, 15)
    assert len(diagram.points) > 25
    assert not diagram.folds and all(p.stable for p in diagram.points)
    assert {p.branch for p in diagram.points} == {0}


@pytest.mark.parametrize(("unknown", "solved"), [("cable_length", (451.39, 2603.99)),
                                                 ("speed", (783.76, 96.35))])
def test_a_depth_design_solves_the_second_unknown(unknown, solved):
    """payload 150 m from the axis and 2500 m down at 50 m/s, 3000 m of cable as the
    first guess (n = 10): the turn radius with the cable length (R = 451.39 m,
    L = 2603.99 m) or with the speed (R = 783.76 m, 96.35 m/s); the orbit solved anew at
    the solution has both to 0.01 m."""
    from towcable.api import orbit_report

    case = case_with(tow={"path": "circle", "payload_radius": 150.0, "payload_depth": 2500.0,
                          "speed": 50.0, "design_unknown": unknown},
                     cable={"elements": 10, "length": 3000.0})
    report = orbit_report(case)
    assert report["design_unknown"] == unknown
    (solution,) = report["solutions"]
    value = solution["cable_length_m"] if unknown == "cable_length" else solution["speed_m_s"]
    assert (solution["turn_radius_m"], value) == pytest.approx(solved, abs=0.01)
    changes = {"tow": {"payload_radius": None, "payload_depth": None,
                       "turn_radius": solution["turn_radius_m"]}}
    if unknown == "speed":
        changes["tow"]["speed"] = value
    else:
        changes["cable"] = {"length": value}
    check = orbit_branches(case.updated(changes))[solution["equilibrium_branch"]]
    assert abs(check.payload_radius) == pytest.approx(150.0, abs=0.01)
    assert check.payload_depth == pytest.approx(2500.0, abs=0.01)


def test_a_depth_without_a_payload_radius_is_refused():
    from towcable.case.errors import CaseFileError

    with pytest.raises(CaseFileError, match=r"payload_depth = 2500\.0: only with "
                                            "payload_radius"):
        case_with(tow={"path": "circle", "turn_radius": 500.0, "payload_depth": 2500.0})


def test_a_right_turn_diagram_mirrors_the_left_one(tmp_path):
    """R = -500 m: the same orbits as R = +500 m (radius, depth, tension, stability),
    and the figure draws the radii by size on its log axis (no warning)."""
    import warnings

    from typer.testing import CliRunner

    from towcable.cli import app

    left = case_with(tow={"path": "circle", "turn_radius": 500.0}, cable={"elements": 6})
    right = case_with(tow={"path": "circle", "turn_radius": -500.0}, cable={"elements": 6})
    a = branch_diagram(left, "turn_radius", 400.0, 800.0, 8)
    b = branch_diagram(right, "turn_radius", 400.0, 800.0, 8)
    assert len(a.points) == len(b.points)
    for p, q in zip(a.points, b.points, strict=True):
        assert q.turn_radius_m == pytest.approx(-p.turn_radius_m)
        assert q.payload_radius_m == pytest.approx(p.payload_radius_m, abs=1e-6)
        assert q.payload_depth_m == pytest.approx(p.payload_depth_m, abs=1e-6)
        assert q.stable == p.stable
    path = tmp_path / "right.toml"
    path.write_text('[tow]\npath = "circle"\nturn_radius = -500.0\n[cable]\nelements = 6\n')
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = CliRunner().invoke(app, ["orbits", str(path), "--out", str(tmp_path / "o"),
                                          "--points", "6"])
    assert result.exit_code == 0, result.output
