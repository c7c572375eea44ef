"""Multi-link lumped-mass cable: statics, closed-form limits, convergence, reel."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from towcable.case.constants import CableConstants
from towcable.kernels import multi_link as ml
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.statics.equilibria import multi_link_equilibrium
from towcable.systems.multi import MultiLinkSystem
from towcable.systems.single import SingleLinkSystem

from .conftest import case_with

STEADY = {"kind": "segments", "segments": []}


@pytest.mark.parametrize("evaluation", ["midpoint", "nodes"])
@pytest.mark.parametrize("tangential", ["diameter", "perimeter"])
@pytest.mark.parametrize("magnitude", ["normal", "full"])
def test_statics_satisfy_dynamic_equations(evaluation, tangential, magnitude):
    """The marched shape zeroes the dynamic right-hand side to round-off."""
    case = case_with(multilink={"drag_evaluation": evaluation, "tangential_area": tangential,
                                "drag_magnitude": magnitude})
    system = MultiLinkSystem.from_case(case)
    y = system.initial_state()
    accel = system.rhs(0.0, y)
    # Forces are O(1e3) N on O(1) kg nodes; round-off leaves ~1e-10 m/s^2.
    assert np.max(np.abs(accel)) < 1e-8


def test_constant_speed_stays_put():
    case = case_with(maneuver={"duration": 600.0, "aircraft_acceleration": STEADY})
    result = simulate(MultiLinkSystem.from_case(case))
    assert result.success
    moved = np.hypot(result.tip_behind - result.tip_behind[0],
                     result.tip_below - result.tip_below[0])
    assert moved.max() < 1e-6


@pytest.mark.parametrize("n", [1, 9, 100])
def test_hanging_cable_stretch(n):
    """No air: vertical, stretched length L + (m_p g L + w L^2 / 2) / EA (exact for lumping)."""
    case = case_with(environment={"air_density": 0.0}, cable={"elements": n})
    eq = multi_link_equilibrium(case)
    cable, g = case.cable, case.environment.gravity
    weight = cable.mass_per_length * g
    expected = cable.length + (case.payload.mass * g * cable.length
                               + weight * cable.length**2 / 2) / cable.axial_stiffness
    assert abs(eq.tip_behind) < 1e-9
    assert eq.tip_below == pytest.approx(expected, rel=1e-6)
    assert np.all(np.abs(eq.shape.node_x) < 1e-9)


def test_critical_angle_of_long_light_cable():
    """Far from a light payload the cable lies at w cos(phi) = 0.5 rho d Cn U^2 sin^2(phi)."""
    case = case_with(cable={"length": 5000.0, "elements": 200},
                     payload={"mass": 1.0, "drag_area": 0.01})
    eq = multi_link_equilibrium(case)
    cable, rho, u = case.cable, case.environment.air_density, case.tow.speed
    w = cable.mass_per_length * case.environment.gravity
    q = 0.5 * rho * cable.diameter * cable.normal_drag_coefficient * u**2
    phi_c = math.degrees(math.acos((-w + math.sqrt(w * w + 4 * q * q)) / (2 * q)))
    dx, dz = np.diff(eq.shape.node_x), np.diff(eq.shape.node_z)
    phi = np.degrees(np.arctan2(-dz, -dx))  # element angle from the flow direction
    assert phi[:100] == pytest.approx(phi_c, abs=0.5)
    assert abs(phi[50] - phi_c) < 0.05  # in fact much closer than the 0.5 deg required


def test_equilibrium_converges_second_order():
    """Tip at equilibrium for n = 9, 18, 36, 72: successive differences shrink ~4x (order 2)."""
    tips = np.array([[e.tip_behind, e.tip_below] for e in (
        multi_link_equilibrium(case_with(cable={"elements": n})) for n in (9, 18, 36, 72))])
    diffs = np.linalg.norm(np.diff(tips, axis=0), axis=1)
    order = np.log2(diffs[:-1] / diffs[1:])
    assert np.all((order > 1.8) & (order < 2.2)), order  # observed: 1.97, 1.99


@pytest.mark.slow
def test_maneuver_converges_second_order():
    """Tip through the maneuver for n = 9, 18, 36 (72 with TOWCABLE_FULL): order ~2."""
    import os

    ns = (9, 18, 36, 72) if os.environ.get("TOWCABLE_FULL") else (9, 18, 36)
    duration = 300.0 if os.environ.get("TOWCABLE_FULL") else 80.0
    runs = []
    for n in ns:
        case = case_with(cable={"elements": n}, maneuver={"duration": duration})
        r = simulate(MultiLinkSystem.from_case(case),
                     options=SimulationOptions(rtol=1e-9, atol=1e-9, output_interval=1.0))
        assert r.success
        runs.append(np.concatenate([r.tip_behind, r.tip_below]))
    diffs = [np.max(np.abs(a - b)) for a, b in itertools.pairwise(runs)]
    order = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    assert np.all((order > 1.6) & (order < 2.4)), order  # observed: 1.95, 1.99


def _stiff_bare_case(**maneuver):
    return case_with(cable={"elements": 1, "density": 0.0, "youngs_modulus": 1.2e14,
                            "normal_drag_coefficient": 0.0, "tangential_drag_coefficient": 0.0},
                     multilink={"split_ratio": 1e9}, **maneuver)


def test_stiff_massless_limit_follows_single_link():
    """No cable mass or drag, EA -> large, n = 1: a point mass on a rod, i.e. eqs. 1-6."""
    case = _stiff_bare_case()
    multi = simulate(MultiLinkSystem.from_case(case))
    single = simulate(SingleLinkSystem(case))
    assert multi.success and single.success
    error = max(np.max(np.abs(multi.tip_behind - single.tip_behind)),
                np.max(np.abs(multi.tip_below - single.tip_below)))
    assert error < 1e-3 * case.cable.length
    assert error < 0.05  # observed ~0.01 m: the stretch m g / k is 8 mm


def test_reel_in_stiff_limit_follows_single_link():
    reel = {"kind": "segments", "segments": [[20.0, 40.0, 0.5], [40.0, 60.0, -0.5],
                                             [100.0, 120.0, -0.5], [120.0, 140.0, 0.5]]}
    case = _stiff_bare_case(maneuver={"duration": 200.0, "reel_acceleration": reel})
    multi = simulate(MultiLinkSystem.from_case(case))
    single = simulate(SingleLinkSystem(case))
    assert multi.success and single.success
    assert np.ptp(single["cable_length"]) > 150.0
    error = max(np.max(np.abs(multi.tip_behind - single.tip_behind)),
                np.max(np.abs(multi.tip_below - single.tip_below)))
    assert error < 1e-3 * case.cable.length


def test_reel_remeshes_and_follows_the_deployed_length():
    """Pay out 90 m then reel in 250 m: the elements split and merge, the deployed length
    is the profile's, and the tip moves continuously."""
    reel = {"kind": "segments", "segments": [[10.0, 40.0, 0.1], [40.0, 70.0, -0.1],
                                             [80.0, 130.0, -0.1], [130.0, 180.0, 0.1]]}
    case = case_with(maneuver={"duration": 200.0, "reel_acceleration": reel,
                               "aircraft_acceleration": STEADY},
                     multilink={"split_ratio": 1.5})  # 90 m out splits a 167 m element
    system = MultiLinkSystem.from_case(case)
    result = simulate(system, options=SimulationOptions(output_interval=1.0))
    assert result.success, result.message
    elements = result["elements"]
    assert elements.max() > 9 and elements.min() < 9  # split on payout, merged on reel-in
    length = case.profile().length(result.t)
    np.testing.assert_allclose(result["cable_length"], length, rtol=1e-12)
    # The tip moves continuously through every re-mesh.
    assert np.max(np.abs(np.diff(result.tip_below))) < 5.0


