"""One input language: what a case file accepts, ``Case.updated`` accepts in the same shape."""

from __future__ import annotations

import numpy as np
import pytest

import towcable as tc
from towcable.case.config import parse_case
from towcable.case.maneuver import Segments, Table


def test_schedule_as_list_matches_toml():
    from_code = tc.builtin_case().updated(
        {"maneuver": {"aircraft_acceleration": [[10, 30, 0.5]], "duration": 200}})
    from_file = parse_case("[maneuver]\naircraft_acceleration = [[10.0, 30.0, 0.5]]\n"
                           "duration = 200.0\n")
    assert from_code == from_file


def test_schedule_as_objects_arrays_and_csv(tmp_path):
    seg = Segments(segments=((10.0, 30.0, 0.5),))
    a = tc.builtin_case().updated({"maneuver": {"aircraft_acceleration": seg}})
    b = tc.builtin_case().updated({"maneuver": {"aircraft_acceleration":
                                                np.array([[10.0, 30.0, 0.5]])}})
    assert a == b
    path = tmp_path / "u1.csv"
    path.write_text("t,a\n0,0\n10,0.5\n20,0\n")
    c = tc.builtin_case().updated({"maneuver": {"aircraft_acceleration": path}})
    assert isinstance(c.maneuver.aircraft_acceleration, Table)
    assert c.maneuver.aircraft_acceleration.value == (0.0, 0.5, 0.0)
    d = tc.builtin_case().updated({"maneuver": {"aircraft_acceleration": str(path)}})
    assert d == c


@pytest.mark.parametrize("changes, key", [
    ({"maneuver": {"aircraft_acceleration": [[30, 10, 0.5]]}}, "maneuver.aircraft_acceleration"),
    ({"maneuver": {"aircraft_acceleration": [[0, 20, 0.5], [10, 30, 0.1]]}}, "overlap"),
    ({"maneuver": {"aircraft_acceleration": "nope.csv"}}, "nope.csv"),
    ({"maneuver": {"aircraft_acceleration": 0.5}}, "maneuver.aircraft_acceleration"),
    ({"tow": {"speed": "45"}}, "tow.speed"),
    ({"tow": {"speed": float("nan")}}, "tow.speed"),
    ({"payload": {"mas": 1.0}}, "payload.mas"),
    ({"cable": {"elements": 9.5}}, "cable.elements"),
    ({"payload": {"mass": True}}, "payload.mass"),
    ({"payload": {"mass": object()}}, "not case data"),
])
def test_api_errors_name_the_key(changes, key):
    with pytest.raises(tc.CaseFileError) as info:
        tc.builtin_case().updated(changes)
    message = str(info.value)
    assert key in message
    assert "\n" not in message


def test_public_functions_are_not_shadowed_by_modules():
    """Importing any submodule first must not turn tc.equilibrium or tc.simulate into a
    module (no submodule shares a public function's name)."""
    import subprocess
    import sys

    script = ("import towcable.statics.equilibria, towcable.simulation.simulate, towcable.api\n"
              "import towcable as tc\n"
              "assert callable(tc.equilibrium) and callable(tc.simulate), "
              "(tc.equilibrium, tc.simulate)\n"
              "assert callable(tc.run) and callable(tc.calibrate)\n")
    subprocess.run([sys.executable, "-c", script], check=True)
    import towcable

    exported = set(towcable._EXPORTS)
    modules = {p.stem for p in __import__("pathlib").Path(towcable.__file__).parent.iterdir()}
    assert not exported & modules, exported & modules


def test_a_maneuver_section_flies_only_what_it_names():
    """A file's [maneuver] starts from no schedules; the case study's speed step applies
    only to a case with no [maneuver] at all, and updated() still changes key by key."""
    from towcable.case.maneuver import CASE_STUDY_MANEUVER, describe_maneuver

    reel_only = parse_case("[maneuver]\nreel_acceleration = [[10.0, 20.0, 0.1]]\n")
    assert reel_only.maneuver.aircraft_acceleration == Segments()
    profile = reel_only.profile()
    assert profile.minimum("speed")[0] == 45.0  # the speed never changes
    assert describe_maneuver(reel_only.maneuver) == \
        "reel_acceleration 0.1 m/s^2 over 10-20 s; 300 s"
    turn_only = parse_case("[maneuver]\nturn_rate = [[10.0, 20.0, 1.0]]\n")
    assert turn_only.maneuver.aircraft_acceleration == Segments()
    assert parse_case("[tow]\nspeed = 50.0\n").maneuver == CASE_STUDY_MANEUVER
    assert describe_maneuver(parse_case("[maneuver]\nduration = 20.0\n").maneuver) == \
        "steady tow; 20 s"
    longer = tc.builtin_case().updated({"maneuver": {"duration": 400.0}})
    assert longer.maneuver.aircraft_acceleration == CASE_STUDY_MANEUVER.aircraft_acceleration


def test_params_prints_the_maneuver_a_file_flies(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "case.toml"
    path.write_text("[maneuver]\nreel_acceleration = [[10.0, 20.0, 0.1]]\n")
    text = CliRunner().invoke(app, ["params", str(path)]).stdout
    assert "aircraft_acceleration = []" in text
    assert "reel_acceleration = [[10.0, 20.0, 0.1]]" in text
    assert parse_case(text) == parse_case(path.read_text())
