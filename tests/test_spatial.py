"""Three dimensions (the 3-D cable, pendulum and orbit): plane limits, exact orbits,
closed forms, wind."""

from __future__ import annotations

import math

import numpy as np
import pytest

import towcable as tc
from towcable.case.errors import CaseFileError, OperatingPointError
from towcable.kernels import multi_link as ml
from towcable.kernels import multi_link_3d as ml3
from towcable.matching.orbit import orbit_match, straight_match
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.statics.orbit import orbit_equilibrium
from towcable.systems.multi import MultiLinkSystem
from towcable.systems.multi_3d import SpatialMultiLinkSystem
from towcable.systems.pendulum_3d import SphericalPendulumSystem, pendulum_orbit

from .conftest import case_with

TIGHT = SimulationOptions(rtol=1e-11, atol=1e-11)


def _circle(radius: float = 2000.0, **sections) -> tc.Case:
    sections.setdefault("maneuver", {})
    sections["maneuver"] = {"aircraft_acceleration": [], **sections["maneuver"]}
    tow = {"path": "circle", "turn_radius": radius, **sections.pop("tow", {})}
    return case_with(tow=tow, **sections)


@pytest.mark.parametrize("evaluation", ["midpoint", "nodes"])
@pytest.mark.parametrize("magnitude", ["normal", "full"])
def test_3d_rhs_on_a_plane_state_is_the_plane_rhs_bit_for_bit(evaluation, magnitude):
    case = case_with(multilink={"drag_evaluation": evaluation, "drag_magnitude": magnitude})
    plane = MultiLinkSystem.from_case(case)
    y = plane.initial_state() + 0.3 * np.random.default_rng(1).standard_normal(36)
    f = ml.rhs(y, plane.unstrained(0.0), 0.7, 45.0, 0.2, *plane.constants.kernel_args())
    y3 = np.zeros(54)
    for c2, c3 in ((0, 0), (1, 2), (2, 3), (3, 5)):
        y3[c3::6] = y[c2::4]
    f3 = ml3.rhs_3d(y3, plane.unstrained(0.0), 0.7, 45.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0,
                    *plane.constants.kernel_args())
    for c2, c3 in ((0, 0), (1, 2), (2, 3), (3, 5)):
        assert np.array_equal(f3[c3::6], f[c2::4])
    assert not np.any(f3[1::6]) and not np.any(f3[4::6])


def test_straight_tow_in_3d_equals_the_plane_model():
    """Statics exactly; the case-study maneuver to 1e-9 relative (both at tolerance 1e-11,
    measured 3e-11)."""
    case = tc.Case()
    plane = tc.run(case, "multi", options=TIGHT)
    spatial = simulate(SpatialMultiLinkSystem.from_case(case), options=TIGHT)
    assert spatial.success
    assert spatial["tip_behind"][0] == plane["tip_behind"][0]
    assert spatial["tip_below"][0] == plane["tip_below"][0]
    for key in ("tip_behind", "tip_below", "top_tension"):
        scale = float(np.max(np.abs(plane[key])))
        assert float(np.max(np.abs(spatial[key] - plane[key]))) < 1e-9 * scale, key
    assert float(np.max(np.abs(spatial["tip_lateral"]))) == 0.0
    # the aircraft flew east the distance the speed integrates to
    assert spatial["aircraft_east"][-1] == pytest.approx(
        float(case.profile().speed.antiderivative()(300.0)), rel=1e-12)


def test_orbit_is_a_rest_point_and_the_cable_stays_put_for_one_orbit():
    period = 2 * math.pi * 2000.0 / 45.0
    case = _circle(maneuver={"duration": period})
    orbit = orbit_equilibrium(case)
    assert orbit.residual < 1e-9  # N, against tensions of ~2e3 N
    run = simulate(SpatialMultiLinkSystem.from_case(case))
    assert run.success
    assert float(np.max(np.abs(run.final_state - orbit.state()))) < 1e-6
    # after one orbit the aircraft is back where it started (in still air)
    assert abs(run["aircraft_east"][-1]) < 1e-6 and abs(run["aircraft_north"][-1]) < 1e-6


