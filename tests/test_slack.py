"""Slack and snap: a cable that goes slack carries no compression, flies on and snaps
taut again (``multilink.slack = "continue"``, the default)."""

from __future__ import annotations

import numpy as np
import pytest

import towcable as tc
from towcable.kernels import multi_link as ml
from towcable.systems.multi import MultiLinkSystem
from towcable.systems.multi_3d import SpatialMultiLinkSystem

from .conftest import case_with

PAYOUT = [[10.0, 11.0, 30.0], [11.0, 12.0, -30.0]]


def _energy(system: MultiLinkSystem, y: np.ndarray) -> float:
    """Kinetic + potential + elastic energy of the cable in the aircraft's (inertial,
    constant-speed) frame [J]; slack elements store none."""
    lengths = system.unstrained(0.0)
    c = system.constants
    masses = ml.node_masses(lengths, c.mass_per_length, c.payload_mass)
    v2 = y[2::4] ** 2 + y[3::4] ** 2
    kinetic = 0.5 * float(np.sum(masses * v2))
    potential = float(np.sum(masses * c.gravity * y[1::4]))
    x = np.concatenate([[0.0], y[0::4]])
    z = np.concatenate([[0.0], y[1::4]])
    stretch = np.hypot(np.diff(x), np.diff(z)) - lengths
    elastic = 0.5 * float(np.sum(c.axial_stiffness / lengths * np.maximum(stretch, 0) ** 2))
    return kinetic + potential + elastic


def test_energy_is_conserved_through_slack_and_taut_spells():
    """In vacuum with no damping a hanging cable let go 2 % short of its stretched
    shape (every element slack) falls, snaps taut and bounces; kinetic + potential +
    elastic energy stays within 1e-6 of the largest kinetic energy at rtol 1e-10."""
    case = case_with(environment={"air_density": 0.0}, cable={"damping": 0.0, "elements": 10},
                     payload={"drag_coefficient": 0.0},
                     maneuver={"duration": 20.0, "aircraft_acceleration": []})
    system = MultiLinkSystem.from_case(case)
    y0 = system.initial_state()
    y0[0::4] *= 0.98  # every element 2 % shorter than stretched: slack
    y0[1::4] *= 0.98
    samples = np.linspace(0.0, 20.0, 401)[1:]
    piece = system.integrate_compiled(0.0, 20.0, y0, samples, 1e-10, 1e-10, np.inf, -1.0)
    assert piece.success
    energies = np.array([_energy(system, piece.y[:, k]) for k in range(samples.size)])
    start = _energy(system, y0)
    strains = np.array([ml.element_tensions(np.ascontiguousarray(piece.y[:, k]),
                                            system.unstrained(0.0), 0.0,
                                            system.constants.axial_stiffness, 0.0)[1].min()
                        for k in range(samples.size)])
    assert np.any(strains < 0) and np.any(strains > 0)  # slack and taut spells both
    masses = ml.node_masses(system.unstrained(0.0), system.constants.mass_per_length,
                            system.constants.payload_mass)
    kinetic = [0.5 * float(np.sum(masses * (piece.y[2::4, k] ** 2 + piece.y[3::4, k] ** 2)))
               for k in range(samples.size)]
    assert np.max(np.abs(energies - start)) < 1e-6 * max(kinetic)


def _abrupt(**sections):
    return case_with(payload={"mass": 50.0}, cable={"elements": 20},
                     maneuver={"duration": 60.0, "aircraft_acceleration": [],
                               "reel_acceleration": PAYOUT}, **sections)


