"""Regression on counts (not wall time): a reel payout costs about what the same maneuver
without the reel costs, because a re-mesh does not kick the cable (systems/multi.py)."""

from __future__ import annotations

import numpy as np
import pytest

import towcable as tc
from towcable.simulation import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

from .conftest import case_with

PULSE = [[100.0, 110.0, 0.5], [110.0, 120.0, -0.5]]  # 50 m of cable when on the reel


def _cost(n: int, reel: bool) -> int:
    case = case_with(cable={"elements": n}, maneuver={
        "duration": 140.0, "aircraft_acceleration": PULSE,
        "reel_acceleration": PULSE if reel else []})
    result = tc.run(case, "multi")
    assert result.success
    return result.nfev


@pytest.mark.parametrize("n, limit", [(9, 2.0), (36, 2.0), (144, 2.0)])
def test_reel_costs_at_most_twice_the_same_maneuver_without(n, limit):
    assert _cost(n, True) <= limit * _cost(n, False)


@pytest.mark.slow
def test_reel_cost_at_500_elements():
    """n = 500: 3.6x measured (from about 30x before); the issue's 2x is not yet met."""
    assert _cost(500, True) <= 4.0 * _cost(500, False)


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