def test_orbit_tends_to_the_plane_statics_as_the_radius_grows():
    case = tc.Case()
    plane = tc.equilibrium(case, "multi")
    misses, lateral = [], []
    for radius in (1e5, 1e6, 1e7):
        o = orbit_equilibrium(case, radius)
        misses.append(math.hypot(o.tip_behind - plane.tip_behind,
                                 o.payload_depth - plane.tip_below))
        lateral.append(abs(o.tip_lateral))
    assert misses[-1] < 1e-5 and lateral[-1] < 0.1
    # in the plane the turn's effect is even in 1/R (a right turn mirrors a left one), so
    # O(1/R^2); sideways it is O(1/R)
    assert 50 < misses[0] / misses[1] < 200 and 50 < misses[1] / misses[2] < 200
    assert 8 < lateral[0] / lateral[1] < 12 and 8 < lateral[1] / lateral[2] < 12


def _rigid_link_radius(radius: float, speed: float, length: float, g: float,
                       mass: float = 200.0, stiffness: float = math.inf,
                       across: bool = False) -> float:
    """A point mass on a link of length l hung from a point flying a circle of radius R,
    no drag: payload, axis and aircraft in line, tan(beta) = omega^2 |rho| / g with
    sin(beta) = (horizontal reach) / l.  Outside the circle (rho > R, reach rho - R) or,
    ``across``, beyond the axis (rho < 0, reach R - rho).  l = L (1 + T / EA) with
    T = m sqrt(g^2 + (omega^2 rho)^2)."""
    from scipy.optimize import brentq

    w2 = (speed / radius) ** 2
    rho, stretched = radius, length
    for _ in range(5):
        if across:  # the root beyond the reach where f changes sign first (the outer one)
            def f(r: float, ls: float = stretched) -> float:
                return (radius + r) / math.sqrt(ls**2 - (radius + r)**2) - w2 * r / g

            grid = np.linspace(0.0, (stretched - radius) * (1 - 1e-9), 2001)
            signs = np.sign([f(r) for r in grid])
            k = int(np.flatnonzero(np.diff(signs) > 0)[0])
            rho = -brentq(f, grid[k], grid[k + 1])
        else:
            e = brentq(lambda e, ls=stretched: e / math.sqrt(ls**2 - e**2)
                       - w2 * (radius + e) / g, 0.0, stretched * (1 - 1e-12))
            rho = radius + e
        stretched = length * (1 + mass * math.hypot(g, w2 * rho) / stiffness)
    return rho


NO_DRAG = dict(
    cable={"normal_drag_coefficient": 0.0, "tangential_drag_coefficient": 0.0,
           "density": 1.0, "youngs_modulus": 1.2e12},
    payload={"drag_coefficient": 0.0})
STIFFNESS = 1.2e12 * math.pi * 0.002**2 / 4


@pytest.mark.parametrize("radius", [800.0, 2000.0])
def test_no_drag_light_stiff_cable_orbit_is_the_conical_pendulum(radius):
    """Branch 0 (continued from the straight tow) swings out of the circle."""
    expected = _rigid_link_radius(radius, 45.0, 1500.0, 9.81, stiffness=STIFFNESS)
    errors = []
    for n in (3, 12):
        cable = {**NO_DRAG["cable"], "elements": n}
        o = orbit_equilibrium(_circle(radius, **{**NO_DRAG, "cable": cable}))
        errors.append(abs(o.payload_radius - expected))
        assert abs(o.payload_phase) < 1e-9  # no drag: payload, axis, aircraft in line
    assert max(errors) < 1e-5 * radius  # the cable's 5 g against the payload's 200 kg
    pend = pendulum_orbit(SphericalPendulumSystem(_circle(radius, **NO_DRAG)))
    assert pend.payload_radius == pytest.approx(
        _rigid_link_radius(radius, 45.0, 1500.0, 9.81), rel=1e-9)


def test_a_second_orbit_across_the_axis_from_a_guess():
    """The no-drag link has a second steady orbit beyond the axis; a guess on it finds it."""
    case = _circle(300.0, **NO_DRAG)
    rho = _rigid_link_radius(300.0, 45.0, 1500.0, 9.81, stiffness=STIFFNESS, across=True)
    reach = 300.0 - rho  # from the aircraft towards and past the centre (+y)
    depth = math.sqrt(1500.0**2 - reach**2)
    n = case.cable.elements
    guess = np.zeros(6 * n)
    guess[1::6] = reach * np.arange(1, n + 1) / n
    guess[2::6] = -depth * np.arange(1, n + 1) / n
    o = orbit_equilibrium(case, guess=guess * 1.001)
    assert o.payload_radius == pytest.approx(rho, abs=1e-5 * 300.0)
    assert o.payload_radius < 0  # across the axis


