"""Single-link model (eqs. 1-8): closed-form limits and invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest

from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.statics.equilibria import single_link_equilibrium
from towcable.systems.single import SingleLinkSystem

from .conftest import case_with

TIGHT = SimulationOptions(method="DOP853", rtol=1e-11, atol=1e-12, output_interval=0.05)


PAYLOAD_DIAMETER = math.sqrt(4 * 0.75 / math.pi)  # Table 1's area 0.75 m^2 = pi d_p^2 / 4


def eq7_as_printed(speed: float, rho=1.225, d_p=PAYLOAD_DIAMETER, c_d=0.47,
                   m_p=200.0, rho_c=3000.0, l_e=1500.0, d_c=0.002, g=9.81) -> float:
    """Eq. 7 exactly as printed, written out here independently of the package [rad]."""
    return math.atan(math.pi * rho * speed**2 * c_d * d_p**2
                     / (g * (8 * m_p + math.pi * rho_c * l_e * d_c**2)))


@pytest.mark.parametrize("speed", [20.0, 45.0, 60.0, 85.0])
def test_equilibrium_is_eq7_as_printed(speed):
    """Eq. 7 as printed (half the cable mass at the payload) to 1e-9 relative."""
    eq = single_link_equilibrium(case_with(tow={"speed": speed}))
    theta = eq7_as_printed(speed)
    assert eq.theta == pytest.approx(theta, rel=1e-9)
    assert eq.tip_behind == pytest.approx(1500.0 * math.sin(theta), rel=1e-9)
    assert eq.tip_below == pytest.approx(1500.0 * math.cos(theta), rel=1e-9)


def test_equilibrium_at_45_m_s():
    """Table 1 at 45 m/s: theta_e = 12.147 deg, tip 315.62 m behind, 1466.42 m below."""
    eq = single_link_equilibrium(case_with())
    assert eq.theta_deg == pytest.approx(12.147, abs=5e-4)
    assert eq.tip_behind == pytest.approx(315.62, abs=0.01)
    assert eq.tip_below == pytest.approx(1466.42, abs=0.01)


def test_whole_cable_mass_option():
    """``singlelink.cable_mass = "whole"`` lumps all of w l: 11.757 deg at 45 m/s."""
    eq = single_link_equilibrium(case_with(singlelink={"cable_mass": "whole"}))
    assert eq.theta_deg == pytest.approx(11.757, abs=5e-4)
    w = 3000.0 * math.pi * 0.002**2 / 4
    expected = math.atan(0.5 * 1.225 * 0.75 * 0.47 * 45.0**2 / ((200.0 + w * 1500.0) * 9.81))
    assert eq.theta == pytest.approx(expected, rel=1e-12)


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