def test_an_abrupt_payout_flies_through_slack_and_reports_its_snap():
    """The payout ``reel_acceleration = [[10, 11, 30], [11, 12, -30]]`` with a 50 kg
    payload goes slack at t = 10.422 s for 1.536 s in all and snaps to 2559 N at
    11.957 s (located by the integrator at its steps; measured); the run succeeds and
    costs less than 6 times the right-hand sides of a payout one tenth as abrupt that
    never goes slack (measured 4.8 times)."""
    case = _abrupt()
    result = tc.run(case, "multi")
    assert result.success
    summary = result.summary()
    assert summary["first_slack_s"] == pytest.approx(10.422, abs=0.003)
    assert summary["slack_time_s"] == pytest.approx(1.536, abs=0.01)
    assert summary["peak_snap_tension_N"] == pytest.approx(2559.0, rel=0.01)
    assert summary["peak_snap_time_s"] == pytest.approx(11.957, abs=0.01)
    assert np.max(result.outputs["slack_elements"]) >= 1
    gentle = tc.run(case.updated({"maneuver": {"reel_acceleration": [
        [10.0, 11.0, 3.0], [11.0, 12.0, -3.0]]}}), "multi")
    assert gentle.summary()["slack_time_s"] == 0.0
    assert gentle.summary()["first_slack_s"] is None
    assert result.nfev < 6 * gentle.nfev


def test_slack_does_not_depend_on_the_output_interval():
    """The same run sampled every 0.5 s and every 0.01 s: the first slack instant within
    1 ms, the slack time within 1 ms and the snap peak within 1 %; a sample-based
    account (every 0.5 s) misses the peak by a third (1595 N)."""
    coarse = tc.run(_abrupt(), "multi", tc.SimulationOptions(output_interval=0.5))
    fine = tc.run(_abrupt(), "multi", tc.SimulationOptions(output_interval=0.01))
    a, b = coarse.summary(), fine.summary()
    assert abs(a["first_slack_s"] - b["first_slack_s"]) < 1e-3
    assert abs(a["slack_time_s"] - b["slack_time_s"]) < 1e-3
    assert a["peak_snap_tension_N"] == pytest.approx(b["peak_snap_tension_N"], rel=0.01)
    sampled = float(np.max(coarse.outputs["max_tension"][coarse.t > 10.4]))
    assert sampled < 0.7 * a["peak_snap_tension_N"]


def test_slack_fail_stops_at_the_first_slack_instant_whatever_the_sampling():
    """``multilink.slack = "fail"`` ends the run at the first slack instant (10.422 s),
    its last sample there, sampled every 0.5 s or every 0.01 s; a slack spell far
    shorter than a sample is caught too."""
    case = _abrupt(multilink={"slack": "fail"})
    for interval in (0.5, 0.01):
        result = tc.run(case, "multi", tc.SimulationOptions(output_interval=interval))
        assert result.status == tc.Status.SLACK
        assert result.t[-1] == pytest.approx(10.422, abs=0.003)
        assert "went slack at t = 10.42" in result.message