def test_heavier_cable_moves_away_from_the_rigid_link_as_expected():
    """Sanity of the limit above: with the Table 1 cable mass the rigid link is off by
    more, so the test above does test the cable's mass."""
    sections = {**NO_DRAG, "cable": {**NO_DRAG["cable"], "density": 30000.0}}
    o = orbit_equilibrium(_circle(800.0, **sections))
    expected = _rigid_link_radius(800.0, 45.0, 1500.0, 9.81, stiffness=STIFFNESS)
    assert abs(o.payload_radius - expected) > 0.05


def test_uniform_wind_leaves_the_orbit_in_the_air_mass_unchanged():
    period = 2 * math.pi * 2000.0 / 45.0
    wind = (6.0, -4.0, 0.0)
    still = _circle(maneuver={"duration": period / 2})
    windy = still.updated({"environment": {"wind": list(wind)}})
    a = simulate(SpatialMultiLinkSystem.from_case(still))
    b = simulate(SpatialMultiLinkSystem.from_case(windy))
    for key in ("tip_behind", "tip_lateral", "tip_below", "top_tension"):
        assert float(np.max(np.abs(a[key] - b[key]))) < 1e-9 * max(1.0, float(np.max(a[key])))
    # over the ground the whole picture drifts with the wind
    np.testing.assert_allclose(b["payload_east"] - a["payload_east"], wind[0] * a.t,
                               atol=1e-6)
    np.testing.assert_allclose(b["aircraft_north"] - a["aircraft_north"], wind[1] * a.t,
                               atol=1e-6)
    # a vertical wind is not a drift: it blows through the cable
    updraft = orbit_equilibrium(still.updated({"environment": {"wind": [0.0, 0.0, 3.0]}}))
    assert abs(updraft.payload_depth - orbit_equilibrium(still).payload_depth) > 1.0


def test_gusts_table_is_held_outside_and_accelerates_the_frame(tmp_path):
    path = tmp_path / "gust.csv"
    path.write_text("time,east,north,up\n10,0,0,0\n20,5,0,0\n")
    c = case_with(environment={"wind": str(path)}, maneuver={"duration": 40.0,
                                                             "aircraft_acceleration": []})
    assert c.spatial
    run = simulate(SpatialMultiLinkSystem.from_case(c))
    assert run.success
    # the air mass sped up to 5 m/s east and stays there: 5 (t - 15) m drift after 20 s
    assert run["aircraft_east"][-1] - 45.0 * 40.0 == pytest.approx(5.0 * 25.0, rel=1e-9)
    # the frame's acceleration swung the tip (forward, then back)
    assert np.ptp(run["tip_behind"]) > 0.5


def test_pendulum_reduces_to_the_plane_simple_models():
    case = tc.Case()
    options = SimulationOptions(method="DOP853", rtol=1e-11, atol=1e-11)
    single = simulate(SphericalPendulumSystem(case), options=options)
    improved = simulate(SphericalPendulumSystem(case, straight_match(case), name="improved"),
                        options=options)
    for ours, model in ((single, "single"), (improved, "improved")):
        theirs = tc.run(case, model, options=SimulationOptions(rtol=1e-11, atol=1e-11))
        for key in ("tip_behind", "tip_below"):
            # two integrators (scipy's DOP853 on the angles, the compiled DOPRI5 on eq. 4)
            # at 1e-11: observed 5e-6 m, 3e-9 of the cable length
            assert float(np.max(np.abs(ours[key] - theirs[key]))) < 1e-8 * 1500.0, (model,
                                                                                    key)
        assert not np.any(ours["phi"])


def test_orbit_match_puts_the_pendulum_on_the_cable_orbit():
    case = _circle()
    match = orbit_match(case)
    pend = pendulum_orbit(SphericalPendulumSystem(case, match.parameters))
    np.testing.assert_allclose(pend.payload, match.orbit.payload, atol=1e-6)
    s = match.parameters.turn_drag_fraction
    assert 0.5 < s < 1.0  # the lumped drag sees less of the turn than the tip does
    # and s has a limit as the turn widens (measured 0.8154)
    wide = orbit_match(case, 1e5).parameters
    assert wide.turn_drag_fraction == pytest.approx(s, abs=0.01)
    assert wide.p1 == pytest.approx(straight_match(case).p1, rel=1e-3)


def test_right_turn_mirrors_a_left_turn():
    left = orbit_equilibrium(_circle(1500.0))
    right = orbit_equilibrium(_circle(-1500.0))
    np.testing.assert_allclose(right.positions[:, 1], -left.positions[:, 1], atol=1e-9)
    assert right.payload_radius == pytest.approx(left.payload_radius, rel=1e-12)
    assert right.payload_phase == pytest.approx(left.payload_phase, rel=1e-12)


