"""Slack and snap: a cable that goes slack carries no compression, flies on and snaps
taut again (``multilink.slack = "continue"``, the default)."""

from __future__ import annotations

import numpy as np
import pytest

import towcable as tc
from towcable.kernels import multi_link as ml
from towcable.systems.multi import MultiLinkSystem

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


def test_an_abrupt_payout_flies_through_slack_and_reports_its_snap():
    """The payout ``reel_acceleration = [[10, 11, 30], [11, 12, -30]]`` with a 50 kg
    payload goes slack at t = 10.25 s for 1.74 s in all (measured), then snaps to
    1595 N; the run succeeds and costs less than 6 times the right-hand sides of a
    payout one tenth as abrupt that never goes slack (measured 4.8 times)."""
    case = case_with(payload={"mass": 50.0}, cable={"elements": 20},
                     maneuver={"duration": 60.0, "aircraft_acceleration": [],
                               "reel_acceleration": PAYOUT})
    result = tc.run(case, "multi")
    assert result.success
    summary = result.summary()
    assert summary["first_slack_s"] == pytest.approx(10.25, abs=0.05)
    assert summary["slack_time_s"] == pytest.approx(1.74, abs=0.1)
    assert summary["peak_snap_tension_N"] == pytest.approx(1595.0, rel=0.02)
    assert np.max(result.outputs["slack_elements"]) >= 1
    gentle = tc.run(case.updated({"maneuver": {"reel_acceleration": [
        [10.0, 11.0, 3.0], [11.0, 12.0, -3.0]]}}), "multi")
    assert gentle.summary()["slack_time_s"] == 0.0
    assert result.nfev < 6 * gentle.nfev
    failing = tc.run(case.updated({"multilink": {"slack": "fail"}}), "multi")
    assert not failing.success
    assert "went slack" in failing.message
