"""Single-link model (eqs. 1-8): closed-form limits and invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest

from towcable.equilibrium import single_link_equilibrium
from towcable.simulate import SimulationOptions, simulate
from towcable.systems.single import SingleLinkSystem

from .conftest import case_with

TIGHT = SimulationOptions(method="DOP853", rtol=1e-11, atol=1e-12, output_interval=0.05)


def test_equilibrium_matches_notes():
    """NOTES.md: theta_e = 11.76 deg at 45 m/s, tip about 306 m behind, 1469 m below."""
    eq = single_link_equilibrium(case_with())
    assert eq.theta_deg == pytest.approx(11.757, abs=5e-4)
    assert eq.tip_behind == pytest.approx(305.64, abs=0.01)
    assert eq.tip_below == pytest.approx(1468.53, abs=0.01)


def test_small_angle_period_and_energy():
    """Drag off, fixed length: period 2 pi sqrt(l/g) within 0.1 %; energy drift < 1e-6."""
    length, g = 1500.0, 9.81
    period = 2 * math.pi * math.sqrt(length / g)
    case = case_with(environment={"air_density": 0.0},
                     maneuver={"duration": 100 * period, "aircraft_acceleration": {
                         "kind": "segments", "segments": []}})
    theta0 = 0.01  # amplitude correction theta0^2/16 = 6e-6, far below 0.1 %
    result = simulate(SingleLinkSystem(case, theta0=theta0), options=TIGHT.model_copy(
        update={"output_interval": 0.25}))
    assert result.success
    theta = result["theta"]
    t = result.t
    # Downward zero crossings, linearly interpolated.
    k = np.nonzero((theta[:-1] > 0) & (theta[1:] <= 0))[0]
    crossings = t[k] - theta[k] * (t[k + 1] - t[k]) / (theta[k + 1] - theta[k])
    measured = np.mean(np.diff(crossings))
    assert len(crossings) >= 99
    assert measured == pytest.approx(period, rel=1e-3)
    energy = 0.5 * length**2 * result["theta_rate"] ** 2 + g * length * (1 - np.cos(theta))
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 1e-6


def test_angular_momentum_under_reel():
    """No gravity, no drag, no aircraft acceleration: l^2 thetadot constant within 1e-8."""
    case = case_with(
        environment={"air_density": 0.0, "gravity": 0.0},
        maneuver={"duration": 120.0,
                  "aircraft_acceleration": {"kind": "segments", "segments": []},
                  "reel_acceleration": {"kind": "segments", "segments": [
                      [0.0, 20.0, 1.0], [30.0, 50.0, -1.5], [60.0, 80.0, 0.5],
                      [90.0, 95.0, 4.0]]}},
    )
    result = simulate(SingleLinkSystem(case, theta0=0.3, thetadot0=0.002), options=TIGHT)
    assert result.success
    momentum = result["cable_length"] ** 2 * result["theta_rate"]
    assert np.ptp(result["cable_length"]) > 100.0  # the reel really moved
    assert np.max(np.abs(momentum / momentum[0] - 1.0)) < 1e-8


@pytest.mark.parametrize("speed", [20.0, 35.0, 45.0, 60.0, 80.0])
def test_equilibrium_holds_at_constant_speed(speed):
    case = case_with(tow={"speed": speed}, maneuver={
        "duration": 600.0, "aircraft_acceleration": {"kind": "segments", "segments": []}})
    eq = single_link_equilibrium(case)
    result = simulate(SingleLinkSystem(case), options=SimulationOptions(output_interval=5.0))
    assert result.success
    assert np.max(np.abs(result["theta"] - eq.theta)) < 1e-9


def test_acceleration_moves_tip_up_and_back():
    """The paper: when the speed increases the payload moves upwards and further behind."""
    result = simulate(SingleLinkSystem(case_with()))
    fast = single_link_equilibrium(case_with(tow={"speed": 55.0}))
    assert result.tip_behind[-1] > result.tip_behind[0]
    assert result.tip_below[-1] < result.tip_below[0]
    # After 270 s at 55 m/s the swing has settled onto the new equilibrium (eq. 7).
    assert result.tip_behind[-1] == pytest.approx(fast.tip_behind, abs=0.5)


def test_tip_rates_are_derivatives_of_the_tip():
    """The exact tip velocity output agrees with a central difference of the position."""
    result = simulate(SingleLinkSystem(case_with()),
                      options=SimulationOptions(rtol=1e-11, atol=1e-11, output_interval=0.01,
                                                max_step=0.5))
    sel = (result.t > 12.0) & (result.t < 28.0)
    for name in ("tip_behind", "tip_below"):
        numeric = np.gradient(result[name], result.t)
        assert np.max(np.abs(numeric[sel] - result[f"{name}_rate"][sel])) < 1e-4
        accel = np.gradient(result[f"{name}_rate"], result.t)
        assert np.max(np.abs(accel[sel] - result[f"{name}_acceleration"][sel])) < 1e-3