def test_branch_choice_and_errors():
    case = _circle()
    with pytest.raises(OperatingPointError, match="branch = 5"):
        orbit_equilibrium(case, branch=5)
    again = orbit_equilibrium(case, guess=orbit_equilibrium(case).state())
    assert again.residual < 1e-9  # N


def test_case_file_errors_name_the_key():
    with pytest.raises(CaseFileError, match="turn_radius"):
        case_with(tow={"path": "circle"})
    with pytest.raises(CaseFileError, match="wind"):
        case_with(environment={"wind": [1.0, 2.0]})
    with pytest.raises(CaseFileError, match="turn_rate"):
        _circle(maneuver={"turn_rate": [[1.0, 2.0, 3.0]]})
    with pytest.raises(ValueError, match="plane-only"):
        tc.run(_circle(), "exact")


def test_turn_matched_model_follows_the_cable_through_a_turn_better():
    from towcable.matching.turn_study import run_turn_study, turn_errors

    errors = turn_errors(run_turn_study(tc.Case(), 2000.0))
    steady = {name: max(row[f"{k}_steady_turn_m"] for k in ("tip_behind", "tip_lateral",
                                                            "tip_below"))
              for name, row in errors.items()}
    whole = {name: max(row[f"{k}_max_m"] for k in ("tip_behind", "tip_lateral",
                                                    "tip_below"))
             for name, row in errors.items()}
    # measured (docs/usage.md, docs/spatial.md): in the held turn single 600 m, improved 71 m,
    # turn-matched 2.0 m; over the whole maneuver turn-matched 11.6-36.3 m by axis
    assert steady["turn_matched"] < 2.2
    assert steady["improved"] == pytest.approx(71.0, abs=0.5)
    assert steady["single"] > 590.0
    assert whole["turn_matched"] < 37.0
    row = errors["turn_matched"]
    assert min(row[f"{k}_max_m"] for k in ("tip_behind", "tip_lateral", "tip_below")) > 11.0


