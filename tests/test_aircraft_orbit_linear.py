"""`linearize --aircraft` on a circle: the plant of control/aircraft_turn.py linearised
about its trimmed orbit, with the thrust and the bank as inputs (docs/aircraft.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import StateSpace, lsim
from typer.testing import CliRunner

from towcable.cli import app
from towcable.control.aircraft_orbit import ORBIT_AIRCRAFT_INPUTS, linearize_aircraft_orbit
from towcable.control.aircraft_turn import AircraftTurn

from .conftest import case_with

CIRCLE = {"tow": {"path": "circle", "turn_radius": 2000.0}, "aircraft": {}}


@pytest.mark.parametrize("model", ["multi", "improved"])
def test_the_linear_model_follows_the_plant_through_small_steps(model):
    """A 50 N thrust step and a 0.2 deg bank step (both at 2 s), held for 30 s: the
    linear model's speed, turn rate, tip below and tip to the side follow the nonlinear
    plant under the same held commands within 2 % of each one's largest change (measured
    0.3-0.9 %: the rest is second order in the steps)."""
    case = case_with(**CIRCLE)
    lm = linearize_aircraft_orbit(case, model)
    assert lm.inputs == ORBIT_AIRCRAFT_INPUTS and lm.states[-2:] == ("thrust", "bank")
    plant = AircraftTurn(case, model, name=model)
    step = np.array([50.0, 0.0, np.radians(0.2)])
    grid = np.arange(0.0, 30.0 + 1e-9, 0.25)
    inputs = np.where(grid[:, None] >= 2.0, step, 0.0)
    _, linear, _ = lsim(StateSpace(lm.A, lm.B, lm.C, lm.D), inputs, grid, interp=False)

    def flown(t: float, y: np.ndarray) -> np.ndarray:  # the steps held from 2 s
        return plant.rates(y, plant.trim + step[0], 0.0, plant.trim_bank + step[2])

    # at rest until the steps (the trim is a rest point: the first 2 s move nothing)
    run = solve_ivp(flown, (2.0, 30.0), plant.initial_state(), method="LSODA", rtol=1e-9,
                    atol=1e-9, t_eval=grid[grid >= 2.0])
    assert run.success, run.message
    rest = np.array([lm.output_map(lm.operating_point.state)[k] for k in range(4)])
    for name in ("speed", "turn_rate", "tip_below", "tip_lateral"):
        k = lm.outputs.index(name)
        flown_values = []
        for j in range(run.t.size):
            state = run.y[:, j]
            forces = plant.balance(state, 0.0)
            x = state[:-6]
            values = {"speed": x[plant.speed_index], "turn_rate": forces.turn_rate}
            positions = plant.positions(x, forces.turn_rate)
            values["tip_below"], values["tip_lateral"] = positions[1], positions[3]
            flown_values.append(values[name])
        base = {"speed": plant.orbit.speed, "turn_rate": plant.orbit.turn_rate,
                "tip_below": rest[1], "tip_lateral": rest[3]}[name]
        change = np.array(flown_values) - base
        predicted = linear[grid >= 2.0, k]
        assert np.max(np.abs(change)) > 0.0
        assert np.max(np.abs(predicted - change)) < 0.02 * np.max(np.abs(change)), name


def test_linearize_aircraft_on_a_circle_prints_the_model(tmp_path):
    """`linearize --aircraft --json` on a circle: the inputs thrust, reel acceleration
    and bank, the states ending with thrust and bank, and the orbit's outputs with the
    speed and the turn rate."""
    case = tmp_path / "case.toml"
    case.write_text('[aircraft]\n[tow]\npath = "circle"\nturn_radius = 2000.0\n')
    done = CliRunner().invoke(app, ["linearize", str(case), "--model", "improved",
                                    "--aircraft", "--json"])
    assert done.exit_code == 0, done.output
    data = json.loads(done.stdout)
    assert data["inputs"] == list(ORBIT_AIRCRAFT_INPUTS)
    assert data["states"][-2:] == ["thrust", "bank"]
    assert data["outputs"][-2:] == ["speed", "turn_rate"]
