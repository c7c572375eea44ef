"""Regression on counts (not wall time): a reel payout costs about what the same maneuver
without the reel costs, because a re-mesh does not kick the cable (systems/remesh.py)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import towcable as tc
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems import remesh
from towcable.systems.multi import MultiLinkSystem

from .conftest import case_with

PULSE = [[100.0, 110.0, 0.5], [110.0, 120.0, -0.5]]  # 50 m of cable when on the reel
REEL_IN = [[100.0, 110.0, -0.5], [110.0, 120.0, 0.5]]  # 50 m taken in


@functools.cache
def _cost_of(n: int, reel: tuple[tuple[float, ...], ...], matched: int) -> int:
    case = case_with(cable={"elements": n}, maneuver={
        "duration": 140.0, "aircraft_acceleration": PULSE,
        "reel_acceleration": [list(row) for row in reel]})
    saved = remesh.RATE_MATCHED_NODES
    remesh.RATE_MATCHED_NODES = matched
    try:
        result = tc.run(case, "multi")
    finally:
        remesh.RATE_MATCHED_NODES = saved
    assert result.success
    return result.nfev


def _cost(n: int, reel: list[list[float]], matched: int | None = None) -> int:
    return _cost_of(n, tuple(tuple(row) for row in reel),
                    remesh.RATE_MATCHED_NODES if matched is None else matched)


@pytest.mark.parametrize("n", [9, 36, 144])
@pytest.mark.parametrize("reel", [PULSE, REEL_IN], ids=["payout", "reel-in"])
def test_reel_costs_at_most_twice_the_same_maneuver_without(n, reel):
    """Measured (benchmarks/reel.py, ESDIRK43): payout 0.82, 0.74, 0.44; reel-in 1.24,
    1.13, 1.09 (TR-BDF2: 0.96, 0.81, 0.72; 1.28, 1.19, 1.26)."""
    assert _cost(n, reel) <= 2.0 * _cost(n, [])


@pytest.mark.slow
@pytest.mark.parametrize("reel", [PULSE, REEL_IN], ids=["payout", "reel-in"])
def test_reel_cost_at_500_elements(reel):
    """n = 500: payout 0.71, reel-in 1.28 with ESDIRK43 (TR-BDF2: 0.98, 1.65; 3.3x and
    about 30x before the re-mesh matched jerks and accelerations)."""
    assert _cost(500, reel) <= 2.0 * _cost(500, [])


def test_matching_the_top_jerks_is_what_makes_a_payout_cheap():
    """Without the velocity correction at the top (accelerations matched only) the same
    payout at n = 144 costs 3.2 times as much with ESDIRK43 (2.3 with TR-BDF2)."""
    assert _cost(144, PULSE, matched=0) > 1.5 * _cost(144, PULSE)


def test_split_does_not_kick_the_cable():
    """Across a split every old node keeps its acceleration and the new node moves with
    the cable material (reel speed at the aircraft, node 1 at the far end)."""
    case = case_with(cable={"elements": 150}, maneuver={
        "duration": 200.0, "aircraft_acceleration": [],
        "reel_acceleration": [[100.0, 110.0, 0.5]]})
    system = MultiLinkSystem.from_case(case)
    t_split = system.next_rebuild(0.0)
    assert 100.0 < t_split < 110.0  # 20 m paid out: the top element reached 2 L/n
    upto = case.updated({"maneuver": {"duration": t_split,
                                      "reel_acceleration": [[100.0, t_split, 0.5]]}})
    state = simulate(MultiLinkSystem.from_case(upto),
                     options=SimulationOptions(output_interval=t_split)).final_state
    before = system.rhs(t_split, state).reshape(-1, 4)
    split, new_state = system.rebuild(t_split, state)
    assert split.elements == 151
    after = split.rhs(t_split, new_state).reshape(-1, 4)
    np.testing.assert_allclose(after[1:, 2:], before[:, 2:], atol=1e-6)  # m/s^2
    moved = np.abs(new_state[4:] - state).max()
    assert moved < 0.05  # metres: the settle is a sag correction, not a new shape
    reel_speed = float(case.profile().reel_rate(t_split))
    chord = new_state[0:2] / np.hypot(*new_state[0:2])
    # The new top element stretches at about the reel speed, as the old one did (no
    # dashpot kick); node 1 itself moves outward a little slower than the reel pays out.
    old_rate = float(state[0:2] @ state[2:4]) / np.hypot(*state[0:2])
    assert float(chord @ new_state[2:4]) == pytest.approx(old_rate, rel=0.02)
    assert old_rate == pytest.approx(reel_speed, rel=0.05)


@pytest.mark.slow
def test_the_long_reel_run_costs_about_its_transient():
    """The issue's long run: n = 500, 3600 s with the case study's speed changes, with
    and without the 50 m payout.  Measured 58 551 against 27 638 RHS (2.1x: the reel
    pulse at 100-120 s adds its own transient, away from the speed changes).  A Newton
    retry rule that doubled this run to 138 961 RHS (5.0x) while leaving every 140 s
    table above unchanged is what this test is for."""
    def cost(reel: list[list[float]]) -> int:
        case = case_with(cable={"elements": 500},
                         maneuver={"duration": 3600.0, "reel_acceleration": reel})
        result = tc.run(case, "multi")
        assert result.success
        return result.nfev

    assert cost(PULSE) <= 2.5 * cost([])