def test_cli_circle_equilibrium_and_simulate(tmp_path):
    import json

    from typer.testing import CliRunner

    from towcable.cli import app

    case = tmp_path / "circle.toml"
    case.write_text('[tow]\nspeed = 50.0\npath = "circle"\nturn_radius = 500.0\n'
                    '[cable]\nlength = 3000.0\n[maneuver]\nduration = 20.0\n'
                    'aircraft_acceleration = []\n')
    runner = CliRunner()
    result = runner.invoke(app, ["equilibrium", str(case), "--model", "multi", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["payload_radius_m"] == pytest.approx(-160.106, abs=1e-3)
    assert data["payload_phase_deg"] == pytest.approx(-21.783, abs=1e-3)
    assert data["payload_depth_m"] == pytest.approx(2881.012, abs=1e-3)
    assert data["top_tension_N"] == pytest.approx(2209.135, abs=1e-3)
    out = tmp_path / "run"
    result = runner.invoke(app, ["simulate", str(case), "--model", "multi", "--out", str(out)])
    assert result.exit_code == 0, result.output
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    for column in ("tip_lateral_m", "aircraft_east_m", "payload_north_m", "payload_up_m"):
        assert column in header
    assert (out / "top_view.png").stat().st_size > 5000
    assert (out / "view_3d.png").stat().st_size > 5000
    bad = tmp_path / "bad.toml"
    bad.write_text('[tow]\npath = "circle"\n')
    result = runner.invoke(app, ["equilibrium", str(bad)])
    assert result.exit_code != 0 and "turn_radius" in result.output


def test_reel_payout_in_3d_equals_the_plane_reel_run():
    """The split/merge re-meshing is shared: a straight 3-D tow paying out 200 m and back
    re-meshes at the same times and follows the plane run (tolerance 1e-10)."""
    case = case_with(maneuver={"duration": 160.0, "aircraft_acceleration": [],
                               "reel_acceleration": [[10.0, 20.0, 2.0], [20.0, 30.0, -2.0],
                                                     [90.0, 100.0, -2.0],
                                                     [100.0, 110.0, 2.0]]})
    options = SimulationOptions(rtol=1e-10, atol=1e-10)
    plane = tc.run(case, "multi", options=options)
    spatial = simulate(SpatialMultiLinkSystem.from_case(case), options=options)
    assert spatial.success and plane.success
    assert np.array_equal(spatial["elements"], plane["elements"])
    assert spatial["elements"].max() > case.cable.elements  # it did split
    for key in ("tip_behind", "tip_below"):
        assert float(np.max(np.abs(spatial[key] - plane[key]))) < 1e-6  # m; observed 1.1e-7


@pytest.mark.parametrize("command", [["control"], ["linearize"], ["modes"], ["plan"],
                                     ["calibrate"], ["reproduce"]])
def test_plane_only_commands_refuse_a_3d_case_in_one_line(tmp_path, command):
    from typer.testing import CliRunner

    from towcable.cli import app

    case = tmp_path / "circle.toml"
    # linearize, modes, control and calibrate take a circle; a scheduled turn has no
    # steady state to linearise about
    case.write_text('[maneuver]\nturn_rate = [[10.0, 20.0, 1.0]]\n'
                    if command[0] in ("linearize", "modes", "control", "calibrate")
                    else '[tow]\npath = "circle"\nturn_radius = 800.0\n')
    result = CliRunner().invoke(app, [*command, str(case), "--out", str(tmp_path / "o")]
                                if command[0] in ("control", "plan", "calibrate", "reproduce")
                                else [*command, str(case)])
    assert result.exit_code != 0
    assert "plane-only" in result.output and "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1, result.output
    assert not (tmp_path / "o").exists()


def test_each_cable_compiles_its_own_right_hand_side():
    """The 3-D cable's kernel arguments carry the SPATIAL marker, and the compiled
    ``evaluate`` picks the right-hand side from the arguments' type (a plane run never
    compiles the 3-D one): the same plane state gives the plane rate through the plane
    arguments and, embedded in 3-D, the same numbers through the 3-D ones."""
    from towcable.kernels import multi_link_solver as solver

    case = case_with(tow={"altitude": 3000.0}, environment={"turbulence": {
        "model": "dryden", "intensity": "moderate", "seed": 3}})
    plane = MultiLinkSystem.from_case(case)
    spatial = SpatialMultiLinkSystem.from_case(case)
    assert len(plane._args) == solver.PLANE_ARGS
    assert len(spatial._args) == solver.PLANE_ARGS + 1
    assert spatial._args[-1] == solver.SPATIAL
    assert spatial._args[:solver.CONSTANTS] == plane._args[:solver.CONSTANTS]
    with pytest.raises(ValueError, match="kernel arguments: 14"):
        solver.spatial_args(spatial._args)
    y = plane.initial_state() + 0.3 * np.random.default_rng(2).standard_normal(36)
    coef, lefts = plane.chunk_inputs(5.0, 5.0)
    f = solver.evaluate(5.0, y, coef, lefts, plane._lengths.copy(), plane._sum_below,
                        plane._args)
    # the 3-D rows: the plane's four, no turn and no wind, the distance flown, and the
    # air-mass track: east at the distance flown, heading 0
    coef3 = np.zeros((12, 4))
    lefts3 = np.zeros(12)
    coef3[:4] = coef[:4]
    lefts3[:4] = lefts[:4]
    for row in (solver.SPATIAL_DISTANCE_ROW, solver.TRACK_EAST_ROW):
        coef3[row] = coef[solver.DISTANCE_ROW]
        lefts3[row] = lefts[solver.DISTANCE_ROW]
    y3 = np.zeros(54)
    for c2, c3 in ((0, 0), (1, 2), (2, 3), (3, 5)):
        y3[c3::6] = y[c2::4]
    meta, unit, sigma, corr = spatial._args[solver.CONSTANTS]
    no_lateral = sigma.copy()
    no_lateral[:, 1] = 0.0
    along_and_up = (*spatial._args[:solver.CONSTANTS], (meta, unit, no_lateral, corr),
                    solver.SPATIAL)
    f3 = solver.evaluate(5.0, y3, coef3, lefts3, plane._lengths.copy(), plane._sum_below,
                         along_and_up)
    # with the lateral gust left out, the plane's cable in the same gusts, bit for bit
    for c2, c3 in ((0, 0), (1, 2), (2, 3), (3, 5)):
        assert np.array_equal(f3[c3::6], f[c2::4])
    assert np.all(f3[4::6] == 0.0)
    # the lateral gust pushes the 3-D cable sideways
    sideways = solver.evaluate(5.0, y3, coef3, lefts3, plane._lengths.copy(),
                               plane._sum_below, spatial._args)
    assert np.all(sideways[4::6] != 0.0)


def _orbit_residual(r: np.ndarray, n: int, speed: float, radius: float) -> np.ndarray:
    """Force balance in the frame turning with the aircraft (x forward, y left, z up, the
    aircraft at the origin, the turn's axis at (0, R)): tension, cross-flow drag of each
    element at its midpoint on its stretched length (half to each end node) in the air at
    rest, the payload's drag, weight, and the centrifugal force m Omega^2 (r - c)."""
    rho, d, cn, ct = 1.225, 0.002, 1.1, 0.022
    w = 3000.0 * math.pi * d**2 / 4
    ea = 1.2e11 * math.pi * d**2 / 4
    m_p, g, length = 200.0, 9.81, 1500.0
    omega = speed / radius
    centre = np.array([0.0, radius, 0.0])
    nodes = np.vstack([np.zeros(3), r.reshape(n, 3)])
    seg = np.diff(nodes, axis=0)
    stretched = np.linalg.norm(seg, axis=1)
    tangent = seg / stretched[:, None]
    unstrained = length / n
    tension = ea * (stretched - unstrained) / unstrained
    mass = np.full(n + 1, w * unstrained)
    mass[-1] = 0.5 * w * unstrained + m_p

    def velocity(p: np.ndarray) -> np.ndarray:  # ground velocity of a point at rest here
        return omega * np.cross([0.0, 0.0, 1.0], p - centre)

    force = np.zeros((n + 1, 3))
    force[:-1] += tension[:, None] * tangent
    force[1:] -= tension[:, None] * tangent
    for k in range(n):
        v = -velocity(0.5 * (nodes[k] + nodes[k + 1]))  # air relative to the element
        v_t = (v @ tangent[k]) * tangent[k]
        v_n = v - v_t
        drag = 0.5 * rho * d * stretched[k] * (cn * np.linalg.norm(v_n) * v_n
                                               + ct * np.linalg.norm(v_t) * v_t)
        force[k] += 0.5 * drag
        force[k + 1] += 0.5 * drag
    v_p = -velocity(nodes[-1])
    force[-1] += 0.5 * rho * 0.75 * 0.47 * np.linalg.norm(v_p) * v_p
    outward = nodes - centre
    outward[:, 2] = 0.0
    force += mass[:, None] * (omega**2 * outward - np.array([0.0, 0.0, g]))
    return force[1:].ravel()


def test_the_r2000_orbit_against_statics_written_out_here():
    """docs/usage.md and docs/spatial.md: Table 1 at R = 2000 m, 45 m/s: payload radius
    1932.17 m, phase -30.19 deg, depth 1043.05 m, top tension 2138.13 N, here from a
    force balance in the turning frame solved by scipy from the straight-tow shape."""
    from scipy.optimize import root

    n, speed, radius = 9, 45.0, 2000.0
    plane = tc.equilibrium(tc.builtin_case(), "multi")
    guess = np.column_stack([-np.array(plane.to_dict()["nodes_behind_m"][1:]),
                             np.zeros(n),
                             -np.array(plane.to_dict()["nodes_below_m"][1:])]).ravel()
    sol = root(_orbit_residual, guess, args=(n, speed, radius), method="lm",
               options={"xtol": 1e-14})
    assert sol.success, sol.message
    assert np.abs(_orbit_residual(sol.x, n, speed, radius)).max() < 1e-7  # N
    payload = sol.x[-3:]
    reach = np.array([payload[0], payload[1] - radius])
    payload_radius = float(np.hypot(*reach))
    phase = math.degrees(math.atan2(payload[0], radius - payload[1]))
    top = np.linalg.norm(sol.x[:3])
    ea = 1.2e11 * math.pi * 0.002**2 / 4
    tension = ea * (top - 1500.0 / n) / (1500.0 / n)
    orbit = tc.equilibrium(_circle(), "multi").to_dict()
    assert orbit["payload_radius_m"] == pytest.approx(payload_radius, abs=1e-6)
    assert orbit["payload_phase_deg"] == pytest.approx(phase, abs=1e-8)
    assert orbit["payload_depth_m"] == pytest.approx(-payload[2], abs=1e-6)
    assert orbit["top_tension_N"] == pytest.approx(tension, abs=1e-5)
    assert (round(payload_radius, 2), round(phase, 2), round(-payload[2], 2),
            round(tension, 2)) == (1932.17, -30.19, 1043.05, 2138.13)
    # 35 m lower than on the straight tow (docs/spatial.md)
    assert -payload[2] - plane.tip_below == pytest.approx(34.6, abs=0.05)
