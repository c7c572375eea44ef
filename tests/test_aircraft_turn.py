"""The tow aircraft flown as a plant on a circle (docs/aircraft.md): it rests at the
statics' trim, its bank holds the turn, the whole tow's energy balance closes, and a turn
that needs more bank than the limit fails."""

from __future__ import annotations

import csv
import itertools
import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, solve_ivp
from typer.testing import CliRunner

from towcable.cli import app
from towcable.control.aircraft_turn import EXTRA_STATES, AircraftTurn
from towcable.registry import aircraft_trim

from .conftest import case_with

SPEED_CHANGE = {"duration": 40.0, "aircraft_acceleration": [[10.0, 30.0, 0.5]]}


@pytest.mark.parametrize("radius", [2000.0, -1500.0])
def test_the_plant_rests_at_the_statics_trim_on_a_circle(radius):
    """Left and right turns, every 3-D model: started on its steady orbit with the trimmed
    thrust, the plant does not move (rates below 1e-9 of the state's scale), and the
    thrust, bank and pulls it computes from the state (the compiled pull kernel for the
    cable, the link's tension for a pendulum) equal the statics' trim (the orbit's
    tensions, :func:`~towcable.statics.trim.orbit_pull`) to 1e-9."""
    case = case_with(tow={"path": "circle", "turn_radius": radius}, aircraft={})
    for model in ("multi", "single", "improved"):
        plant = AircraftTurn(case, model, name=model)
        y0 = plant.initial_state()
        rates = plant.rhs(0.0, y0)[:-3]  # heading and ground track move, of course
        assert np.max(np.abs(rates)) < 1e-9 * max(1.0, np.max(np.abs(y0))), model
        trim = aircraft_trim(case, model)
        s = plant.sample(0.0, y0)
        got = (s["thrust"], s["aircraft_drag"], s["cable_pull_behind"], s["cable_pull_down"],
               s["cable_pull_outward"])
        want = (trim.thrust, trim.aircraft_drag, trim.cable_pull_behind,
                trim.cable_pull_down, trim.cable_pull_outward)
        assert np.allclose(got, want, rtol=0.0, atol=1e-9 * trim.thrust), model
        assert math.degrees(s["bank"]) == pytest.approx(trim.bank_deg, abs=1e-9)
        assert math.copysign(1.0, s["bank"]) == math.copysign(1.0, radius)


def _energy(case, turn_rate, t, y):
    """(energy [J], dissipated power [W]) of aircraft, cable and payload at the samples,
    written here from the state: node velocities through still air ``V e_x + v + omega z
    x r`` (the heading frame turning at the aircraft's turn rate), half of each element's
    mass at either end (the top half riding with the aircraft), midpoint drag, the
    payload's drag, EA strain energy and the dashpots' c (dl/dt)^2."""
    c, env, a = case.cable, case.environment, case.aircraft
    n = c.elements
    x = y[:-EXTRA_STATES]
    speed = x[6 * n]
    omega = turn_rate
    nodes = x[:6 * n].reshape(n, 6, -1)
    l0 = np.full(n, c.length / n)
    mass = 0.5 * c.mass_per_length * (l0 + np.append(l0[1:], 0.0))
    mass[-1] += case.payload.mass
    zero = np.zeros((1, t.size))
    r = [np.vstack([zero, nodes[:, k]]) for k in range(3)]
    v = [np.vstack([zero, nodes[:, 3 + k]]) for k in range(3)]
    u = [speed + v[0] - omega * r[1], v[1] + omega * r[0], v[2]]
    kinetic = (0.5 * (a.mass + 0.5 * c.mass_per_length * l0[0]) * speed ** 2
               + np.sum(0.5 * mass[:, None] * sum(w[1:] ** 2 for w in u), axis=0))
    potential = np.sum(mass[:, None] * env.gravity * r[2][1:], axis=0)
    d = [np.diff(w, axis=0) for w in r]
    length = np.sqrt(sum(w ** 2 for w in d))
    tangent = [w / length for w in d]
    strain = np.sum(0.5 * c.axial_stiffness * (length - l0[:, None]) ** 2 / l0[:, None],
                    axis=0)
    rate = sum(tk * np.diff(w, axis=0) for tk, w in zip(tangent, u, strict=True))
    mid = [0.5 * (w[:-1] + w[1:]) for w in u]
    along = sum(m * tk for m, tk in zip(mid, tangent, strict=True))
    normal = [m - along * tk for m, tk in zip(mid, tangent, strict=True)]
    size = np.sqrt(sum(w ** 2 for w in normal))
    q = 0.5 * env.air_density * c.diameter * length
    cn, ct = c.normal_drag_coefficient, c.tangential_drag_coefficient
    drag = [-q * (cn * size * nk + ct * np.abs(along) * along * tk)
            for nk, tk in zip(normal, tangent, strict=True)]
    payload = 0.5 * env.air_density * case.payload.drag_area * case.payload.drag_coefficient
    tip = np.sqrt(sum(w[-1] ** 2 for w in u))
    dissipated = (-np.sum(sum(f * m for f, m in zip(drag, mid, strict=True)), axis=0)
                  + payload * tip ** 3 + np.sum(c.damping * rate ** 2, axis=0))
    return kinetic + potential + strain, dissipated