@pytest.mark.parametrize("reel, elements", [
    ([[10.0, 25.0, 0.4], [25.0, 40.0, -0.4]], (9, 10)),   # 90 m out: one split
    ([[10.0, 30.0, -0.4], [30.0, 50.0, 0.4]], (8, 9)),    # 160 m in: one merge
])
def test_a_reeled_cable_hangs_with_the_weight_it_has_aloft(reel, elements):
    """In still air the re-meshed cable, once its axial swing has died out, hangs
    straight down and its top element carries the weight of everything below it,
    g (m_p + w l - w l_top / 2): the kernel's own tension and node positions of the
    actually re-meshed state (l_top from the top element's stretched length) against the
    deployed length l.  Measured 7e-15 relative after 1200 s."""
    case = case_with(environment={"air_density": 0.0},
                     maneuver={"duration": 1200.0, "aircraft_acceleration": STEADY,
                               "reel_acceleration": reel},
                     multilink={"split_ratio": 1.5})
    run = simulate(MultiLinkSystem.from_case(case),
                   options=SimulationOptions(store_nodes=True, output_interval=10.0))
    assert run.success, run.message
    assert (run["elements"].min(), run["elements"].max()) == elements
    assert run.nodes is not None
    w, g = case.cable.mass_per_length, case.environment.gravity
    ea = case.cable.youngs_modulus * math.pi * case.cable.diameter ** 2 / 4
    tension = run["top_tension"][-1]
    span = math.hypot(run.nodes.behind[-1, 1], run.nodes.below[-1, 1])
    top = span / (1.0 + tension / ea)  # unstrained length of the top element
    weight = g * (case.payload.mass + w * run["cable_length"][-1] - w * top / 2)
    assert tension == pytest.approx(weight, rel=1e-10)
    assert abs(run.tip_behind[-1]) < 1e-9  # straight down


