"""Cross-check against MoorDyn (the optional ``moordyn`` package): same cable in air."""

from __future__ import annotations

import math

import numpy as np
import pytest

from towcable.output.crosscheck import moordyn_available, moordyn_input, run_moordyn
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

from .conftest import case_with

pytestmark = pytest.mark.skipif(
    not moordyn_available(),
    reason="moordyn is not installed (pip install 'towcable[crosscheck]')",
)

MOORDYN_LAW = {"drag_evaluation": "nodes", "tangential_area": "perimeter"}


@pytest.fixture(scope="module")
def runs():
    case = case_with(multilink=MOORDYN_LAW)
    ours = simulate(MultiLinkSystem.from_case(case),
                    options=SimulationOptions(rtol=1e-9, atol=1e-9, output_interval=0.5))
    theirs = run_moordyn(case, time_step=2e-3, output_interval=0.5)
    return case, ours, theirs


def test_towed_equilibrium_matches_moordyn(runs):
    """After MoorDyn's spin-up (settled to < 1e-6 m) the tip sits on our exact statics."""
    _case, ours, theirs = runs
    assert theirs.settle_drift < 1e-6
    dx = abs(theirs.tip_behind[0] - ours.tip_behind[0])
    dy = abs(theirs.tip_below[0] - ours.tip_below[0])
    assert max(dx, dy) < 1e-7  # measured 1.5e-8 (x), 1.6e-8 m (y)


def test_case_study_maneuver_matches_moordyn(runs):
    _case, ours, theirs = runs
    np.testing.assert_allclose(theirs.t, ours.t, atol=1e-9)
    dx = np.max(np.abs(theirs.tip_behind - ours.tip_behind))
    dy = np.max(np.abs(theirs.tip_below - ours.tip_below))
    print(f"MoorDyn vs towcable, case-study maneuver: max tip difference x {dx:.2e} m, "
          f"y {dy:.2e} m")
    assert dx < 1.2e-4 and dy < 1.5e-4  # measured 6.0e-5 m (x), 9.3e-5 m (y)
    assert np.ptp(ours.tip_behind) > 100  # the maneuver really moved the tip


def test_input_file_translation():
    text = moordyn_input(case_with(), 1e-3)
    assert "cable 0.002" in text
    assert "2 Free" in text and "1 Coupled" in text
    # BA = c L / n = 100 * 1500 / 9
    assert repr(100.0 * 1500.0 / 9) in text


def test_turn_matches_moordyn():
    """Into a 2000 m turn: MoorDyn's coupled point flies the circle in its inertial
    frame; towcable's 3-D cable flies it in the turning heading frame."""
    from towcable.systems.multi_3d import SpatialMultiLinkSystem

    rate = math.degrees(45.0 / 2000.0)
    case = case_with(multilink=MOORDYN_LAW).updated({"maneuver": {
        "duration": 120.0, "aircraft_acceleration": [], "turn_rate": [[10.0, 120.0, rate]]}})
    ours = simulate(SpatialMultiLinkSystem.from_case(case),
                    options=SimulationOptions(rtol=1e-9, atol=1e-9, output_interval=0.5))
    theirs = run_moordyn(case, time_step=2e-3, output_interval=0.5, hold=300.0)
    assert theirs.tip_lateral is not None
    np.testing.assert_allclose(theirs.t, ours.t, atol=1e-9)
    diff = max(float(np.max(np.abs(theirs.tip_behind - ours["tip_behind"]))),
               float(np.max(np.abs(theirs.tip_below - ours["tip_below"]))),
               float(np.max(np.abs(theirs.tip_lateral - ours["tip_lateral"]))))
    print(f"MoorDyn vs towcable, turn: max tip difference {diff:.2e} m")
    assert np.ptp(ours["tip_lateral"]) > 100  # the turn really swung the tip sideways
    assert diff < 2e-3  # measured 0.92 mm (lateral), 0.88 mm (behind), 0.44 mm (below)
