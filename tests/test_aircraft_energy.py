"""The whole tow's energy balance with the aircraft flown as a plant: the thrust's work
less the aircraft's drag work against the kinetic, potential and strain energy of
aircraft, cable and payload and what the cable's drag and dashpots dissipate, every term
written here from the plant's state (docs/aircraft.md)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, solve_ivp

from towcable.control.aircraft_tow import AircraftTow

from .conftest import case_with


def _cable_energy(case, t, y):
    """(energy [J], dissipated power [W]) of aircraft, cable and payload at the samples:
    the lumped masses of the cable (half of each element at either end, the top half
    riding with the aircraft), midpoint drag at the element's ground velocity (still
    air), the payload's drag, EA strain energy and the dashpots' c (dl/dt)^2."""
    c, env, aircraft = case.cable, case.environment, case.aircraft
    n = c.elements
    speed = y[4 * n]
    nodes = y[:4 * n].reshape(n, 4, -1)
    l0 = np.full(n, c.length / n)  # no reel in this maneuver
    mass = 0.5 * c.mass_per_length * (l0 + np.append(l0[1:], 0.0))
    mass[-1] += case.payload.mass
    zero = np.zeros_like(t)
    rx, rz = np.vstack([zero, nodes[:, 0]]), np.vstack([zero, nodes[:, 1]])
    ux, uz = np.vstack([speed, speed + nodes[:, 2]]), np.vstack([zero, nodes[:, 3]])
    kinetic = (0.5 * (aircraft.mass + 0.5 * c.mass_per_length * l0[0]) * speed ** 2
               + np.sum(0.5 * mass[:, None] * (ux[1:] ** 2 + uz[1:] ** 2), axis=0))
    potential = np.sum(mass[:, None] * env.gravity * rz[1:], axis=0)
    dx, dz = np.diff(rx, axis=0), np.diff(rz, axis=0)
    length = np.hypot(dx, dz)
    tx, tz = dx / length, dz / length
    strain = np.sum(0.5 * c.axial_stiffness * (length - l0[:, None]) ** 2 / l0[:, None],
                    axis=0)
    rate = tx * np.diff(ux, axis=0) + tz * np.diff(uz, axis=0)
    mx, mz = 0.5 * (ux[:-1] + ux[1:]), 0.5 * (uz[:-1] + uz[1:])
    along = mx * tx + mz * tz
    nx, nz = mx - along * tx, mz - along * tz
    q = 0.5 * env.air_density * c.diameter * length
    cn, ct = c.normal_drag_coefficient, c.tangential_drag_coefficient
    fx = -q * (cn * np.hypot(nx, nz) * nx + ct * np.abs(along) * along * tx)
    fz = -q * (cn * np.hypot(nx, nz) * nz + ct * np.abs(along) * along * tz)
    payload = 0.5 * env.air_density * case.payload.drag_area * case.payload.drag_coefficient
    dissipated = (-np.sum(fx * mx + fz * mz, axis=0) + payload * np.hypot(ux[-1], uz[-1]) ** 3
                  + np.sum(c.damping * rate ** 2, axis=0))
    return kinetic + potential + strain, dissipated


def test_the_whole_tows_energy_balance_closes_over_the_case_studys_speed_change():
    """The case study's +0.5 m/s^2 over 10-30 s (45 -> 55 m/s) flown by the speed hold on
    the cable (`multi`), to 40 s: int (T - D) V dt = Delta E + int dissipation within 1e-4
    of the thrust's work (measured 4e-6, the trapezoids' error on 0.1 s samples), and every
    term is large enough for that to mean something: of 11.40 MJ thrust work, the energy
    grows by 2.07 MJ and the cable and payload dissipate 3.77 MJ."""
    case = case_with(aircraft={}, maneuver={"duration": 40.0,
                                            "aircraft_acceleration": [[10.0, 30.0, 0.5]]})
    assert case.multilink.drag_evaluation == "midpoint"
    assert case.multilink.drag_magnitude == "normal"
    assert case.multilink.tangential_area != "perimeter"
    tow = AircraftTow(case, "multi")
    times, states, y = [], [], tow.initial_state()
    for start, end in ((0.0, 10.0), (10.0, 30.0), (30.0, 40.0)):  # the input's kinks
        run = solve_ivp(tow.rhs, (start, end), y, method="LSODA", rtol=1e-7, atol=1e-7,
                        dense_output=True)
        assert run.success, run.message
        t = np.linspace(start, end, round((end - start) / 0.1) + 1)
        times.append(t)
        states.append(run.sol(t))
        y = run.y[:, -1]
    t, states = np.concatenate(times), np.concatenate(states, axis=1)
    energy, dissipated = _cable_energy(case, t, states)
    out = tow.outputs(t, states)
    speed = states[4 * case.cable.elements]
    thrust_power = out["thrust"] * speed
    net = cumulative_trapezoid(thrust_power - out["aircraft_drag"] * speed - dissipated, t,
                               initial=0.0)
    thrust_work = np.trapezoid(thrust_power, t)
    assert np.max(np.abs((energy - energy[0]) - net)) < 1e-4 * thrust_work
    assert speed[-1] - speed[0] > 9.5  # 54.84 m/s: the speed hold lags
    assert thrust_work == pytest.approx(11.40e6, rel=0.03)
    assert energy[-1] - energy[0] == pytest.approx(2.07e6, rel=0.03)
    assert np.trapezoid(dissipated, t) == pytest.approx(3.77e6, rel=0.03)


def test_the_plants_compiled_cable_is_its_complex_safe_one():
    """The plant integrates the cable with the compiled kernel and its compiled pull; off
    rest (nodes moved by 0.5 m and 0.5 m/s, the reel paying out) they equal the
    complex-safe numpy forms the linearisation differentiates, to 1e-12 relative."""
    from towcable.control.linearize import model_pieces

    case = case_with(aircraft={})
    pieces = model_pieces(case, "multi", case.tow.speed)
    n = case.cable.elements
    x = pieces.x0.copy()
    x[:4 * n] += np.random.default_rng(1).normal(0.0, 0.5, 4 * n)
    x[4 * n + 2] = 2.0
    u = np.array([0.3, 0.1])
    slow, fast = pieces.field(x, u), pieces.fast_field(x, u)
    assert np.max(np.abs(fast - slow)) < 1e-12 * np.max(np.abs(slow))
    pull, fast_pull = pieces.pull(x, u), pieces.fast_pull(x, u)
    assert np.max(np.abs(fast_pull - pull)) < 1e-12 * np.max(np.abs(pull))
