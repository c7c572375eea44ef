"""Calibration (issue 5): fitting K1, K2, speed scheduling, held-out validation, files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from towcable.cli import app
from towcable.matching import calibration as cb
from towcable.matching import gain_fit
from towcable.matching import plane as matching
from towcable.matching.schedule import scheduled_system, tabulate
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

from .conftest import case_with

TRUE_GAINS = (20.0, 4.0e4)


def _synthetic(lengths):
    """Targets made by the improved model itself with known K1, K2."""
    models, targets, chords = [], [], []
    for length in lengths:
        case = case_with(cable={"length": length})
        point = matching.match_equilibrium(case)
        targets.append(simulate(matching.improved_system(case, point, *TRUE_GAINS),
                                options=gain_fit.FIT_INNER_OPTIONS))
        models.append(lambda k1, k2, lag, c=case, p=point: matching.improved_system(c, p, k1,
                                                                                    k2))
        chords.append(point.chord_length)
    return models, targets, chords


def test_fit_recovers_known_gains_across_lengths():
    models, targets, chords = _synthetic((1000.0, 2000.0))
    fit = gain_fit.fit_gains(models, targets, chords, (1000.0, 2000.0))
    assert fit.identifiable
    # measured 6.2e-13 and 4.8e-13 (the fit's own tolerance on noise-free data)
    assert fit.k1 == pytest.approx(TRUE_GAINS[0], rel=5e-12)
    assert fit.k2 == pytest.approx(TRUE_GAINS[1], rel=5e-12)
    assert fit.k1_interval[0] <= fit.k1 <= fit.k1_interval[1]


def test_fit_reports_non_identifiability_at_one_length():
    models, targets, chords = _synthetic((1500.0,))
    fit = gain_fit.fit_gains(models, targets, chords, (1500.0,))
    assert not fit.identifiable
    assert "not separately identifiable" in fit.message
    assert fit.k1_interval is None
    # What the data do fix: K1 + K2 / l_E.
    combination = fit.k1 + fit.k2 / chords[0]
    # measured 4.6e-14
    assert combination == pytest.approx(TRUE_GAINS[0] + TRUE_GAINS[1] / chords[0], rel=1e-12)


def test_scheduled_model_settles_on_the_new_equilibrium():
    """Case study: the paper's model stays off by its p1E mismatch; the scheduled one not."""
    case = case_with()
    schedule = tabulate(case)
    multi = simulate(MultiLinkSystem.from_case(case), options=SimulationOptions())
    scheduled = simulate(scheduled_system(case, schedule), options=SimulationOptions())
    paper = simulate(matching.improved_system(case), options=SimulationOptions())

    def final(run):
        return float(np.hypot(run.tip_behind[-1] - multi.tip_behind[-1],
                              run.tip_below[-1] - multi.tip_below[-1]))

    assert final(scheduled) < 5e-3 * case.cable.length
    assert final(scheduled) < 0.05  # observed ~1e-3 m: the table holds the 55 m/s point
    assert final(paper) > 20.0  # observed 48 m


def test_scheduled_length_rates_are_derivatives():
    case = case_with(maneuver={"reel_acceleration": {
        "kind": "segments", "segments": [[40.0, 60.0, 0.2], [60.0, 80.0, -0.2]]}})
    schedule = tabulate(case, lengths=(1400.0, 1500.0, 1600.0, 1700.0))
    system = scheduled_system(case, schedule, lag=6.0)
    law = system.length_law
    t = np.linspace(1.0, 299.0, 2000)
    speed = case.profile().speed(t)
    length, rate, accel = law(t, speed)
    # np.gradient is one-sided at the ends and straddles the breakpoints: leave those out.
    inside = np.all([np.abs(t - b) > 1 for b in (1, 10, 30, 40, 60, 80, 299)], axis=0)
    np.testing.assert_allclose(np.gradient(length, t)[inside], rate[inside], atol=2e-4)
    np.testing.assert_allclose(np.gradient(rate, t)[inside], accel[inside], atol=2e-4)
    assert np.ptp(length) > 70.0  # the reel really moved it
    with pytest.raises(ValueError, match="outside"):
        scheduled_system(case.updated({"maneuver": {"reel_acceleration": {
            "kind": "segments", "segments": [[40.0, 60.0, 0.5]]}}}), schedule)
    # The compiled time polynomial is the same law.
    poly = law.time_form(case.profile())
    np.testing.assert_allclose(poly(t), length, atol=1e-6)


