"""The gust response: the closed-form prediction on the linearised simple model equals
the same model's Monte Carlo; the study command writes its files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import towcable as tc
from towcable.analysis.gusts import figures, predict
from towcable.sweeps.tasks import FIGURES

from .conftest import assert_within_three_errors, case_with


def _steady(model: str = "dryden", **turbulence) -> tc.Case:
    # 25 m planes: between the default 100 m planes the field is their rescaled mix
    # (docs/turbulence.md), which the payload's point statistics feel
    settings = {"model": model, "intensity": "light", "seed": 0, "layer_spacing": 25.0,
                **turbulence}
    return case_with(tow={"altitude": 3000.0},
                     maneuver={"duration": 1200.0, "aircraft_acceleration": []},
                     environment={"turbulence": settings})


@pytest.mark.parametrize("model", ["single", "improved", "calibrated"])
def test_the_prediction_equals_the_models_own_monte_carlo(model, request):
    """24 seeds x 1100 s of light Dryden turbulence: the pooled tip-below RMS of the
    nonlinear model is the Lyapunov prediction within 3 standard errors of the Monte
    Carlo (measured at 25 m planes: single 0.2 %, improved 0.7 % and calibrated 0.3 %
    below it, 0.07, 0.2 and 0.09 errors)."""
    case = _steady()
    cal = request.getfixturevalue("full_calibration") if model == "calibrated" else None
    prediction = predict(case, model, cal)
    assert prediction.method == "lyapunov"
    variances = []
    for seed in range(24):
        result = tc.run(case.updated({"environment": {"turbulence": {"seed": seed}}}),
                        "improved" if cal is not None else model, calibration=cal)
        assert result.success
        keep = result.t >= 100.0
        variances.append(np.var(result.tip_below[keep]))
    variances = np.array(variances)
    rms = math.sqrt(variances.mean())
    error = 0.5 * rms * variances.std(ddof=1) / variances.mean() / math.sqrt(variances.size)
    assert abs(rms - prediction.tip_below_rms) < 3.0 * error


def test_lyapunov_equals_the_frequency_integral_for_dryden():
    """The covariance of the filter-and-pendulum system equals the integral of the
    pendulum's response times the Dryden spectra on the figure's grid, 0.0001-0.5 Hz
    (measured 0.8 % below it: the grid misses the lowest and highest frequencies)."""
    case = _steady()
    prediction = predict(case, "improved")
    psd = prediction.tip_below_psd  # [m^2/Hz] on 0..0.5 Hz
    integral = float(np.trapezoid(psd, prediction.frequency))
    assert math.sqrt(integral) == pytest.approx(prediction.tip_below_rms, rel=0.015)


def test_the_sweep_task_names_the_studys_figures():
    assert FIGURES["gusts"] == figures()


def test_gusts_writes_its_summary_and_figure(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    case = tmp_path / "case.toml"
    case.write_text('[tow]\naltitude = 3000.0\n[cable]\nelements = 6\n'
                    '[maneuver]\nduration = 200.0\n'
                    '[environment.turbulence]\nmodel = "von_karman"\nintensity = "light"\n')
    out = tmp_path / "gusts"
    result = CliRunner().invoke(app, ["gusts", str(case), "--out", str(out), "--seeds", "2",
                                      "--workers", "1"])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seeds"] == 2 and summary["failed"] == 0
    assert set(summary["models"]) == {"single", "improved", "multi"}
    assert summary["predicted"]["improved"]["method"] == "frequency integral"
    assert summary["models"]["multi"]["top_tension_rms_N"] > 0
    assert (out / "gusts.png").stat().st_size > 10_000
    # a second run resumes: nothing is run again
    again = CliRunner().invoke(app, ["gusts", str(case), "--out", str(out), "--seeds", "2",
                                     "--workers", "1"])
    assert again.exit_code == 0, again.output


def test_gusts_flies_a_calibration_in_place_of_improved(tmp_path, full_calibration):
    """``--calibration``: the study's models are single, calibrated and multi, in the
    summary and the results' columns; the folder's fingerprint holds the calibration."""
    from typer.testing import CliRunner

    from towcable.cli import app

    cal = tmp_path / "cal.json"
    cal.write_text(full_calibration.to_json())
    case = tmp_path / "case.toml"
    case.write_text('[tow]\naltitude = 3000.0\n[maneuver]\nduration = 150.0\n'
                    '[environment.turbulence]\nmodel = "dryden"\nintensity = "light"\n')
    out = tmp_path / "gusts"
    result = CliRunner().invoke(app, ["gusts", str(case), "--out", str(out), "--seeds", "1",
                                      "--workers", "1", "--calibration", str(cal)])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["models"]) == {"single", "calibrated", "multi"}
    assert set(summary["predicted"]) == {"single", "calibrated"}
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    assert "calibrated_tip_below_var_m2" in header
    assert not any(name.startswith("improved_") for name in header)
    # the same folder without the calibration is another study: refused, one line
    again = CliRunner().invoke(app, ["gusts", str(case), "--out", str(out), "--seeds", "1",
                                     "--workers", "1"])
    assert again.exit_code != 0 and "context" in again.output


#: docs/turbulence.md's gust table: per model, tip RMS below and behind [m], the
#: prediction below (simple models) or the tension RMS and peak [N] (multi), and last the
#: spectral answer below for a 500 s record (the Monte Carlo's).
GUST_ROWS = [
    (45.0, "light", {"single": (4.66, 21.7, 4.88, 4.86), "improved": (22.22, 21.57, 28.7, 26.8),
                 "multi": (17.62, 18.31, 37.5, 2255.4, 21.58)}),
    (45.0, "moderate", {"single": (6.78, 31.5, 7.11, 7.08),
                        "improved": (32.96, 32.23, 42.67, 39.84),
                        "multi": (26.84, 27.73, 56.5, 2319.5, 32.56)}),
    (45.0, "severe", {"single": (15.35, 69.05, 15.82, 15.74),
                      "improved": (74.3, 73.27, 97.8, 91.31),
                      "multi": (64.93, 65.57, 134.0, 2618.1, 76.15)}),
    (60.0, "light", {"single": (8.74, 22.75, 8.47, 8.13), "improved": (21.04, 12.58, 24.78, 24.34),
                     "multi": (16.63, 12.24, 50.6, 2422.9, 20.26)}),
    (60.0, "moderate", {"single": (12.88, 33.33, 12.37, 11.87),
                        "improved": (31.62, 18.9, 37.29, 36.62),
                        "multi": (25.35, 18.58, 76.6, 2509.8, 30.85)}),
    (60.0, "severe", {"single": (29.55, 73.7, 27.64, 26.52),
                      "improved": (75.15, 45.64, 86.9, 85.36),
                      "multi": (60.55, 43.78, 183.1, 2851.5, 73.11)}),
]


#: docs/calibration.md's "True to gusts" table: the calibrated model (n = 10) on the gust
#: table's seeds, Monte Carlo tip RMS behind and below [m], then its stationary spectral
#: RMS behind and below [m] (the cable's are the table's).
CALIBRATED_ROWS = {
    (45.0, "light"): (19.14, 18.29, 23.65, 23.55),
    (45.0, "moderate"): (28.71, 27.29, 35.17, 35.01),
    (45.0, "severe"): (66.78, 62.58, 80.60, 80.24),
    (60.0, "light"): (12.60, 17.90, 15.45, 21.48),
    (60.0, "moderate"): (18.94, 26.92, 23.24, 32.31),
    (60.0, "severe"): (44.96, 63.78, 54.17, 75.31),
}


@pytest.mark.parametrize(("speed", "intensity", "row"), GUST_ROWS)
def test_the_gust_table_rows(tmp_path, speed, intensity, row, gust_table_calibration):
    """docs/turbulence.md's table (Table 1, n = 10, 3000 m, Dryden, 3 seeds x 600 s
    through the study engine): tip RMS below and behind, the predictions, the tension
    RMS and peak, to the table's digits, every row; and docs/calibration.md's: the
    calibrated model on the same seeds within 8 % of the cable's Monte Carlo (measured
    -3.6 to +7.6 %) and its stationary spectral answer within 5 % of the cable's
    (measured -2.0 to +1.7 %)."""
    from towcable.sweeps.gust_study import run_gust_study

    case = case_with(tow={"altitude": 3000.0, "speed": speed}, cable={"elements": 10},
                     maneuver={"duration": 600.0, "aircraft_acceleration": []},
                     environment={"turbulence": {"model": "dryden", "intensity": intensity}})
    study = run_gust_study(case, tmp_path / "gusts", 3, workers=1)
    for model, figures_ in row.items():
        stats = study.statistics[model]
        assert stats["tip_below_rms_m"] == pytest.approx(figures_[0], abs=0.006)
        assert stats["tip_behind_rms_m"] == pytest.approx(figures_[1], abs=0.006)
        if model != "multi":
            predicted = study.predictions[model].tip_below_rms
            assert predicted == pytest.approx(figures_[2], abs=0.006)
    multi = study.statistics["multi"]
    assert multi["top_tension_rms_N"] == pytest.approx(row["multi"][2], abs=0.051)
    assert multi["top_tension_peak_N"] == pytest.approx(row["multi"][3], abs=0.051)
    # the spectral answer of the same field within 3 standard errors (docs/turbulence.md)
    from towcable.analysis.spectral_gusts import spectral_study

    spectral = spectral_study(case)
    assert_within_three_errors(study, spectral, 3)
    # docs/turbulence.md: the rows' shared seeds fall 1.0-1.7 errors below on the cable
    cable = spectral["multi"]
    z = (study.statistics["multi"]["tip_below_rms_m"] - cable.record_rms["tip_below"]) \
        / cable.record_rms_error("tip_below", 3)
    assert -1.7 < z < -1.0
    for model, figures_ in row.items():
        expected = figures_[-1] if model != "multi" else figures_[4]
        assert spectral[model].record_rms["tip_below"] == pytest.approx(expected, abs=0.006)
    # the calibrated model on the study's seeds (0-2, after its settling), and in closed
    # form, against the cable's
    from towcable.analysis.gusts import gust_settle
    from towcable.analysis.spectral_gusts import spectral_response
    from towcable.registry import linearize

    cal = gust_table_calibration
    variances: dict[str, list[float]] = {"tip_behind": [], "tip_below": []}
    for seed in range(3):
        run = tc.run(case.updated({"environment": {"turbulence": {"seed": seed}}}),
                     "improved", calibration=cal)
        assert run.success, run.message
        keep = run.t >= gust_settle(case.maneuver.duration)
        for output, values in variances.items():
            values.append(float(np.var(run.outputs[output][keep])))
    closed = spectral_response(case, linearize(case, "improved", calibration=cal,
                                               gust_states=True))
    printed = CALIBRATED_ROWS[(speed, intensity)]
    for k, output in enumerate(("tip_behind", "tip_below")):
        rms = math.sqrt(np.mean(variances[output]))
        assert rms == pytest.approx(printed[k], abs=0.006)
        assert abs(rms / study.statistics["multi"][f"{output}_rms_m"] - 1.0) < 0.08
        assert closed.rms[output] == pytest.approx(printed[2 + k], abs=0.006)
        assert abs(closed.rms[output] / cable.rms[output] - 1.0) < 0.05


@pytest.mark.parametrize("speed", [45.0, 60.0])
def test_the_calibrated_gust_response_over_twelve_seeds(speed, gust_table_calibration):
    """docs/calibration.md: the gust table's moderate rows (n = 10, 3000 m, Dryden) over
    12 seeds x 600 s (seeds 0-11, after the study's settling), the calibrated model
    against the cable's Monte Carlo, pooled tip RMS behind and below within 5 % (measured
    +1.1 % / +3.2 % at 45 m/s, +2.9 % / +1.6 % at 60 m/s)."""
    from towcable.analysis.gusts import gust_settle

    case = case_with(tow={"altitude": 3000.0, "speed": speed}, cable={"elements": 10},
                     maneuver={"duration": 600.0, "aircraft_acceleration": []},
                     environment={"turbulence": {"model": "dryden",
                                                 "intensity": "moderate"}})
    variances = {(m, o): [] for m in ("calibrated", "multi")
                 for o in ("tip_behind", "tip_below")}
    for seed in range(12):
        seeded = case.updated({"environment": {"turbulence": {"seed": seed}}})
        for name, run in (("calibrated", tc.run(seeded, "improved",
                                                 calibration=gust_table_calibration)),
                          ("multi", tc.run(seeded, "multi"))):
            assert run.success, run.message
            keep = run.t >= gust_settle(case.maneuver.duration)
            for output in ("tip_behind", "tip_below"):
                variances[(name, output)].append(float(np.var(run.outputs[output][keep])))
    measured = {"tip_behind": {45.0: 0.011, 60.0: 0.029}[speed],
                "tip_below": {45.0: 0.032, 60.0: 0.016}[speed]}
    for output, expected in measured.items():
        ratio = math.sqrt(np.mean(variances[("calibrated", output)])
                          / np.mean(variances[("multi", output)])) - 1.0
        assert abs(ratio) < 0.05, (output, ratio)
        assert ratio == pytest.approx(expected, abs=0.002)
