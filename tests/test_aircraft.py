"""The tow aircraft trimmed at a steady tow: the cable's pull against the cable's free
body, the trim against the point mass written here, and bad input in one line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

import towcable as tc
from towcable.case.constants import CableConstants
from towcable.cli import app
from towcable.kernels.drag import body_drag, crossflow_drag
from towcable.registry import aircraft_trim, equilibrium
from towcable.statics.trim import cable_pull

from .conftest import case_with

AIRCRAFT = {"aircraft": {}}


def test_the_cables_pull_is_its_free_body():
    """At rest the cable and payload are in balance, so their pull on the aircraft is the
    sum of every drag and weight on them: each element's drag from its stretched length
    and tangent in the static shape, the payload's drag, the weight of payload and cable
    (half the top element's rides with the aircraft and is in its pull).  The top
    element's tension, its half mass and half drag give the same pull to 1e-9 of it."""
    for speed in (30.0, 45.0, 70.0):
        case = case_with(**AIRCRAFT)
        eq = equilibrium(case, "multi", speed=speed)
        shape = eq.shape
        c = CableConstants.from_params(case)
        fx = fz = 0.0
        for k in range(case.cable.elements):
            dx = shape.node_x[k + 1] - shape.node_x[k]
            dz = shape.node_z[k + 1] - shape.node_z[k]
            length = math.hypot(dx, dz)
            drag = crossflow_drag(speed, 0.0, dx / length, dz / length, length,
                                  c.air_density, c.diameter, c.cn, c.ct, c.magnitude)
            fx, fz = fx + drag[0], fz + drag[1]
        px, pz = body_drag(speed, 0.0, c.payload_drag)
        weight = (case.payload.mass + case.cable.mass) * case.environment.gravity
        expected = (-(fx + px), weight - (fz + pz))
        behind, down = cable_pull(case, eq)
        scale = math.hypot(*expected)
        assert abs(behind - expected[0]) < 1e-9 * scale
        assert abs(down - expected[1]) < 1e-9 * scale


def test_a_single_links_pull_is_its_lumped_drag_and_the_whole_weight():
    """A single link pulls with its lumped drag behind, 0.5 rho A C_d (1 + p1E) V^2, and
    the weight of payload and whole cable down (the link carries m_p + mu l; the rest of
    the cable rides with the aircraft)."""
    case = case_with(**AIRCRAFT)
    from towcable.matching import plane as matching

    point = matching.match_equilibrium(case)
    weight = (case.payload.mass + case.cable.mass) * case.environment.gravity
    base = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient * case.tow.speed**2
    for model, p1 in (("single", 0.0), ("improved", point.p1e)):
        behind, down = cable_pull(case, equilibrium(case, model))
        assert behind == pytest.approx(base * (1.0 + p1), rel=1e-12)
        assert down == pytest.approx(weight, rel=1e-12)


def test_the_trim_is_the_point_mass_in_level_flight():
    """docs/aircraft.md's trim on Table 1 at 45 m/s: lift = weight + the cable's pull
    down, C_L = L / (q S), drag q S (C_D0 + k C_L^2), thrust = drag + the pull behind (to
    1e-9 of it), power = T V, with the defaults; the cable's figures of the docs' table,
    and every simple model trimmed as the cable (its payload's tension plus its matched
    pull, docs/aircraft.md) to 1e-6."""
    case = case_with(**AIRCRAFT)
    a = case.aircraft
    figures = (1932.7, 932.6, 2799.2, 4731.9, 212.9)
    cable = aircraft_trim(case, "multi")
    for model in ("multi", "improved", "single"):
        trim = aircraft_trim(case, model)
        q = 0.5 * case.environment.air_density * case.tow.speed**2
        lift = a.mass * case.environment.gravity + trim.cable_pull_down
        cl = lift / (q * a.wing_area)
        drag = q * a.wing_area * (a.zero_lift_drag_coefficient + a.induced_drag_factor * cl**2)
        assert trim.lift == pytest.approx(lift, rel=1e-12)
        assert trim.aircraft_drag == pytest.approx(drag, rel=1e-12)
        assert abs(trim.thrust - (trim.aircraft_drag + trim.cable_pull_behind)) \
            <= 1e-9 * trim.thrust
        assert trim.power == pytest.approx(trim.thrust * case.tow.speed, rel=1e-12)
        got = (trim.cable_pull_behind, trim.cable_pull_down, trim.aircraft_drag,
               trim.thrust, trim.power / 1e3)
        assert got == pytest.approx(figures, abs=0.06), model
        assert trim.thrust == pytest.approx(cable.thrust, rel=1e-6), model


def test_a_simple_models_pull_is_its_payloads_tension_and_the_matched_pull():
    """docs/aircraft.md: a simple model's pull at rest is its payload's own tension along
    the link, S_p = D V^2 sin(theta_E) + M g cos(theta_E) (the payload's drag D alone, M =
    m_p + mu l, written here), plus the matched pull; the docs' figures of both parts."""
    case = case_with(**AIRCRAFT)
    g, v = case.environment.gravity, case.tow.speed
    drag = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient
    rows = {"single": (437.2, 2031.3, 1495.4, -1098.8),
            "improved": (1242.6, 1185.2, 690.1, -252.7)}
    for model, figures in rows.items():
        eq = equilibrium(case, model)
        lumped = case.payload.mass + case.lumped_mass_per_length * eq.chord_length
        tension = drag * v * v * math.sin(eq.theta) + lumped * g * math.cos(eq.theta)
        trim = aircraft_trim(case, model)
        payload = (tension * math.sin(eq.theta), tension * math.cos(eq.theta))
        assert trim.cable_pull_behind - trim.matched_pull_behind == pytest.approx(
            payload[0], rel=1e-12)
        assert trim.cable_pull_down - trim.matched_pull_down == pytest.approx(
            payload[1], rel=1e-12)
        got = (*payload, trim.matched_pull_behind, trim.matched_pull_down)
        assert got == pytest.approx(figures, abs=0.06), model


def test_equilibrium_json_gains_the_trim_only_with_an_aircraft(tmp_path):
    """`equilibrium --json` adds thrust_N, aircraft_drag_N, cable_pull_behind_N,
    cable_pull_down_N and power_W with [aircraft], and nothing without it."""
    runner = CliRunner()
    case = tmp_path / "case.toml"
    case.write_text("[aircraft]\n")
    done = runner.invoke(app, ["equilibrium", str(case), "--json"])
    assert done.exit_code == 0, done.output
    data = json.loads(done.stdout)
    assert {"thrust_N", "aircraft_drag_N", "cable_pull_behind_N", "cable_pull_down_N",
            "power_W"} <= set(data)
    plain = json.loads(runner.invoke(app, ["equilibrium", "--json"]).stdout)
    assert not any(k in plain for k in ("thrust_N", "power_W"))


@pytest.mark.parametrize(("text", "words"), [
    ("[aircraft]\nmass = -3.0\n", "aircraft.mass"),
    ("[aircraft]\nwing_area = 0.0\n", "aircraft.wing_area"),
    ("[aircraft]\nbank_limit = 85.0\n", "(0, 80] deg"),
    ("[aircraft]\nthrust = [5000.0, 1000.0]\n", "min < max"),
    ("[aircraft]\nthrust = [0.0, 5500.0]\n[tow]\nspeed = 70.0\n",
     "needs 5790 N; with this cable it can hold 40.0-66.0 m/s"),
    ("[aircraft]\nthrust = [0.0, 4000.0]\n", "it can hold no steady tow"),
    ("[aircraft]\n[tow]\nspeed = 36.0\n",
     "needs C_L = 1.77, so the wing stalls; with this cable it can hold 40.0-98.0 m/s"),
    ('[aircraft]\n[tow]\npath = "circle"\nturn_radius = 250.0\n',
     "needs a bank of 37.5 deg"),
    ('[aircraft]\n[tow]\npath = "circle"\nturn_radius = 2000.0\n[environment]\n'
     'wind = [5.0, 0.0, 1.0]\n', "steady orbit"),
])
def test_bad_aircraft_input_is_one_line(tmp_path, text, words):
    """A negative mass or area, a bank limit outside 0-80 deg, a thrust range upside
    down, a thrust limit below the trimmed thrust (the speeds it can hold named, to the
    m/s), an orbit that needs more bank than the limit, and an aircraft on a circle in
    a vertical wind (no steady orbit to trim on): one line each."""
    case = tmp_path / "case.toml"
    case.write_text(text)
    done = CliRunner().invoke(app, ["equilibrium", str(case)])
    assert done.exit_code != 0
    assert words in done.output, done.output
    assert len(done.output.strip().splitlines()) == 1, done.output


def test_without_an_aircraft_nothing_changes():
    """A case without [aircraft] has none, and its equilibrium is today's."""
    case = tc.builtin_case()
    assert case.aircraft is None
    from towcable.case.errors import InputError

    with pytest.raises(InputError, match=r"\[aircraft\]"):
        aircraft_trim(case)
    assert np.isfinite(equilibrium(case, "multi").tip_below)


@pytest.mark.parametrize("radius", [2000.0, -1500.0])
def test_the_cables_pull_in_a_turn_is_its_free_body(radius):
    """On the steady orbit (left and right turns) the cable and payload turn rigidly
    about the axis: their pull on the aircraft is the sum of every element's drag at its
    midpoint's velocity omega z x (r - c), the payload's drag, every weight, and every
    mass's centripetal force reversed (the top element's upper half with the aircraft),
    to 1e-9 of the pull."""
    from towcable.kernels.drag import body_drag_3d, cable_drag
    from towcable.statics.trim import orbit_pull

    case = case_with(tow={"path": "circle", "turn_radius": radius}, **AIRCRAFT)
    orbit = equilibrium(case, "multi")
    c = CableConstants.from_params(case)
    w, g, omega = case.cable.mass_per_length, case.environment.gravity, orbit.turn_rate
    pos, n, lengths = orbit.positions, case.cable.elements, orbit.unstrained
    centre = np.array([0.0, radius, 0.0])

    def velocity(r: np.ndarray) -> np.ndarray:
        return omega * np.array([-(r[1] - radius), r[0], 0.0])

    force = np.zeros(3)
    for k in range(n):
        d = pos[k + 1] - pos[k]
        length = float(np.linalg.norm(d))
        v = velocity(0.5 * (pos[k] + pos[k + 1]))
        force += cable_drag(v[0], v[1], v[2], *(d / length), length, c.air_density,
                            c.diameter, c.cn, c.ct, c.magnitude)
    force += body_drag_3d(*velocity(pos[-1]), c.payload_drag)
    masses = [0.5 * w * lengths[0]] + [
        0.5 * w * (lengths[j - 1] + (lengths[j] if j < n else 0.0))
        + (case.payload.mass if j == n else 0.0) for j in range(1, n + 1)]
    for mass, r in zip(masses, pos, strict=True):
        arm = r - centre
        arm[2] = 0.0
        force += mass * (np.array([0.0, 0.0, -g]) + omega**2 * arm)
    expected = (-force[0], -force[2], -math.copysign(1.0, radius) * force[1])
    got = orbit_pull(case, orbit)
    assert np.max(np.abs(np.array(got) - expected)) < 1e-9 * np.linalg.norm(force)


def test_the_trim_in_a_turn_banks_the_lift():
    """docs/aircraft.md's orbit rows (Table 1 on the 2000 m circle at 45 m/s): the lift's
    vertical part holds the weight and the pull down, its horizontal part the turn's
    centripetal force and the pull outward (the cable pulls inward: the bank is below the
    5.9 deg a free aircraft needs), the thrust is drag plus pull behind to 1e-9.  With
    the turn's matched pull every simple model trims as the cable does; its link alone
    (the orbit's own pull) gives the second table."""
    from towcable.statics.trim import orbit_pull

    case = case_with(tow={"path": "circle", "turn_radius": 2000.0}, **AIRCRAFT)
    a = case.aircraft
    cable = (1843.1, 979.0, -498.2, 4.96, 2816.1, 4659.2)
    rows = {"multi": cable, "improved": cable, "single": cable}
    alone = {"improved": (1890.9, 2100.7, -634.8, 4.60, 4811.1),
             "single": (526.4, 2100.7, 139.4, 5.78, 3453.3)}
    v, omega = case.tow.speed, case.tow.speed / 2000.0
    for model, figures in rows.items():
        trim = aircraft_trim(case, model)
        if model in alone:
            from towcable.kernels.aircraft import level_flight
            from towcable.matching.orbit import simple_system
            from towcable.matching.pull import turn_pull_correction

            link = orbit_pull(case, equilibrium(case, model))
            thrust, _, _, _, bank = level_flight(
                a.mass, case.environment.gravity, case.environment.air_density,
                a.wing_area, a.zero_lift_drag_coefficient, a.induced_drag_factor, v,
                *link, omega)
            assert (*link, math.degrees(bank), thrust) == pytest.approx(alone[model],
                                                                      abs=0.06), model
            fit = turn_pull_correction(case, simple_system(case, model)).fit_error
            assert max(fit) < 1.0, model  # docs: under 1 N (measured 0.5 N)
        vertical = a.mass * case.environment.gravity + trim.cable_pull_down
        sideways = a.mass * v * omega + trim.cable_pull_outward
        assert trim.lift == pytest.approx(math.hypot(vertical, sideways), rel=1e-12)
        assert math.radians(trim.bank_deg) == pytest.approx(math.atan2(sideways, vertical),
                                                           rel=1e-12)
        assert abs(trim.thrust - trim.aircraft_drag - trim.cable_pull_behind) \
            <= 1e-9 * trim.thrust
        got = (trim.cable_pull_behind, trim.cable_pull_down, trim.cable_pull_outward,
               trim.bank_deg, trim.aircraft_drag, trim.thrust)
        assert got == pytest.approx(figures, abs=0.06), model
    free = math.degrees(math.atan(v * omega / case.environment.gravity))
    assert free == pytest.approx(5.89, abs=0.006)


def test_the_aircraft_in_the_loop_rests_at_its_trim():
    """`linearize --aircraft`: every plane model with the aircraft in the loop is at rest
    at the trim (the linearisation refuses a state that is not), its inputs are thrust and
    reel acceleration, and the pull it computes from the state equals the trim's pull
    from the statics to 1e-9."""
    from towcable.control.linearize import linearize as plane
    from towcable.control.linearize import model_pieces

    case = case_with(**AIRCRAFT)
    for model in ("single", "improved", "multi"):
        lm = plane(case, model, aircraft=True)
        assert lm.inputs == ("thrust", "reel_acceleration") and lm.states[-1] == "thrust"
        assert lm.operating_point.state[-1] == pytest.approx(
            aircraft_trim(case, model).thrust, rel=1e-12)
    from towcable.control.aircraft_plant import AircraftDynamics
    from towcable.matching.pull import pull_correction
    from towcable.statics.trim import payload_pull

    for model in ("single", "improved", "multi"):
        pieces = model_pieces(case, model, case.tow.speed)
        got = pieces.pull(pieces.x0, np.zeros(2))
        eq = equilibrium(case, model)
        want = (cable_pull(case, eq) if model == "multi"
                else payload_pull(case, eq.speed, eq.theta, eq.chord_length))
        assert np.max(np.abs(np.real(got) - want)) < 1e-9 * np.hypot(*want), model
        matched = None if model == "multi" else pull_correction(case, model)
        total = AircraftDynamics(pieces, case, matched).pull(pieces.x0, np.zeros(2))
        trim = aircraft_trim(case, model)
        assert np.max(np.abs(np.real(total) - (trim.cable_pull_behind, trim.cable_pull_down))
                      ) < 1e-9 * trim.thrust, model


def test_the_speed_mode_is_the_slope_of_the_thrust_curve():
    """With a short cable (5 m) the cable is quasi-static against the aircraft's speed,
    so the coupled model's speed mode is -T'(V) / (m + m_p + m_c), with T(V) the trimmed
    thrust of the statics at V +- 1 mm/s: within 1e-3 for single and multi; the engine's
    mode is -1 / tau.  docs/aircraft.md: at 45 m/s the default aircraft flies on the back
    side of its drag curve, so under a fixed thrust its speed drifts away, on Table 1's
    cable at +0.00188 1/s (multi; single, with its matched pull, +0.00186), within 8 % of
    the slope's value (the cable's swing is only about twenty times faster)."""
    from towcable.control.linearize import linearize as plane

    for length, elements, tol, documented in ((5.0, 2, 1e-3, None),
                                              (1500.0, 9, 0.08, {"single": 0.00186,
                                                                  "multi": 0.00188})):
        case = case_with(cable={"length": length, "elements": elements}, **AIRCRAFT)
        a = case.aircraft
        mass = a.mass + case.payload.mass + case.cable.mass
        for model in ("single", "multi"):
            h = 1e-3
            slope = (aircraft_trim(case.updated({"tow": {"speed": 45.0 + h}}), model).thrust
                     - aircraft_trim(case.updated({"tow": {"speed": 45.0 - h}}), model)
                     .thrust) / (2 * h)
            ev = np.linalg.eigvals(plane(case, model, aircraft=True).A)
            speed_mode = ev[np.argmin(np.abs(ev + slope / mass))].real
            assert speed_mode == pytest.approx(-slope / mass, rel=tol), (length, model)
            assert np.min(np.abs(ev + 1.0 / a.thrust_time_constant)) < 1e-9
            if documented is not None:
                assert speed_mode == pytest.approx(documented[model], abs=6e-6)


@pytest.mark.parametrize(("text", "args", "words"), [
    ("", ["--aircraft"], "needs an [aircraft] section"),
    ('[aircraft]\n[tow]\npath = "circle"\nturn_radius = 2000.0\n',
     ["--aircraft", "--cable-length", "1200"], "the case's own orbit"),
    ("[aircraft]\n", ["--aircraft", "--model", "multi", "--reduce", "12"],
     "with --reduce"),
])
def test_linearize_aircraft_refuses_in_one_line(tmp_path, text, args, words):
    """`linearize --aircraft` without [aircraft], on a circle off the case's orbit, or
    with --reduce."""
    case = tmp_path / "case.toml"
    case.write_text(text)
    done = CliRunner().invoke(app, ["linearize", str(case), *args])
    assert done.exit_code != 0 and words in done.output, done.output
    assert len(done.output.strip().splitlines()) == 1


def test_a_command_that_does_not_fly_the_aircraft_says_so(tmp_path):
    """`linearize` without --aircraft ignores [aircraft] and says so in one line on stderr
    (its JSON on stdout stays whole); `equilibrium` uses it and does not."""
    case = tmp_path / "case.toml"
    case.write_text("[aircraft]\n")
    runner = CliRunner()
    done = runner.invoke(app, ["linearize", str(case), "--json"])
    assert done.exit_code == 0, done.output
    assert "this command flies the aircraft's motion as given" in " ".join(done.stderr.split())
    assert json.loads(done.stdout)["inputs"][0] == "aircraft_acceleration"
    used = runner.invoke(app, ["equilibrium", str(case), "--json"])
    assert "note:" not in used.stderr and "thrust_N" in used.stdout


def test_the_calibrated_models_trim(full_calibration):
    """The calibrated model's link pulls with its scheduled lumped drag behind (the
    tangent of its angle times its lumped weight) and the weight of payload and whole
    cable down; with its matched pull its trim is the cable's (1e-6)."""
    case = case_with(**AIRCRAFT)
    eq = equilibrium(case, "improved", calibration=full_calibration)
    behind, down = cable_pull(case, eq)
    lumped = case.payload.mass + case.lumped_mass_per_length * eq.chord_length
    g = case.environment.gravity
    assert behind == pytest.approx(lumped * g * math.tan(eq.theta), rel=1e-12)
    assert down == pytest.approx((case.payload.mass + case.cable.mass) * g, rel=1e-12)
    trim = aircraft_trim(case, "improved", calibration=full_calibration)
    assert abs(trim.thrust - trim.aircraft_drag - trim.cable_pull_behind) <= 1e-9 * trim.thrust
    assert trim.thrust == pytest.approx(aircraft_trim(case, "multi").thrust, rel=1e-6)
    # the schedule matches the cable's tip, so its pull behind is the matched model's
    assert behind == pytest.approx(cable_pull(case, equilibrium(case, "improved"))[0],
                                   rel=0.01)


def test_the_defaults_are_the_documented_aircraft():
    """docs/aircraft.md's defaults: span 15.9 m on 26 m^2 (aspect ratio 9.7), an Oswald
    factor 0.8 (k = 1 / (pi e AR) = 0.041), 500 kW at the shaft through a propeller of
    efficiency 0.8 giving at most 9 kN at 45 m/s, 45 m/s being 87 kt."""
    from towcable.case.sections import AircraftSettings

    a = AircraftSettings()
    aspect = 15.9**2 / a.wing_area
    assert aspect == pytest.approx(9.7, abs=0.05)
    assert a.induced_drag_factor == pytest.approx(1.0 / (math.pi * 0.8 * aspect), abs=6e-4)
    assert a.thrust[1] == pytest.approx(500e3 * 0.8 / 45.0, rel=0.02)
    assert 45.0 / 0.514444 == pytest.approx(87.0, abs=0.5)


def _plant_run(tmp_path, text, model):
    """`towcable simulate` of ``text`` (a case file) on ``model``: its CSV columns."""
    case = tmp_path / f"{model}.toml"
    case.write_text(text)
    out = tmp_path / f"run_{model}"
    done = CliRunner().invoke(app, ["simulate", str(case), "--model", model, "--out",
                                    str(out), "--no-plot", "--output-interval", "0.5"])
    assert done.exit_code == 0, done.output
    lines = (out / "timeseries.csv").read_text().splitlines()
    names = lines[0].split(",")
    data = np.array([[float(v) for v in row.split(",")] for row in lines[1:]])
    return {name: data[:, k] for k, name in enumerate(names)}


def test_the_aircraft_flies_the_momentum_balance(tmp_path):
    """`simulate` with [aircraft] flies it as a plant (the speed hold on the case's +10 m/s
    step, 70 s): timeseries.csv's columns hold the aircraft's momentum balance,
    (m + m_r) dV/dt = T - D - P_behind, to 1e-4 of the largest term at every sample; the
    acceleration column integrates (trapezoids on the 0.5 s samples) to the speed
    column's change within 0.5 % of it; the speed hold ends on the schedule's 55 m/s."""
    text = ("[aircraft]\n[maneuver]\nduration = 70.0\n"
            "aircraft_acceleration = [[10.0, 30.0, 0.5]]\n")
    case = case_with(aircraft={})
    for model, riding in (("single", case.cable.mass - case.lumped_mass_per_length * 1500.0),
                          ("multi", 0.5 * case.cable.mass / case.cable.elements)):
        cols = _plant_run(tmp_path, text, model)
        mass = case.aircraft.mass + riding
        inertia = mass * cols["aircraft_acceleration_m_s2"]
        forces = cols["thrust_N"] - cols["aircraft_drag_N"] - cols["cable_pull_behind_N"]
        largest = np.max(np.abs(cols["thrust_N"]))
        assert np.max(np.abs(inertia - forces)) < 1e-4 * largest, model
        t, v, a = cols["t_s"], cols["speed_m_s"], cols["aircraft_acceleration_m_s2"]
        from scipy.integrate import cumulative_trapezoid

        integral = cumulative_trapezoid(a, t, initial=0.0)
        assert np.max(np.abs((v - v[0]) - integral)) < 5e-3 * np.ptp(v), model
        assert v[-1] == pytest.approx(55.0, abs=0.05), model


def test_a_thrust_step_on_a_short_light_cable_is_the_point_mass(tmp_path):
    """With a 5 m, 0.5 mm cable the aircraft and payload move as one point mass: after a
    500 N thrust step (autopilot "none", the engine's 1.5 s lag) the speed follows
    (m + m_p + m_c) dV/dt = T(t) - D(V) - k_p V^2 with the drag polar and the payload's
    drag written here, integrated apart, within 0.1 % of the speed change at every
    sample (single and improved)."""
    from scipy.integrate import solve_ivp

    text = ('[aircraft]\nautopilot = "none"\n[cable]\nlength = 5.0\ndiameter = 0.0005\n'
            'elements = 2\n[maneuver]\nduration = 60.0\nthrust = [[10.0, 60.0, 500.0]]\n')
    case = case_with(aircraft={"autopilot": "none"},
                     cable={"length": 5.0, "diameter": 0.0005, "elements": 2})
    a, env = case.aircraft, case.environment
    total = a.mass + case.payload.mass + case.cable.mass
    k_p = 0.5 * env.air_density * case.payload.drag_area * case.payload.drag_coefficient
    weight = (case.payload.mass + case.cable.mass) * env.gravity

    def drag(v: float) -> float:
        q = 0.5 * env.air_density * v * v
        cl = (a.mass * env.gravity + weight) / (q * a.wing_area)
        return q * a.wing_area * (a.zero_lift_drag_coefficient + a.induced_drag_factor * cl**2)

    trim = drag(45.0) + k_p * 45.0**2

    def rhs(t: float, y: np.ndarray) -> list[float]:
        v, thrust = y
        command = trim + (500.0 if t >= 10.0 else 0.0)
        return [(thrust - drag(v) - k_p * v * v) / total,
                (command - thrust) / a.thrust_time_constant]

    grid = np.arange(0.0, 60.0 + 1e-9, 0.5)
    ref = solve_ivp(rhs, (0.0, 60.0), [45.0, trim], t_eval=grid, rtol=1e-11, atol=1e-11,
                    max_step=0.05)
    change = ref.y[0] - 45.0
    # (the cable on so short and light a cable is too stiff for the plant's scipy
    # integrator: docs/aircraft.md)
    for model in ("single", "improved"):
        cols = _plant_run(tmp_path, text, model)
        assert np.max(np.abs((cols["speed_m_s"] - 45.0) - change)) < 1e-3 * np.max(
            np.abs(change)), model


@pytest.mark.parametrize(("text", "args", "words"), [
    ('[aircraft]\n[maneuver]\nthrust = [[1.0, 2.0, 100.0]]\n', [], 'autopilot = "none"'),
    ("[aircraft]\n", ["--controller", "lqr"], "not built yet"),
    ('[aircraft]\n[tow]\npath = "circle"\nturn_radius = 2000.0\n[environment]\n'
     'wind = [5.0, 0.0, 1.0]\n', [], "a vertical wind"),
    ("[aircraft]\n", ["--model", "exact"], "the aircraft flies single"),
    ("[aircraft]\n", ["--model", "multi", "--nodes"], "no node histories"),
])
def test_bad_plant_input_is_one_line(tmp_path, text, args, words):
    """A thrust schedule under the speed hold, a controller, a vertical wind, `exact`, and
    --nodes (the plant keeps no node histories), with the aircraft flown as a plant."""
    case = tmp_path / "case.toml"
    case.write_text(text)
    done = CliRunner().invoke(app, ["simulate", str(case), "--out", str(tmp_path / "o"),
                                    "--no-plot", *args])
    assert done.exit_code != 0 and words in done.output, done.output
    assert len(done.output.strip().splitlines()) == 1, done.output
    assert not (tmp_path / "o").exists()


def test_the_calibrated_model_carries_the_aircraft(full_calibration):
    """The plant on the calibrated model (its schedule's link and lag): it rests at the
    trim in a steady tow, and through a speed step its momentum balance holds to 1e-4 of
    the thrust."""
    from towcable.registry import run

    case = case_with(aircraft={}, maneuver={"duration": 40.0,
                                            "aircraft_acceleration": [[5.0, 15.0, 0.5]]})
    result = run(case, "improved", calibration=full_calibration, aircraft=True)
    assert result.success, result.message
    assert result.model == "calibrated"
    a = case.aircraft
    riding = case.cable.mass - case.lumped_mass_per_length * result["chord_length"]
    inertia = (a.mass + riding[0]) * result["aircraft_acceleration"]
    forces = result["thrust"] - result["aircraft_drag"] - result["cable_pull_behind"]
    assert np.max(np.abs(inertia - forces)) < 1e-4 * np.max(result["thrust"])
    assert result["speed"][-1] == pytest.approx(50.0, abs=0.2)


def test_the_link_alone_pulls_the_aircraft_wrongly():
    """docs/aircraft.md's "link alone" table: a simple model's whole link tension (and the
    cable's weight it does not carry) pulls the aircraft 10 % too hard behind on improved
    and 77 % too little on single, so the point mass in level flight, written here, needs
    6 % more and 29 % less thrust than the cable's trim."""
    case = case_with(**AIRCRAFT)
    a, env = case.aircraft, case.environment
    q_s = 0.5 * env.air_density * case.tow.speed ** 2 * a.wing_area
    cable = aircraft_trim(case, "multi")
    rows = {"improved": (2127.7, 2100.7, 5036.3, 0.10, 0.06),
            "single": (437.2, 2100.7, 3345.9, -0.77, -0.29)}
    for model, (behind_n, down_n, thrust_n, pull_off, thrust_off) in rows.items():
        behind, down = cable_pull(case, equilibrium(case, model))
        cl = (a.mass * env.gravity + down) / q_s
        thrust = q_s * (a.zero_lift_drag_coefficient + a.induced_drag_factor * cl ** 2) + behind
        assert (behind, down, thrust) == pytest.approx((behind_n, down_n, thrust_n), abs=0.06)
        assert behind / cable.cable_pull_behind - 1 == pytest.approx(pull_off, abs=0.005)
        assert thrust / cable.thrust - 1 == pytest.approx(thrust_off, abs=0.005)
