"""Matching (eqs. 11-21) and the case study."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

import towcable as tc
from towcable.cli import app
from towcable.matching import plane as matching
from towcable.simulation.result import MANIFEST
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.statics.equilibria import multi_link_equilibrium, single_link_equilibrium
from towcable.studies.case_study import run_case_study
from towcable.systems.single import ConstantP1, SingleLinkSystem

from .conftest import case_with


@pytest.fixture(scope="module")
def study():
    return run_case_study(case_with())


def test_exact_replay_is_an_identity(study):
    """Eq. 12 inverts eq. 4: the replay follows the multi-link tip within 0.05 m."""
    err = study.errors["exact"]["m"]
    assert err["x"] < 0.05 and err["y"] < 0.05
    assert max(err.values()) < 1e-3  # observed ~1e-4 m with 0.1 s sampling


def test_improved_and_unadjusted_errors(study):
    imp = study.errors["improved"]["percent"]
    simple = study.errors["single"]["percent"]
    print(f"improved max error x {imp['x']:.2f} %, y {imp['y']:.2f} %; "
          f"unadjusted x {simple['x']:.1f} %, y {simple['y']:.1f} %")
    assert imp["x"] < 3.5 and imp["y"] < 3.5
    assert simple["x"] > 15.0 and simple["y"] > 15.0


def test_p2_constant_without_reel(study):
    """The improved model's length is l_E throughout (eq. 10 with constant p2), and the
    multi-link chord itself (instantaneous eq. 11) moves by only ~0.2 % of L."""
    improved = study.results["improved"]
    expected = study.case.cable.length * (1 + study.point.p2)
    assert np.max(np.abs(improved["cable_length"] - expected)) < 1e-9
    assert np.ptp(study.p2_history) < 3e-3  # observed 2.0e-3 for the 45 -> 55 m/s step


def test_p1e_is_the_ratio_of_equilibrium_drag_terms():
    """1 + p1E = tan(theta_E) / tan(theta_e(l_E)): the drag the simple model needs to hang
    at the multi-link angle, over the drag it has (eq. 7 at l = l_E)."""
    case = case_with()
    point = matching.match_equilibrium(case)
    simple_at_le = single_link_equilibrium(case, p2=point.p2)
    ratio = math.tan(point.theta) / math.tan(simple_at_le.theta)
    assert 1 + point.p1e == pytest.approx(ratio, rel=1e-12)
    # The adjusted simple model then puts its tip exactly on the multi-link tip.
    adjusted = single_link_equilibrium(case, p1=point.p1e, p2=point.p2)
    multi = multi_link_equilibrium(case)
    assert adjusted.tip_behind == pytest.approx(multi.tip_behind, abs=1e-9)
    assert adjusted.tip_below == pytest.approx(multi.tip_below, abs=1e-9)


def test_eq12_recovers_a_known_p1():
    """Apply eq. 12 to a single-link run with known p1(t, q): it returns that p1."""
    case = case_with(maneuver={"reel_acceleration": {"kind": "segments",
                                                     "segments": [[40.0, 60.0, 0.3]]}})
    law = matching.EmpiricalP1(p1e=0.8, k1=29.0, k2=3e4)
    run = simulate(SingleLinkSystem(case, p1=law, p2=-0.03),
                   options=SimulationOptions(rtol=1e-10, atol=1e-10))
    p1, _ = matching.exact_p1_history(case, run)
    moving = np.abs(run["theta_rate"]) > 1e-4  # eq. 13's A vanishes only at rest
    assert moving.sum() > 100
    np.testing.assert_allclose(p1, run["p1"], atol=1e-8)


def test_chord_rates_match_finite_differences():
    case = case_with()
    run = simulate(SingleLinkSystem(case, p1=ConstantP1(0.3)),
                   options=SimulationOptions(rtol=1e-11, atol=1e-11, output_interval=0.01))
    rates = matching.chord_rates(run.tip_behind, run.tip_below, run["tip_behind_rate"],
                                 run["tip_below_rate"], run["tip_behind_acceleration"],
                                 run["tip_below_acceleration"])
    np.testing.assert_allclose(rates.theta, run["theta"], atol=1e-12)
    sel = (run.t > 12) & (run.t < 28)
    np.testing.assert_allclose(rates.theta_rate[sel], run["theta_rate"][sel], atol=1e-10)
    numeric = np.gradient(run["theta_rate"], run.t)
    assert np.max(np.abs(numeric[sel] - rates.theta_acceleration[sel])) < 1e-6


def test_reproduce_cli_writes_every_file(tmp_path):
    out = tmp_path / "repro"
    result = CliRunner().invoke(app, ["reproduce", "--out", str(out), "--duration", "60",
                                      "--no-sensitivity"])
    assert result.exit_code == 0, result.stderr
    assert {p.name for p in out.iterdir() if p.name != MANIFEST} == {
        "fig4_control.png", "fig5_tip_x.png", "fig6_tip_y.png", "fig7_p1.png",
        "timeseries.csv", "summary.json", "report.md"}
    summary = json.loads((out / "summary.json").read_text())
    for key in ("p2", "p1E", "theta_E_deg", "l_E_m", "max_error_m",
                "max_error_percent_of_length", "paper"):
        assert key in summary
    for unit in ("max_error_m", "max_error_percent_of_length"):
        # "simple" is the 0.2 name of "single", kept readable for this release
        assert set(summary[unit]) == {"single", "improved", "exact", "simple"}
        assert summary[unit]["simple"] == summary[unit]["single"]
        assert all(set(v) == {"x", "y"} for v in summary[unit].values())
    assert summary["paper_case"] is True
    # the terminal table fits 80 columns and no cell is split over two lines
    lines = result.stdout.splitlines()
    assert max(len(line) for line in lines) <= 80
    for model in ("single", "improved", "exact"):
        for axis in "xy":
            row = next(line for line in lines if f"{model} max error {axis}" in line)
            cells = 2 if model == "exact" else 4  # "742 (49.44%)" per drag law
            assert len(row.split()) == 4 + cells + (2 if model == "improved" else 1)
    assert summary["paper"]["p2"] == -0.0451
    assert summary["paper"]["max_error_m"]["improved"] == {"x": 39.77, "y": 41.03}
    assert summary["paper"]["max_error_percent_of_length"]["improved"] == {"x": 2.65,
                                                                          "y": 2.74}
    assert "| p2 (eq. 11) |" in (out / "report.md").read_text()
    laws = summary["drag_laws"]
    assert set(laws) == {"normal", "full"}
    for block in laws.values():
        assert {"p2", "p1E", "theta_E_deg", "improved_max_error_m",
                "single_max_error_percent", "simple_max_error_percent"} <= set(block)
    assert laws["full"]["p2"] == pytest.approx(-0.0441, abs=1e-4)
    assert laws["normal"]["p2"] == pytest.approx(summary["p2"])
    assert "## The case study under both drag laws" in (out / "report.md").read_text()
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    for model in ("single", "improved", "exact", "multi"):
        assert f"{model}_tip_behind_m" in header


def test_reproduce_rejects_short_duration(tmp_path):
    result = CliRunner().invoke(app, ["reproduce", "--out", str(tmp_path / "x"),
                                      "--duration", "20"])
    assert result.exit_code == 2
    assert "duration" in result.stderr and not (tmp_path / "x").exists()


def test_reproduce_on_a_users_own_case_leaves_the_paper_out(tmp_path):
    """The paper's Table 1 column describes another payload: on a user's own case it
    appears neither in the terminal, nor in summary.json, nor in report.md."""
    path = tmp_path / "own.toml"
    path.write_text("[payload]\nmass = 150.0\n")
    out = tmp_path / "own"
    result = CliRunner().invoke(app, ["reproduce", str(path), "--out", str(out),
                                      "--duration", "60", "--no-sensitivity"])
    assert result.exit_code == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["paper_case"] is False and "paper" not in summary
    report = (out / "report.md").read_text()
    assert "paper |" not in report and "-0.0451" not in report and "39.77" not in report
    assert "paper" not in result.stdout.splitlines()[2]  # the table's header row
    assert "not the paper's Table 1 case" in result.stdout
    assert "-0.0451" not in result.stdout


def test_the_paper_case_ignores_element_count_drag_law_and_duration():
    from towcable.studies.case_study import is_paper_case

    base = tc.builtin_case()
    assert is_paper_case(base)
    assert is_paper_case(base.updated({"cable": {"elements": 20},
                                       "multilink": {"drag_magnitude": "full"},
                                       "maneuver": {"duration": 60.0}}))
    assert not is_paper_case(base.updated({"tow": {"speed": 50.0}}))
    assert not is_paper_case(base.updated({"maneuver": {"aircraft_acceleration": []}}))
