"""Each kernel's gust forcing against a direct sample of the field at its own point.

The right-hand side the integrator calls, with the case's field, is compared with the
same right-hand side given the gusts sampled here, at positions worked out here from the
state and the aircraft's track in the air mass (docs/turbulence.md, "Which point of each
model samples the field"): the plane and 3-D cable at every node, the single link and
the spherical pendulum at the payload.  A kernel that sampled the field at the aircraft,
or along the distance flown instead of at its place in the air mass, fails.
"""

from __future__ import annotations

import math

import numpy as np

from towcable.kernels import multi_link as ml
from towcable.kernels import multi_link_3d as ml3
from towcable.kernels import multi_link_solver as solver
from towcable.kernels import single_link_solver as single_solver
from towcable.kernels import spherical_pendulum as sp
from towcable.systems.multi import MultiLinkSystem
from towcable.systems.multi_3d import SpatialMultiLinkSystem
from towcable.systems.pendulum_3d import SphericalPendulumSystem
from towcable.systems.single import SingleLinkSystem

from .conftest import case_with

TURBULENCE = {"model": "von_karman", "intensity": "severe", "seed": 4}


def _plane_case():
    return case_with(tow={"altitude": 3000.0}, cable={"elements": 8},
                     environment={"turbulence": TURBULENCE})


def _circle_case():
    # a short cable on a tight circle: a small box to generate
    return case_with(tow={"path": "circle", "turn_radius": 300.0, "altitude": 3000.0},
                     cable={"elements": 8, "length": 500.0}, maneuver={"duration": 30.0},
                     environment={"turbulence": TURBULENCE})


def _constant_field(gust: np.ndarray) -> tuple:
    """A field equal to ``gust`` (east, north, up) everywhere: a kernel that samples the
    real field only at the point where ``gust`` was taken sees the same forcing."""
    meta = np.array([0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 3000.0])
    return (meta, np.ones((1, 1, 4, 3), dtype=np.float32), np.asarray(gust)[None, :],
            np.zeros((1, 3)))


def test_the_plane_cable_samples_the_field_at_every_node():
    system = MultiLinkSystem.from_case(_plane_case())
    field = system.gust_field
    t = 7.3
    y = system.initial_state() + 0.5 * np.random.default_rng(1).standard_normal(
        4 * system.elements)
    coef, lefts = system.chunk_inputs(t, t)
    lengths = system._lengths.copy()
    kernel = solver.evaluate(t, y, coef, lefts, lengths, system._sum_below, system._args)
    distance = float(system.profile.distance(t))
    east = np.concatenate([[distance], distance + y[0::4]])
    up = np.concatenate([[0.0], y[1::4]])
    g = field.sample(east, 0.0, field.altitude + up)
    gusts = np.stack([g[:, 0], -g[:, 1], g[:, 2]], axis=-1)  # forward, right, up
    p = system.profile
    direct = ml.rhs_in_gusts(y, system.unstrained(t), float(p.reel_rate(t)),
                             float(p.speed(t)), float(p.aircraft_acceleration(t)), gusts,
                             *system._args[:solver.CONSTANTS])
    np.testing.assert_allclose(kernel, direct, rtol=1e-12, atol=1e-12)
    still = ml.rhs(y, system.unstrained(t), float(p.reel_rate(t)), float(p.speed(t)),
                   float(p.aircraft_acceleration(t)), *system._args[:solver.CONSTANTS])
    assert np.max(np.abs(kernel - still)) > 1e-3  # the gusts do act


def test_the_3d_cable_samples_the_field_at_every_node_in_the_air_mass():
    """On a circle: each node at its own place in the air mass (the aircraft's track,
    plus the node's offset turned by the heading), the gust turned into the heading
    frame.  At a knot of the track's cubic the kernel's track is exact."""
    system = SpatialMultiLinkSystem.from_case(_circle_case())
    profile = system.spatial_profile
    field = system.gust_field
    t = float(profile.breakpoints()[5])
    y = system.initial_state() + 0.5 * np.random.default_rng(2).standard_normal(
        6 * system.elements)
    coef, lefts = system.chunk_inputs(t, t + 1e-6)
    lengths = system._lengths.copy()
    kernel = solver.evaluate(t, y, coef, lefts, lengths, system._sum_below, system._args)
    (east0,), (north0,) = profile.air_track(np.array([t]))
    psi = float(profile.heading(t))
    c, s = math.cos(psi), math.sin(psi)
    forward = np.concatenate([[0.0], y[0::6]])
    left = np.concatenate([[0.0], y[1::6]])
    up = np.concatenate([[0.0], y[2::6]])
    g = field.sample(east0 + c * forward - s * left, north0 + s * forward + c * left,
                     field.altitude + up)
    gusts = np.stack([c * g[:, 0] + s * g[:, 1], s * g[:, 0] - c * g[:, 1], g[:, 2]],
                     axis=-1)
    inputs = solver.spatial_inputs(t, coef, lefts)
    lengths[0] = inputs[2] - system._sum_below
    direct = ml3.rhs_3d_in_gusts(y, lengths, inputs[3], inputs[0], inputs[1], inputs[4],
                                 inputs[5], inputs[6], inputs[7], inputs[8], gusts,
                                 *system._args[:solver.CONSTANTS])
    np.testing.assert_allclose(kernel, direct, rtol=1e-9, atol=1e-9)


def test_the_single_link_samples_the_field_at_the_payload():
    system = SingleLinkSystem(_plane_case())
    polys, consts = system.compiled_inputs()
    t = 11.0
    q = np.array([512.0, 45.0, 0.6, 0.01, 3000.0, 0.0])
    kernel, _ = single_solver.evaluate(t, q, system.profile.duration, polys, consts)
    field = system.gust_field
    east, height = q[0] - q[4] * math.sin(q[2]), field.altitude - q[4] * math.cos(q[2])
    gust = field.sample(east, 0.0, height)[0]
    direct, _ = single_solver.evaluate(t, q, system.profile.duration,
                                       (*polys[:-1], _constant_field(gust)), consts)
    np.testing.assert_allclose(kernel, direct, rtol=1e-13, atol=1e-13)
    aircraft = field.sample(q[0], 0.0, field.altitude)[0]
    wrong, _ = single_solver.evaluate(t, q, system.profile.duration,
                                      (*polys[:-1], _constant_field(aircraft)), consts)
    assert abs(wrong[3] - kernel[3]) > 1e-6


def test_the_spherical_pendulum_samples_the_field_at_the_tip_in_the_air_mass():
    system = SphericalPendulumSystem(_circle_case())
    profile = system.profile
    t = float(profile.breakpoints()[3])
    q = np.array([0.4, 0.01, -0.3, 0.02])
    coef, lefts = profile.pieces(t, t + 1e-6)
    constants = system.kernel_constants()
    kernel = sp.pendulum_rhs(t, q, coef, lefts, *constants)
    length = float(system.link_at(t)[3])
    ux, uy, uz = sp.direction(q[0], q[2])
    (east0,), (north0,) = profile.air_track(np.array([t]))
    psi = float(profile.heading(t))
    c, s = math.cos(psi), math.sin(psi)
    field = system.gust_field
    gust = field.sample(east0 + length * (c * ux - s * uy),
                        north0 + length * (s * ux + c * uy), field.altitude + length * uz)[0]
    direct = sp.pendulum_rhs(t, q, coef, lefts, *constants[:-1], _constant_field(gust))
    np.testing.assert_allclose(kernel, direct, rtol=1e-9, atol=1e-12)