def _balance(case, cuts):
    """(energy change less net work, thrust work, stored, dissipated, outputs) of the
    cable's plant flown by its autopilots, integrated between the inputs' ``cuts``."""
    plant = AircraftTurn(case, "multi")
    times, states, y = [], [], plant.initial_state()
    for start, end in itertools.pairwise(cuts):
        run = solve_ivp(plant.rhs, (start, end), y, method="LSODA", rtol=1e-7, atol=1e-7,
                        dense_output=True)
        assert run.success, run.message
        t = np.linspace(start, end, round((end - start) / 0.1) + 1)
        times.append(t)
        states.append(run.sol(t))
        y = run.y[:, -1]
    t, states = np.concatenate(times), np.concatenate(states, axis=1)
    out = plant.outputs(t, states)
    energy, dissipated = _energy(case, out["turn_rate"], t, states)
    thrust_power = out["thrust"] * out["speed"]
    net = cumulative_trapezoid(thrust_power - out["aircraft_drag"] * out["speed"]
                               - dissipated, t, initial=0.0)
    return (np.max(np.abs((energy - energy[0]) - net)), np.trapezoid(thrust_power, t),
            energy[-1] - energy[0], np.trapezoid(dissipated, t), out)


def test_the_whole_tows_energy_balance_closes_on_a_circle():
    """The case study's speed change (45 -> 55 m/s over 10-30 s) flown by the speed hold on
    the 2000 m circle, on the cable, to 40 s: int (T - D) V dt = Delta E + int
    dissipation within 1e-4 of the thrust's work (measured 4e-6; without the turn's rate
    of change in the frame, 1e-3).  Of 11.26 MJ thrust work the energy grows by 2.05 MJ
    and the cable and payload dissipate 3.61 MJ; the bank grows from 4.96 to 7.69 deg."""
    case = case_with(tow={"path": "circle", "turn_radius": 2000.0}, aircraft={},
                     maneuver=SPEED_CHANGE)
    assert case.multilink.drag_evaluation == "midpoint"
    assert case.multilink.drag_magnitude == "normal"
    error, thrust_work, stored, dissipated, out = _balance(case, (0.0, 10.0, 30.0, 40.0))
    assert error < 1e-4 * thrust_work
    assert out["speed"][-1] - out["speed"][0] > 9.5
    assert thrust_work == pytest.approx(11.26e6, rel=0.03)
    assert stored == pytest.approx(2.05e6, rel=0.03)
    assert dissipated == pytest.approx(3.61e6, rel=0.03)


def test_the_whole_tows_energy_balance_closes_through_a_scheduled_turn():
    """A 2 deg/s turn over 5-20 s from the straight tow (`maneuver.turn_rate`), flown by
    the heading hold and the speed hold on the cable, to 30 s: the energy balance closes
    within 1e-4 of the thrust's work (measured 7e-7 of 6.36 MJ) while the bank rolls in to
    9.7 deg and out (the turn's rate of change is large here), and the heading ends within
    1 deg of the schedule's 30 deg (30.24 deg)."""
    case = case_with(aircraft={}, maneuver={"duration": 30.0, "aircraft_acceleration": [],
                                            "turn_rate": [[5.0, 20.0, 2.0]]})
    error, thrust_work, _, _, out = _balance(case, (0.0, 5.0, 20.0, 30.0))
    assert error < 1e-4 * thrust_work, error / thrust_work
    assert np.degrees(out["heading"][-1]) == pytest.approx(30.0, abs=1.0)
    assert np.degrees(np.max(np.abs(out["bank"]))) > 5.0


def _run(tmp_path, text, model, *args):
    case = tmp_path / "case.toml"
    case.write_text(text)
    out = tmp_path / model
    done = CliRunner().invoke(app, ["simulate", str(case), "--model", model, "--out",
                                    str(out), "--no-plot", *args])
    return done, out