@pytest.fixture(scope="module")
def calibration():
    return cb.calibrate(case_with())


def test_held_out_maneuvers_beat_the_paper(calibration):
    kinds = {row["maneuver"] for row in calibration.validation}
    assert len(kinds) == 4  # deceleration, larger step, doublet, reel payout
    for row in calibration.validation:
        print(f"{row['maneuver']}: improved {row['improved']['max_error_m']:.2f} m, calibrated "
              f"{row['calibrated']['max_error_m']:.2f} m")
        assert row["calibrated"]["max_error_m"] < row["improved"]["max_error_m"]
        assert row["single"]["max_error_percent"] > 15.0
    assert calibration.fit.identifiable  # trained at 1000, 1500 and 2000 m


def test_calibration_file_round_trip_and_refusals(calibration, tmp_path):
    path = tmp_path / "cal.json"
    path.write_text(calibration.to_json())
    loaded = cb.load_calibration(path)
    assert loaded.k1 == calibration.k1 and loaded.lag == calibration.lag
    assert json.loads(path.read_text())["format"] == "towcable-calibration"
    case = case_with()
    a = simulate(calibration.system(case))
    b = simulate(loaded.system(case))
    np.testing.assert_allclose(a.tip_behind, b.tip_behind, atol=1e-9)
    with pytest.raises(cb.CalibrationError, match=r"payload\.mass"):
        loaded.check(case_with(payload={"mass": 150.0}))
    with pytest.raises(cb.CalibrationError, match=r"cable\.diameter"):
        loaded.check(case_with(cable={"diameter": 0.003}))
    with pytest.raises(cb.CalibrationError, match="outside"):
        loaded.check(case_with(cable={"length": 3000.0}))
    with pytest.raises(cb.CalibrationError, match="outside"):
        loaded.check(case_with(maneuver={"aircraft_acceleration": {
            "kind": "segments", "segments": [[10.0, 100.0, 0.6]]}}))
    with pytest.raises(cb.CalibrationError, match=r"multilink\.drag_magnitude"):
        loaded.check(case_with(multilink={"drag_magnitude": "full"}))
    with pytest.raises(cb.CalibrationError, match=r"singlelink\.cable_mass"):
        loaded.check(case_with(singlelink={"cable_mass": "whole"}))
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    with pytest.raises(cb.CalibrationError, match="not a readable"):
        cb.load_calibration(broken)
    old = json.loads(path.read_text())
    old["version"] = 1  # made with the whole-cable mass
    stale = tmp_path / "v1.json"
    stale.write_text(json.dumps(old))
    with pytest.raises(cb.CalibrationError, match="recalibrate"):
        cb.load_calibration(stale)


def test_calibration_under_the_full_speed_drag_law():
    """The paper-matching drag law calibrates too, and its file holds only for that law."""
    case = case_with(multilink={"drag_magnitude": "full"})
    with pytest.raises(ValueError, match="at least 4"):
        tabulate(case, lengths=(1250.0, 1500.0, 1750.0))
    full = cb.calibrate(case, length_factors=(2 / 3, 5 / 6, 1.0, 7 / 6),
                        training_lengths=(1000.0, 1750.0),
                        maneuvers={"step +10 m/s": cb.TRAINING_MANEUVERS["step +10 m/s"]})
    assert full.fingerprint["multilink"]["drag_magnitude"] == "full"
    assert full.fit.identifiable
    for row in full.validation:
        assert row["calibrated"]["max_error_m"] < row["improved"]["max_error_m"]
    with pytest.raises(cb.CalibrationError, match=r"multilink\.drag_magnitude"):
        full.check(case_with())


