"""The turn calibration: p1 and the turn-drag fraction scheduled over turn radius, the
eq. 21 gain fitted over training turns, validated on a held-out turn (docs/calibration.md)."""

from __future__ import annotations

import json

import pytest

from towcable.case import builtin_case
from towcable.spatial.turn_calibration import calibrate_turns, load_turn_calibration


@pytest.fixture(scope="module")
def turns():
    return calibrate_turns(builtin_case(), (1000.0, 2000.0, 4000.0), (3000.0,))


def test_the_calibrated_turn_model_beats_the_turn_matched_one_on_a_held_out_turn(turns):
    """Into and out of a 3000 m turn (not trained on), the largest tip error against the
    3-D cable: calibrated 23.57 m, the pendulum turn-matched to that very orbit 23.98 m;
    on the training turns 66.51, 34.96, 17.75 m against 78.56, 36.28, 17.93 m; the
    fitted gain is 1.929 times eq. 21's."""
    (held,) = turns.validation
    assert held["calibrated_max_tip_error_m"] == pytest.approx(23.57, abs=0.01)
    assert held["turn_matched_max_tip_error_m"] == pytest.approx(23.98, abs=0.01)
    assert held["calibrated_max_tip_error_m"] < held["turn_matched_max_tip_error_m"]
    for row, (calibrated, matched) in zip(turns.training, ((66.51, 78.56), (34.96, 36.28),
                                                           (17.75, 17.93)), strict=True):
        assert row["calibrated_max_tip_error_m"] == pytest.approx(calibrated, abs=0.01)
        assert row["turn_matched_max_tip_error_m"] == pytest.approx(matched, abs=0.01)
    assert turns.gain_factor == pytest.approx(1.929, abs=0.002)


def test_a_turn_calibration_file_round_trips(turns, tmp_path):
    path = tmp_path / "turns.json"
    path.write_text(turns.to_json())
    again = load_turn_calibration(path)
    assert again.parameters == turns.parameters
    assert again.validation == turns.validation


def test_calibrate_on_a_circle_writes_the_turn_calibration(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    case = tmp_path / "circle.toml"
    case.write_text('[tow]\npath = "circle"\nturn_radius = 2000.0\n[cable]\nelements = 5\n')
    out = tmp_path / "turns.json"
    runner = CliRunner()
    result = runner.invoke(app, ["calibrate", str(case), "--out", str(out),
                                 "--turn-radii", "1000,2000,4000", "--held-out", "3000"])
    assert result.exit_code == 0, result.output
    data = json.loads(out.read_text())
    assert data["format"] == "towcable-turn-calibration"
    assert len(data["parameters"]["schedule"]) == 2
    for args, message in ((["--turn-radii", "1000,x"], "must be radii"),
                          (["--turn-radii", "1000,2000"], "at least three"),
                          (["--turn-radii", "1000,2000,3000", "--held-out", "3000"],
                           "both a training and a held-out radius")):
        bad = runner.invoke(app, ["calibrate", str(case), "--out", str(tmp_path / "x.json"),
                                  *args])
        assert bad.exit_code == 2 and message in bad.output, bad.output
    assert not (tmp_path / "x.json").exists()