CIRCLE = ('[aircraft]\n[tow]\npath = "circle"\nturn_radius = 2000.0\n'
          '[maneuver]\nduration = 40.0\naircraft_acceleration = [[10.0, 30.0, 0.5]]\n')


@pytest.mark.parametrize("model", ["single", "improved", "multi"])
def test_the_csv_holds_the_aircrafts_balance_and_its_circle(tmp_path, model):
    """From timeseries.csv alone, through the speed change on the 2000 m circle: the
    speed gained is the acceleration column's integral (trapezoids on the 0.5 s samples,
    within 2e-3 of the speed change), the bank's tangent is the sideways force over the
    vertical one (``m V |omega| + P_out`` over ``m g + P_down``) to 1e-9, the momentum balance along
    the track (``(m + m_r) dV/dt = T - D - P_behind``, ``m_r`` the cable mass riding with
    the aircraft) to 1e-9 of the thrust, and the circle hold keeps the
    aircraft's turn rate within 5 % of V / R (1.7 %: the bank's lag) and its ground track
    within 5 m of the circle (1.7 m)."""
    done, out = _run(tmp_path, CIRCLE, model)
    assert done.exit_code == 0, done.output
    with open(out / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    t, speed, accel = col["t_s"], col["speed_m_s"], col["aircraft_acceleration_m_s2"]
    gained = cumulative_trapezoid(accel, t, initial=0.0)  # 7e-4: the trapezoids' error
    assert np.max(np.abs(speed - speed[0] - gained)) < 2e-3 * (speed.max() - speed.min())
    case = case_with(aircraft={})
    a = case.aircraft
    omega = np.radians(col["turn_rate_deg_s"])
    side = a.mass * speed * np.abs(omega) + col["cable_pull_outward_N"]
    vertical = a.mass * case.environment.gravity + col["cable_pull_down_N"]
    assert np.allclose(np.tan(np.radians(col["bank_deg"])), side / vertical, rtol=1e-9)
    assert np.allclose(omega, speed / 2000.0, rtol=0.05)  # the bank's lag: 1.7 %
    riding = (0.5 * case.cable.mass_per_length * case.cable.length / case.cable.elements
              if model == "multi"
              else case.cable.mass - case.lumped_mass_per_length * col["chord_length_m"])
    inertia = (a.mass + riding) * accel
    forces = col["thrust_N"] - col["aircraft_drag_N"] - col["cable_pull_behind_N"]
    assert np.max(np.abs(inertia - forces)) < 1e-9 * np.max(col["thrust_N"])
    radius = np.hypot(col["aircraft_east_m"], col["aircraft_north_m"] - 2000.0)
    assert np.max(np.abs(radius - 2000.0)) < 5.0  # measured 1.7 m


def test_a_turn_past_the_bank_limit_fails_in_one_line(tmp_path):
    """On a 400 m circle the trim banks 25.0 deg (`single`); speeding up to 55 m/s needs
    more than the 30 deg limit (at 19 s the circle hold asks for more), and the run fails
    then, writing nothing; the run's status is OUT_OF_DOMAIN."""
    from towcable.registry import run
    from towcable.simulation.result import Status

    text = CIRCLE.replace("2000.0", "400.0")
    tight = case_with(tow={"path": "circle", "turn_radius": 400.0}, aircraft={},
                      maneuver=SPEED_CHANGE)
    assert aircraft_trim(tight, "single").bank_deg == pytest.approx(25.0, abs=0.05)
    done, out = _run(tmp_path, text, "single")
    assert done.exit_code != 0
    assert "t = 19 s, beyond aircraft.bank_limit = 30 deg" in done.output, done.output
    assert len(done.output.strip().splitlines()) == 1
    assert not out.exists()
    failed = run(tight, "single", aircraft=True)
    assert failed.status == Status.OUT_OF_DOMAIN and "bank_limit" in failed.message

def test_thrust_and_bank_steps_on_a_short_light_cable_are_the_point_mass():
    """On a 500 m circle with a 0.5 mm cable of 0.5 m, aircraft, cable and payload turn as
    one point mass ``M``.  Flown with held commands (the plant's ``rates``): a 500 N
    thrust step at 5 s and a 5 deg bank step at 25 s.  The point mass, written and
    integrated here: ``M dV/dt = T - D(V, L) - k_p V^2`` with the lift ``L = M g /
    cos(phi)``, the turn rate ``g tan(phi) / V``, the engine's and the bank's lags.  The
    plant's speed follows it within 0.1 % of the speed change (single and improved;
    measured 5.9e-4 and 6.8e-4: the payload's swing off the aircraft's path).  Its turn
    rate follows the point mass's within 1e-3 until the bank step (1.5e-4), and within
    5e-3 after it (2.8e-3: the payload swings on its 0.5 m link, a lightly damped 1.4 s
    pendulum, and pulls the aircraft sideways)."""
    radius = 500.0
    case = case_with(tow={"path": "circle", "turn_radius": radius}, aircraft={},
                     cable={"length": 0.5, "diameter": 0.0005, "elements": 2})
    a, env = case.aircraft, case.environment
    total = a.mass + case.payload.mass + case.cable.mass
    k_p = 0.5 * env.air_density * case.payload.drag_area * case.payload.drag_coefficient
    g = env.gravity

    def drag(v: float, bank: float) -> float:
        q = 0.5 * env.air_density * v * v
        cl = total * g / math.cos(bank) / (q * a.wing_area)
        return q * a.wing_area * (a.zero_lift_drag_coefficient + a.induced_drag_factor * cl**2)

    bank0 = math.atan(45.0**2 / (g * radius))
    trim = drag(45.0, bank0) + k_p * 45.0**2

    def commands(t: float, thrust: float, bank: float) -> tuple[float, float]:
        """Each its own trim, stepped."""
        return (thrust + (500.0 if t >= 5.0 else 0.0),
                bank + (math.radians(5.0) if t >= 25.0 else 0.0))

    def rhs(t: float, y: np.ndarray) -> list[float]:
        v, thrust, bank = y
        thrust_command, bank_command = commands(t, trim, bank0)
        return [(thrust - drag(v, bank) - k_p * v * v) / total,
                (thrust_command - thrust) / a.thrust_time_constant,
                (bank_command - bank) / a.roll_time_constant]

    grid = np.arange(0.0, 45.0 + 1e-9, 0.5)
    ref = solve_ivp(rhs, (0.0, 45.0), [45.0, trim, bank0], t_eval=grid, rtol=1e-11,
                    atol=1e-11, max_step=0.05)
    change = ref.y[0] - 45.0
    turn = g * np.tan(ref.y[2]) / ref.y[0]
    for model in ("single", "improved"):
        plant = AircraftTurn(case, model, name=model)
        assert math.degrees(plant.trim_bank) == pytest.approx(math.degrees(bank0), abs=0.01)

        def flown(t: float, y: np.ndarray, plant=plant) -> np.ndarray:
            thrust_command, bank_command = commands(t, plant.trim, plant.trim_bank)
            return plant.rates(y, thrust_command, 0.0, bank_command)

        pieces = []
        y = plant.initial_state()
        for start, end in ((0.0, 5.0), (5.0, 25.0), (25.0, 45.0)):
            run = solve_ivp(flown, (start, end), y, method="LSODA", rtol=1e-8, atol=1e-8,
                            t_eval=grid[(grid >= start) & (grid < end + 1e-9)])
            assert run.success, run.message
            pieces.append(run.y[:, :-1] if end < 45.0 else run.y)
            y = run.y[:, -1]
        states = np.concatenate(pieces, axis=1)
        speed = states[plant.speed_index]
        assert np.max(np.abs((speed - 45.0) - change)) < 1e-3 * np.max(np.abs(change)), model
        rates = np.array([plant.balance(states[:, k], 0.0).turn_rate
                          for k in range(grid.size)])
        error = np.abs(rates / turn - 1.0)
        assert np.max(error[grid < 25.0]) < 1e-3, model  # measured 1.5e-4
        assert np.max(error) < 5e-3, model  # measured 2.8e-3


#: docs/aircraft.md's circle table: the speed change on the 3000 m circle (held out of the
#: turn calibration), 60 s: trimmed thrust [N], thrust at 60 s [N], bank at the start
#: and at 60 s [deg], speed at 60 s [m/s].
CIRCLE_ROWS = {"multi": (4698.4, 4856.6, 3.294, 5.113, 54.988),
               "calibrated": (4698.4, 4829.1, 3.294, 5.132, 54.961),
               "improved": (4698.4, 4802.9, 3.294, 5.180, 54.954),
               "single": (4698.4, 4878.1, 3.294, 5.059, 54.976)}


def test_every_model_flies_the_aircraft_round_the_circle(turn_calibration):
    """The speed change on the 3000 m circle, to 60 s, with the speed hold: every model
    (`calibrated`: the turn calibration's scheduled pendulum) rests at its statics' trim
    at the start (thrust to 1e-9, bank to 1e-9 deg) and reaches 55 m/s within 0.1 m/s;
    docs/aircraft.md's table of thrust and bank (thrust within 1 %, bank within 0.05 deg,
    speed within 0.01 m/s).  With the turn's matched pull each simple model trims as the
    cable does (to 1e-9) and ends within 1.5 % of its thrust and 0.1 deg of its bank."""
    from towcable.registry import run

    case = case_with(tow={"path": "circle", "turn_radius": 3000.0}, aircraft={},
                     maneuver={**SPEED_CHANGE, "duration": 60.0})
    flown = {}
    for name, figures in CIRCLE_ROWS.items():
        model, cal = ("improved", turn_calibration) if name == "calibrated" else (name, None)
        r = run(case, model, calibration=cal, aircraft=True)
        assert r.success, r.message
        assert r.model == name
        trim = aircraft_trim(case, model, calibration=cal)
        assert r["thrust"][0] == pytest.approx(trim.thrust, rel=1e-9), name
        assert math.degrees(r["bank"][0]) == pytest.approx(trim.bank_deg, abs=1e-9), name
        assert r["speed"][-1] == pytest.approx(55.0, abs=0.1), name
        got = (r["thrust"][0], r["thrust"][-1], math.degrees(r["bank"][0]),
               math.degrees(r["bank"][-1]), r["speed"][-1])
        assert got[:2] == pytest.approx(figures[:2], rel=0.01), name
        assert got[2:4] == pytest.approx(figures[2:4], abs=0.05), name
        assert got[4] == pytest.approx(figures[4], abs=0.01), name
        flown[name] = got
    cable = flown["multi"]
    for name, got in flown.items():
        assert got[0] == pytest.approx(cable[0], rel=1e-9), name
        assert got[1] == pytest.approx(cable[1], rel=0.015), name
        assert got[3] == pytest.approx(cable[3], abs=0.1), name


def test_a_steady_wind_only_drifts_the_tow(tmp_path):
    """In a steady horizontal wind the tow flies in the air mass as in still air (the
    holds fly the circle in it): every column of the circle's run equals the still-air
    run's to 1e-9, but the aircraft's ground track, which drifts with the wind (10 m/s
    north: ``north + 10 t``); its trim is still air's.  A wind table or a vertical wind is
    refused in one line."""
    def columns(text, name):
        done, out = _run(tmp_path / name, text, "single")
        assert done.exit_code == 0, done.output
        with open(out / "timeseries.csv") as f:
            rows = list(csv.DictReader(f))
        return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}

    (tmp_path / "still").mkdir()
    (tmp_path / "windy").mkdir()
    still = columns(CIRCLE, "still")
    windy = columns(CIRCLE + "[environment]\nwind = [0.0, 10.0, 0.0]\n", "windy")
    for name, values in still.items():
        expected = values + (10.0 * still["t_s"] if name == "aircraft_north_m" else 0.0)
        assert np.allclose(windy[name], expected, rtol=1e-9, atol=1e-9), name
    drifting = case_with(tow={"path": "circle", "turn_radius": 2000.0}, aircraft={},
                         environment={"wind": [0.0, 10.0, 0.0]})
    assert aircraft_trim(drifting, "multi") == aircraft_trim(
        case_with(tow={"path": "circle", "turn_radius": 2000.0}, aircraft={}), "multi")
    done, _ = _run(tmp_path, CIRCLE + "[environment]\nwind = [0.0, 0.0, 1.0]\n", "single")
    assert done.exit_code != 0 and "a vertical wind" in done.output
    assert len(done.output.strip().splitlines()) == 1


def test_the_trim_on_a_scheduled_turn_is_the_plants_start():
    """A scheduled turn starts from the straight tow: there every model's trim
    (`equilibrium`: a pendulum's straight orbit with the turn's matched pull) is its
    plant's start and the cable's, to 1e-9."""
    case = case_with(aircraft={}, maneuver={"duration": 30.0, "aircraft_acceleration": [],
                                            "turn_rate": [[5.0, 20.0, 2.0]]})
    cable = aircraft_trim(case, "multi").thrust
    for model in ("multi", "single", "improved"):
        assert aircraft_trim(case, model).thrust == pytest.approx(cable, rel=1e-9), model
        assert AircraftTurn(case, model, name=model).trim == pytest.approx(cable, rel=1e-9)
