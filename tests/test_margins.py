"""The generalised stability margin b(P, K) against its closed form for one input and
output, and Vinnicombe's certificate (b > nu-gap: stable) on plants written here; the
bilinear view of sampled systems against the z-domain evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from towcable.control.gap import StateSpacePlant, nu_gap
from towcable.control.margins import (
    SampledPlant,
    closed_loop_matrix,
    sampled_axis,
    stability_margin,
)


def siso(a: float, b: float = 1.0, c: float = 1.0, d: float = 0.0) -> StateSpacePlant:
    return StateSpacePlant(np.array([[a]]), np.array([[b]]), np.array([[c]]),
                           np.array([[d]]))


def gain(k: float) -> StateSpacePlant:
    return StateSpacePlant(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                           np.array([[k]]))


OMEGA = np.geomspace(1e-4, 1e5, 4000)


def test_the_margin_of_an_integrator_under_a_gain_is_its_closed_form():
    # P = 1/s, K = -k: b = inf sqrt(w^2 + k^2) / sqrt((w^2 + 1)(1 + k^2))
    for k in (0.5, 1.0, 2.0):
        expected = min(1.0, k) / math.sqrt(1.0 + k * k)
        assert stability_margin(siso(0.0), gain(-k), OMEGA) == pytest.approx(expected,
                                                                           rel=1e-4)
    # positive feedback on an integrator is unstable: no margin
    assert stability_margin(siso(0.0), gain(0.5), OMEGA) == 0.0


def test_a_diagonal_loops_margin_is_the_smaller_one():
    plant = StateSpacePlant(np.diag([0.0, -1.0]), np.eye(2), np.eye(2), np.zeros((2, 2)))
    control = StateSpacePlant(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((2, 0)),
                              np.diag([-2.0, -0.5]))
    both = stability_margin(plant, control, OMEGA)
    alone = [stability_margin(siso(0.0), gain(-2.0), OMEGA),
             stability_margin(siso(-1.0), gain(-0.5), OMEGA)]
    assert both == pytest.approx(min(alone), rel=1e-4)


def test_a_certified_controller_stabilises_the_other_plant():
    """Vinnicombe: b(P1, K) > delta_nu(P1, P2) means K stabilises P2; here P2 is an
    unstable plant near a stable P1, stabilised by a gain certified on P1."""
    p1, p2, k = siso(-0.2, 1.0, 2.0), siso(0.05, 1.0, 2.0), gain(-1.0)
    b = stability_margin(p1, k, OMEGA)
    gap = nu_gap(p1, p2)
    assert gap.winding_condition and b > gap.value
    assert np.all(np.linalg.eigvals(closed_loop_matrix(p2, k)).real < 0)
    # and a gap larger than the margin: K = -0.02 does not certify, nor stabilise, P2
    weak = gain(-0.02)
    assert stability_margin(p1, weak, OMEGA) < nu_gap(p1, p2).value
    assert np.any(np.linalg.eigvals(closed_loop_matrix(p2, weak)).real > 0)


def test_a_sampled_plant_on_the_mapped_axis_is_its_z_transform():
    dt = 0.1
    a, b, c, d = np.array([[0.9, 0.1], [0.0, 1.0]]), np.array([[0.0], [1.0]]), \
        np.array([[1.0, 0.0]]), np.array([[0.0]])
    plant = SampledPlant(a, b, c, d, dt)
    omega = sampled_axis(dt, 200)
    theta = 2.0 * np.arctan(omega * dt / 2.0)
    z = np.exp(1j * theta)
    direct = np.array([(c @ np.linalg.solve(zz * np.eye(2) - a, b) + d)[0, 0] for zz in z])
    np.testing.assert_allclose(plant.at(1j * omega)[:, 0, 0], direct, rtol=1e-10)
    assert plant.pole_counts() == (0, 1)  # z = 1: on the circle
    assert 0.0 in plant.poles()
    # a discrete loop: the margin of a stabilising gain is positive, of a bad one 0
    k = SampledPlant(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                     np.array([[-0.5]]), dt)
    assert stability_margin(plant, k, omega, discrete=True) > 0.0
    k_bad = SampledPlant(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                         np.array([[-50.0]]), dt)
    assert stability_margin(plant, k_bad, omega, discrete=True) == 0.0