def _trapezoid(values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The running trapezoid integral of ``values`` over ``t``."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (values[1:] + values[:-1]) * np.diff(t))])


def _across_snaps(values: np.ndarray, stretch: np.ndarray, edge: np.ndarray,
                  t: np.ndarray) -> np.ndarray:
    """The running integral over ``t`` of per-element ``values`` (rows) that jump where
    an element goes taut or slack (its ``stretch`` crosses zero): the trapezoid, but an
    interval with a crossing counts only its taut part (located linearly), from the taut
    end's value to ``edge``, the value's limit at the crossing (the dashpot's alone: the
    tension jumps there by ``c ds/dt``).  Without the split the trapezoid's error is half
    the jump times the sample spacing, whatever the spacing's size relative to the
    run."""
    dt = np.diff(t)
    a, b = stretch[:, :-1], stretch[:, 1:]
    plain = 0.5 * (values[:, :-1] + values[:, 1:]) * dt
    cross = (a > 0) != (b > 0)
    taut_first = a > 0
    fraction = np.where(cross, np.abs(np.where(taut_first, a, b))
                        / np.where(cross, np.abs(a - b), 1.0), 0.0)
    taut_value = np.where(taut_first, values[:, :-1], values[:, 1:])
    taut_edge = np.where(taut_first, edge[:, :-1], edge[:, 1:])
    split = 0.5 * (taut_value + taut_edge) * fraction * dt
    parts = np.where(cross, split, plain).sum(axis=0)
    return np.concatenate([[0.0], np.cumsum(parts)])


def _elements(system, states: np.ndarray, dims: int):
    """Per element and sample: stretch [m], its rate [m/s], tension and its elastic part
    [N] (vacuum, fixed elements)."""
    c = system.constants
    lengths = system.unstrained(0.0)[:, None]
    b = 2 * dims
    zero = np.zeros((1, states.shape[1]))
    pos = [np.vstack([zero, states[i::b]]) for i in range(dims)]
    vel = [np.vstack([zero, states[dims + i::b]]) for i in range(dims)]
    d = [np.diff(p, axis=0) for p in pos]
    dv = [np.diff(v, axis=0) for v in vel]
    length = np.sqrt(sum(x * x for x in d))
    rate = sum(x * v for x, v in zip(d, dv, strict=True)) / length
    stretch = length - lengths
    elastic = np.where(stretch > 0, c.axial_stiffness * stretch / lengths, 0.0)
    tension = np.where(stretch > 0, np.maximum(elastic + c.damping * rate, 0.0), 0.0)
    return stretch, rate, tension, elastic, pos, vel


def _balance(system, states: np.ndarray, t: np.ndarray, dims: int):
    """The energy (kinetic + potential + elastic) [J], the dashpots' dissipation so far
    [J] and the kinetic energy, per sample (columns of ``states``), of a cable with fixed
    elements in vacuum, in the aircraft's inertial frame (constant speed, no turn).  An
    element's dashpot takes ``(T - EA s / L0) ds/dt``: its tension's work on the stretch
    less the elastic energy's rate (``c (ds/dt)^2`` when taut, the elastic force's own
    work when the dashpot would push)."""
    c = system.constants
    lengths = system.unstrained(0.0)[:, None]
    masses = ml.node_masses(lengths[:, 0], c.mass_per_length, c.payload_mass)[:, None]
    stretch, rate, tension, elastic_force, pos, vel = _elements(system, states, dims)
    kinetic = 0.5 * np.sum(masses * sum(v[1:] ** 2 for v in vel), axis=0)
    potential = np.sum(masses * c.gravity * pos[dims - 1][1:], axis=0)
    elastic = 0.5 * np.sum(c.axial_stiffness / lengths * np.maximum(stretch, 0) ** 2, axis=0)
    power = (tension - elastic_force) * rate
    edge = c.damping * np.maximum(rate, 0.0) * rate
    return kinetic + potential + elastic, _across_snaps(power, stretch, edge, t), kinetic


def _vacuum(**sections):
    return case_with(environment={"air_density": 0.0}, cable={"elements": 10},
                     payload={"drag_coefficient": 0.0},
                     maneuver={"duration": 4.0, "aircraft_acceleration": []}, **sections)


def test_the_damped_energy_balance_closes_through_slack_and_snaps_in_the_plane():
    """A hanging cable let go 2 % short (every element slack) falls and snaps taut,
    with its dashpots (the default damping): the energy lost equals the dashpots'
    dissipation integrated, within 1e-6 of the largest kinetic energy (rtol 1e-10,
    samples every 25 microseconds, each snap's instant located between them; the
    quadrature's error falls as the spacing to the 1.6: 9e-6 at 0.2 ms, 9e-7 at 50)."""
    system = MultiLinkSystem.from_case(_vacuum())
    y0 = system.initial_state()
    y0[0::4] *= 0.98
    y0[1::4] *= 0.98
    t = np.linspace(0.0, 4.0, 160001)
    piece = system.integrate_compiled(0.0, 4.0, y0, t[1:], 1e-10, 1e-10, np.inf, -1.0)
    assert piece.success
    states = np.column_stack([y0, piece.y])
    energy, dissipated, kinetic = _balance(system, states, t, 2)
    assert dissipated[-1] > 1e-3 * np.max(kinetic)  # the dashpots do work
    assert np.max(np.abs(energy - energy[0] + dissipated)) < 1e-6 * np.max(kinetic)


def test_the_damped_energy_balance_closes_in_3d():
    """The same in 3-D, the cable also thrown sideways (every node 0.5 m/s to the
    left): within 1e-6 of the largest kinetic energy."""
    system = SpatialMultiLinkSystem.from_case(_vacuum())
    y0 = system.initial_state()
    y0[0::6] *= 0.98
    y0[2::6] *= 0.98
    y0[4::6] = 0.5
    t = np.linspace(0.0, 4.0, 160001)
    piece = system.integrate_compiled(0.0, 4.0, y0, t[1:], 1e-10, 1e-10, np.inf, -1.0)
    assert piece.success
    states = np.column_stack([y0, piece.y])
    energy, dissipated, kinetic = _balance(system, states, t, 3)
    assert dissipated[-1] > 1e-3 * np.max(kinetic)
    assert np.max(np.abs(energy - energy[0] + dissipated)) < 1e-6 * np.max(kinetic)


def test_the_impulse_at_a_snap_is_the_payloads_change_of_momentum():
    """In vacuum, across the first snap (0.3 s from just before the payload's element
    goes taut, sampled every 10 microseconds): the last element's tension impulse on
    the payload plus gravity's equals the payload's change of momentum, each component
    within 1e-6 of the impulse."""
    system = MultiLinkSystem.from_case(_vacuum())
    c = system.constants
    y0 = system.initial_state()
    y0[0::4] *= 0.98
    y0[1::4] *= 0.98
    coarse = np.linspace(0.0, 4.0, 4001)
    first = system.integrate_compiled(0.0, 4.0, y0, coarse[1:], 1e-10, 1e-10, np.inf, -1.0)
    lengths = system.unstrained(0.0)
    pull = [ml.element_tensions(np.ascontiguousarray(first.y[:, k]), lengths, 0.0,
                                c.axial_stiffness, c.damping)[0][-1]
            for k in range(first.t.size)]
    begin = float(first.t[int(np.argmax(np.array(pull) > 0.0)) - 2])
    # the snap's window, sampled every 10 microseconds
    t = np.linspace(begin, begin + 0.3, 30001)
    k0 = int(np.searchsorted(first.t, begin))
    piece = system.integrate_compiled(begin, begin + 0.3, first.y[:, k0], t[1:], 1e-10,
                                      1e-10, 4e-5, -1.0)
    states = np.column_stack([first.y[:, k0], piece.y])
    stretch, rate, tension, _, pos, vel = _elements(system, states, 2)
    x, z = pos[0][-1], pos[1][-1]
    d = np.hypot(x - pos[0][-2], z - pos[1][-2])
    m = c.payload_mass + 0.5 * c.mass_per_length * lengths[-1]
    edge = c.damping * np.maximum(rate[-1:], 0.0)
    pulls = [-tension[-1:] * (x - pos[0][-2]) / d, -tension[-1:] * (z - pos[1][-2]) / d]
    edges = [edge * (x - pos[0][-2]) / d, edge * (z - pos[1][-2]) / d]
    impulse = np.array([_across_snaps(p, stretch[-1:], -e, t)[-1]
                        for p, e in zip(pulls, edges, strict=True)])
    impulse[1] -= m * c.gravity * (t[-1] - t[0])
    momentum = m * np.array([vel[0][-1, -1] - vel[0][-1, 0], vel[1][-1, -1] - vel[1][-1, 0]])
    assert np.linalg.norm(impulse) > 1.0
    np.testing.assert_allclose(momentum, impulse, atol=1e-6 * np.linalg.norm(impulse))


def test_a_closed_loop_locates_slack_as_an_open_loop_run_does():
    """The abrupt payout replayed as a controller (its own reel command each 0.5 s) on the
    cable: the closed loop's summary has the slack located in time (the open-loop run's
    first instant, 10.422 s, within 3 ms), and with ``"fail"`` it stops there."""
    from towcable.case.sections import Limits
    from towcable.control.closed_loop import simulate_closed_loop

    case = _abrupt()
    limits = Limits(reel_acceleration=40.0, reel_rate=40.0)

    def replay(m):
        return 0.0, 30.0 if 10.0 <= m.t < 11.0 else (-30.0 if 11.0 <= m.t < 12.0 else 0.0)

    run = simulate_closed_loop(tc.make_system(case, "multi"), replay, 60.0, 0.5, limits)
    assert run.success, run.message
    assert run.slack is not None
    assert run.summary()["first_slack_s"] == pytest.approx(10.422, abs=0.003)
    stopped = simulate_closed_loop(
        tc.make_system(case.updated({"multilink": {"slack": "fail"}}), "multi"), replay,
        60.0, 0.5, limits)
    assert stopped.status == tc.Status.SLACK and "went slack at t = 10.42" in stopped.message