def test_cli_calibrate_and_simulate(calibration, tmp_path, monkeypatch):
    from towcable.analysis import gust_calibration

    monkeypatch.setattr(gust_calibration, "calibrate", lambda case, progress=None: calibration)
    runner = CliRunner()
    path = tmp_path / "cal.json"
    result = runner.invoke(app, ["calibrate", "--out", str(path), "--report"])
    assert result.exit_code == 0, result.stderr
    assert "K1 =" in result.stdout and "doublet" in result.stdout
    import re  # the table fits 80 columns with every cell whole

    assert max(len(line) for line in result.stdout.splitlines()) <= 80
    rows = [line for line in result.stdout.splitlines() if "%)" in line and "K1" not in line]
    assert len(rows) == 4  # one line per maneuver, no cell folded
    assert all(len(re.findall(r"\d+\.\d \(\d+\.\d\d%\)", line)) == 4 for line in rows)
    out = tmp_path / "run"
    result = runner.invoke(app, ["simulate", "--model", "calibrated", "--calibration", str(path),
                                 "--out", str(out)])
    assert result.exit_code == 0, result.stderr
    assert (out / "timeseries.csv").exists()
    other = tmp_path / "other.toml"
    other.write_text("[payload]\nmass = 150.0\n")
    result = runner.invoke(app, ["simulate", str(other), "--model", "calibrated",
                                 "--calibration", str(path), "--out", str(tmp_path / "x")])
    assert result.exit_code == 2 and "payload.mass" in result.stderr
    result = runner.invoke(app, ["simulate", "--model", "multi", "--calibration", str(path)])
    assert result.exit_code == 2 and "--model calibrated" in result.stderr


def test_scheduled_model_starts_on_the_multi_link_equilibrium():
    case = case_with()
    start = simulate(scheduled_system(case, tabulate(case)),
                     options=SimulationOptions(output_interval=1.0))
    eq = matching.match_equilibrium(case).equilibrium
    assert abs(start.tip_behind[0] - eq.tip_behind) < 1e-6
    assert abs(start.tip_below[0] - eq.tip_below) < 1e-6


def test_the_calibrated_model_is_one_name_on_every_command(full_calibration, tmp_path):
    """``--model calibrated --calibration F`` on simulate, equilibrium, linearize and
    export fmu; ``--model improved --calibration F`` and a calibrated model without its
    file are refused in one line.  The calibrated steady tow at the case's own speed and
    length (a node of the schedule's grid) is the multi-link statics' tip (eqs. 11, 19)."""
    import json

    from towcable.case.case import builtin_case
    from towcable.statics.equilibria import multi_link_equilibrium

    path = tmp_path / "cal.json"
    path.write_text(full_calibration.to_json())
    runner = CliRunner()
    for command in (["simulate"], ["equilibrium"], ["linearize"],
                    ["export", "fmu", "--sources-only", "--out", str(tmp_path / "m.fmu")]):
        wrong = runner.invoke(app, [*command, "--model", "improved", "--calibration",
                                    str(path)])
        assert wrong.exit_code == 2, wrong.stderr
        assert "--model calibrated --calibration" in wrong.stderr
        assert len(wrong.stderr.strip().splitlines()) == 1 and "Traceback" not in wrong.stderr
        missing = runner.invoke(app, [*command, "--model", "calibrated"])
        assert missing.exit_code == 2 and "needs --calibration" in missing.stderr
    result = runner.invoke(app, ["equilibrium", "--model", "calibrated", "--calibration",
                                 str(path), "--json"])
    assert result.exit_code == 0, result.stderr
    calibrated = json.loads(result.stdout)
    truth = multi_link_equilibrium(builtin_case())
    assert calibrated["model"] == "calibrated"
    assert calibrated["tip_behind_m"] == pytest.approx(truth.tip_behind, abs=1e-6)
    assert calibrated["tip_below_m"] == pytest.approx(truth.tip_below, abs=1e-6)
    result = runner.invoke(app, ["linearize", "--model", "calibrated", "--calibration",
                                 str(path), "--json"])
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["model"] == "calibrated"