def test_slack_is_reported_not_returned():
    """Paying out far faster than the cable can follow with ``multilink.slack = "fail"``:
    slack, reported as a failure (the default flies on, tests/test_slack.py)."""
    reel = {"kind": "segments", "segments": [[1.0, 3.0, 30.0], [3.0, 5.0, -30.0]]}
    case = case_with(maneuver={"duration": 10.0, "reel_acceleration": reel,
                               "aircraft_acceleration": STEADY},
                     multilink={"slack": "fail"})
    result = simulate(MultiLinkSystem.from_case(case))
    assert not result.success
    assert "slack" in result.message


def test_kernel_constants_follow_drag_options():
    base = CableConstants.from_params(case_with())
    wetted = CableConstants.from_params(case_with(multilink={"tangential_area": "perimeter"}))
    assert wetted.ct == pytest.approx(math.pi * base.ct)
    assert CableConstants.from_params(
        case_with(multilink={"drag_evaluation": "nodes"})).evaluation == ml.NODES


@pytest.mark.parametrize("evaluation", ["midpoint", "nodes"])
@pytest.mark.parametrize("magnitude", ["normal", "full"])
def test_compiled_kernel_equals_numpy_reference(evaluation, magnitude):
    """The numba kernel and the independent vectorised numpy version agree to round-off."""
    from towcable.kernels import multi_link_numpy

    case = case_with(cable={"elements": 12}, multilink={"drag_evaluation": evaluation,
                                                        "tangential_area": "perimeter",
                                                        "drag_magnitude": magnitude})
    system = MultiLinkSystem.from_case(case)
    constants = CableConstants.from_params(case)
    rng = np.random.default_rng(7)
    lengths = system.unstrained(0.0) * (1 + 0.1 * rng.random(12))
    for _ in range(5):
        y = system.initial_state() + rng.normal(scale=[1.0, 1.0, 3.0, 3.0] * 12)
        compiled = ml.rhs(y, lengths, 1.3, 47.0, 0.4, *constants.kernel_args())
        reference = multi_link_numpy.rhs(y, lengths, 1.3, 47.0, 0.4, *constants.kernel_args())
        np.testing.assert_allclose(compiled, reference, rtol=1e-10, atol=1e-9)
