"""Controllers fly 3-D cases: a commanded turn rate, or the case's path, held over each
sample, reproduces the open-loop run of the same inputs; and a scipy-integrated segment
starts from where the last one ended, whatever the output grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

import towcable as tc
from towcable.case.wind import WindTable
from towcable.simulation.result import Status
from towcable.simulation.simulate import SimulationOptions

from .conftest import case_with

TIGHT = SimulationOptions(rtol=1e-11, atol=1e-11)
#: A crosswind gust with knots off every output and sample grid.
GUST = WindTable(time=(0.0, 30.05, 32.05, 60.03, 62.03, 100.0), east=(0.0,) * 6,
                 north=(0.0, 0.0, 10.0, 10.0, 0.0, 0.0), up=(0.0,) * 6)


def _on(reference, result, key):
    """``result[key]`` at ``reference``'s sample times (a subset of its own)."""
    index = [int(np.argmin(np.abs(result.t - t))) for t in reference.t]
    assert np.max(np.abs(result.t[index] - reference.t)) < 1e-9
    return result[key][index]


def test_a_pendulum_run_does_not_depend_on_its_output_grid():
    """The segments between the gust table's knots end off the output grid; each starts
    from the state at the last one's end (not at its last sample): sampled every 0.5 s
    or every 0.01 s, the pendulum's tip agrees to 1e-6 m (it was 1.1 m apart)."""
    case = case_with(tow={"path": "circle", "turn_radius": 2000.0},
                     maneuver={"duration": 40.0, "aircraft_acceleration": []},
                     environment={"wind": GUST})
    coarse = tc.run(case, "single", options=TIGHT)
    fine = tc.run(case, "single", options=TIGHT.model_copy(update={"output_interval": 0.01}))
    assert np.max(np.abs(_on(coarse, fine, "tip_lateral") - coarse["tip_lateral"])) < 1e-6


@pytest.mark.parametrize("model", ["multi", "single", "improved"])
def test_a_commanded_turn_is_the_scheduled_turn(model):
    """A straight tow turned at 1.5 deg/s from 10 s to 40 s: the controller commanding
    that turn rate, and one commanding only the accelerations (the path's schedule
    then), fly what the open-loop run flies (tolerances 1e-11; tip to 1e-6 m, aircraft
    track to 1e-9 m)."""
    case = case_with(maneuver={"duration": 80.0, "aircraft_acceleration": [],
                               "turn_rate": [[10.0, 40.0, 1.5]]})
    tolerance = 1e-6
    reference = tc.run(case, model, options=TIGHT)
    turning = tc.run(case, model, options=TIGHT, controller=lambda m: (
        0.0, 0.0, math.radians(1.5) if 10.0 <= m.t + 1e-9 < 40.0 else 0.0))
    following = tc.run(case, model, options=TIGHT, controller=lambda m: (0.0, 0.0))
    for result in (turning, following):
        assert result.success, result.message
        for key in ("tip_lateral", "tip_below", "payload_east", "payload_north"):
            assert np.max(np.abs(_on(reference, result, key) - reference[key])) < tolerance
        for key in ("aircraft_east", "aircraft_north"):
            assert np.max(np.abs(_on(reference, result, key) - reference[key])) < 1e-9


@pytest.mark.parametrize("model", ["multi", "single"])
def test_a_circle_through_a_gust_closed_loop_is_the_open_loop_run(model):
    """R = 2000 m through a 10 m/s crosswind gust whose knots fall inside samples: the
    hold is cut at each knot, so the loop flying the circle's path reproduces the open
    loop (tolerances 1e-11; measured 3e-9 m cable, 6e-8 m pendulum)."""
    case = case_with(tow={"path": "circle", "turn_radius": 2000.0},
                     maneuver={"duration": 70.0, "aircraft_acceleration": []},
                     environment={"wind": GUST})
    reference = tc.run(case, model, options=TIGHT)
    closed = tc.run(case, model, options=TIGHT, controller=lambda m: (0.0, 0.0))
    assert closed.success, closed.message
    for key in ("tip_lateral", "tip_below", "payload_north"):
        assert np.max(np.abs(_on(reference, closed, key) - reference[key])) < 1e-6


def test_the_turn_rate_command_is_limited_and_must_be_finite():
    case = case_with(tow={"path": "circle", "turn_radius": 2000.0},
                     cable={"elements": 4},
                     maneuver={"duration": 2.0, "aircraft_acceleration": []},
                     control={"limits": {"turn_rate": 2.0}})
    fast = tc.run(case, "multi", controller=lambda m: (0.0, 0.0, math.radians(20.0)))
    assert fast.success
    assert np.degrees(fast["turn_rate"][-1]) == pytest.approx(2.0, rel=1e-12)
    bad = tc.run(case, "multi", controller=lambda m: (0.0, 0.0, math.nan))
    assert not bad.success and bad.status == Status.CONTROLLER_FAILED
    assert "turn rate nan" in bad.message
