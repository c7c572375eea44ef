"""Maneuvers: exact integrals, validation of segments and tables."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

import towcable as tc
from towcable.case.config import CaseFileError, load_case
from towcable.case.maneuver import Maneuver, Segments, Table


def test_segment_integrals_are_exact():
    m = Maneuver(duration=100.0, aircraft_acceleration=Segments(segments=((10.0, 30.0, 0.5),)),
                 reel_acceleration=Segments(segments=((0.0, 10.0, 1.0), (10.0, 20.0, -1.0))))
    p = m.profile(initial_speed=45.0, initial_length=1000.0)
    assert p.speed(5.0) == 45.0
    assert p.speed(20.0) == pytest.approx(50.0, abs=1e-12)
    assert p.speed(100.0) == pytest.approx(55.0, abs=1e-12)
    # reel: +1 for 10 s then -1 for 10 s: 50 m + 50 m paid out, then stopped.
    assert p.length(10.0) == pytest.approx(1050.0, abs=1e-9)
    assert p.length(50.0) == pytest.approx(1100.0, abs=1e-9)
    assert p.reel_rate(50.0) == pytest.approx(0.0, abs=1e-12)
    assert set(np.round(p.breakpoints(), 9)) == {10.0, 20.0, 30.0}


def test_table_is_linear_between_points(tmp_path):
    csv = tmp_path / "u1.csv"
    csv.write_text("t_s,acceleration_m_s2\n0,0\n10,1\n20,0\n")
    case_file = tmp_path / "case.toml"
    case_file.write_text('[maneuver]\nduration = 50.0\naircraft_acceleration = "u1.csv"\n')
    case = load_case(case_file)
    p = case.profile()
    assert p.aircraft_acceleration(5.0) == pytest.approx(0.5)
    # Triangle of height 1 over 20 s: speed gain 10 m/s.
    assert p.speed(50.0) == pytest.approx(case.tow.speed + 10.0, abs=1e-12)
    assert p.speed(10.0) == pytest.approx(case.tow.speed + 5.0, abs=1e-12)


def test_table_rejects_bad_rows(tmp_path):
    csv = tmp_path / "u1.csv"
    csv.write_text("0,0\n10,abc\n")
    case_file = tmp_path / "case.toml"
    case_file.write_text('[maneuver]\naircraft_acceleration = "u1.csv"\n')
    with pytest.raises(CaseFileError, match="row 2"):
        load_case(case_file)


@pytest.mark.parametrize("segments, message", [
    (((30.0, 10.0, 1.0),), "reversed"),
    (((0.0, 10.0, 1.0), (5.0, 20.0, 1.0)), "overlap"),
    (((-1.0, 10.0, 1.0),), "t >= 0"),
])
def test_bad_segments(segments, message):
    with pytest.raises(ValidationError, match=message):
        Segments(segments=segments)


def test_table_must_increase():
    with pytest.raises(ValidationError, match="increasing"):
        Table(time=(0.0, 2.0, 1.0), value=(0.0, 1.0, 0.0))


@pytest.mark.parametrize("model", ["single", "multi"])
def test_a_schedule_ending_within_round_off_of_the_end_runs_through(model):
    """A segment ending at 119.99999999999999 s of a 120 s run (a hypothesis draw) left
    a piece of 1.4e-14 s that the integrator could not step to; breakpoints within
    round-off of each other or of the ends are one instant."""
    from towcable.case.profile import interior_breakpoints

    case = tc.builtin_case().updated({"maneuver": {
        "duration": 120.0, "aircraft_acceleration": [[1.1, 119.99999999999999, 1e-5]],
        "reel_acceleration": [[20.0, 60.0, 2.2e-16], [60.0 + 1e-15, 80.0, 0.01]]}})
    run = tc.run(case, model)
    assert run.success, run.message
    assert run.t[-1] == 120.0
    np.testing.assert_array_equal(case.profile().breakpoints(), [1.1, 20.0, 60.0, 80.0])
    np.testing.assert_array_equal(
        interior_breakpoints(np.array([0.0, 1e-13, 5.0, 5.0 + 1e-12, 10.0 - 1e-13, 10.0]),
                             10.0), [5.0])
