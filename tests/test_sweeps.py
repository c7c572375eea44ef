"""Sweeps on Dask: parallel equals serial, a killed sweep resumes, failures are rows."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import pytest
from typer.testing import CliRunner

import towcable as tc
from towcable.cli import app
from towcable.sweeps.design import SweepSettings, samples
from towcable.sweeps.engine import run_sweep
from towcable.sweeps.tasks import run_sample

GRID = """
[cable]
elements = 6
[maneuver]
duration = 60.0
aircraft_acceleration = [[10.0, 30.0, 0.5]]
[sweep]
run = "{run}"
model = "multi"
batch = {batch}
[sweep.grid]
"tow.speed" = [35.0, 45.0, 55.0]
"payload.mass" = [150.0, 250.0]
[sweep.random]
samples = {samples}
seed = 11
"payload.drag_coefficient" = {{ distribution = "normal", mean = 0.47, std = 0.05 }}
"""


def write(tmp_path, name="sweep.toml", run="equilibrium", batch=2, samples_=2, extra=""):
    path = tmp_path / name
    path.write_text(GRID.format(run=run, batch=batch, samples=samples_) + extra)
    return path


def test_dask_equals_a_serial_loop_exactly(tmp_path):
    path = write(tmp_path, run="simulate")
    parallel = run_sweep(path, tmp_path / "dask", workers=2)  # a 2-worker LocalCluster
    serial = run_sweep(path, tmp_path / "serial", workers=1)
    assert len(parallel.rows) == 12 and parallel.failed == 0
    strip = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in serial.rows]
    assert [{k: v for k, v in r.items() if k != "wall_time_s"} for r in parallel.rows] == strip
    import pyarrow.parquet as pq

    table = pq.read_table(tmp_path / "dask" / "results.parquet").to_pydict()
    assert table["sample_id"] == list(range(12))
    assert {"tow.speed", "payload.mass", "payload.drag_coefficient", "final_tip_behind_m",
            "max_top_tension_N", "success", "message"} <= set(table)
    header = (tmp_path / "dask" / "results.csv").read_text().splitlines()[0].split(",")
    assert header == list(table)
    # A loop over the same samples, written out here, gives the same figures.
    from towcable.case.case import builtin_case
    from towcable.sweeps.design import load_sweep, sample_case

    base, settings, _ = load_sweep(path)
    for i, sample in enumerate(samples(settings)):
        row = run_sample(i, sample_case(base, sample, i).model_dump(mode="json"),
                         "simulate", "multi")
        assert row["final_tip_below_m"] == table["final_tip_below_m"][i]
    del builtin_case


def test_a_killed_sweep_resumes_with_every_sample_once(tmp_path):
    """SIGKILL from the progress hook once four batches are journaled (deterministic on
    a loaded machine: no polling race), then the same command finishes the rest."""
    path = write(tmp_path, run="simulate", batch=1, samples_=5)  # 30 samples
    out = tmp_path / "out"
    script = ("import os, signal\nfrom towcable.sweeps.engine import run_sweep\n"
              "def hook(done, total):\n"
              "    if done >= 4:\n"
              "        os.kill(os.getpid(), signal.SIGKILL)\n"
              f"run_sweep({str(path)!r}, {str(out)!r}, workers=1, progress=hook)\n")
    proc = subprocess.run([sys.executable, "-c", script], timeout=300)
    assert proc.returncode == -signal.SIGKILL
    journal = out / "journal.jsonl"
    done_before = len({json.loads(line)["sample_id"]
                       for line in journal.read_text().splitlines() if line.endswith("}")})
    assert done_before == 4 and not (out / "results.parquet").exists()
    outcome = run_sweep(path, out, workers=1)
    assert outcome.computed == 30 - done_before
    ids = [json.loads(line)["sample_id"] for line in journal.read_text().splitlines()
           if line.endswith("}")]
    assert sorted(ids) == list(range(30))  # each exactly once
    assert [r["sample_id"] for r in outcome.rows] == list(range(30))


def test_a_failing_sample_is_a_row_and_the_sweep_goes_on(tmp_path):
    path = tmp_path / "match.toml"
    path.write_text("[cable]\nelements = 6\n[maneuver]\nduration = 40.0\n"
                    "aircraft_acceleration = [[5.0, 15.0, 0.5]]\n"
                    "[sweep]\nrun = \"match\"\n[sweep.grid]\n"
                    "\"payload.drag_coefficient\" = [0.47, 0.0]\n")
    outcome = run_sweep(path, tmp_path / "out", workers=1)
    good, bad = outcome.rows
    assert good["success"] and -0.05 < good["p2"] < 0
    assert not bad["success"] and "payload drag" in bad["message"]


def test_random_design_is_reproducible_from_the_seed():
    def design(seed, method):
        return samples(SweepSettings.model_validate({"random": {
            "samples": 50, "seed": seed, "method": method,
            "payload.mass": {"distribution": "uniform", "low": 100.0, "high": 300.0}}}))

    for method in ("lhs", "random"):
        assert design(3, method) == design(3, method)
        assert design(3, method) != design(4, method)
    lhs = sorted(s["payload.mass"] for s in design(3, "lhs"))
    bins = [int((m - 100.0) / 4.0) for m in lhs]  # one sample per stratum of 4 kg
    assert bins == list(range(50))


def test_bad_sweeps_are_refused_before_any_work(tmp_path):
    runner = CliRunner()
    cases = {
        "unknown": ('"tow.sped" = [45.0]', "sample 0: unknown key 'tow.sped'"),
        "invalid": ('"cable.length" = [1500.0, -3.0]', "cable.length = -3.0"),
    }
    for name, (line, message) in cases.items():
        path = tmp_path / f"{name}.toml"
        path.write_text(GRID.format(run="equilibrium", batch=2, samples=2).replace(
            '"payload.mass" = [150.0, 250.0]', line))
        result = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / name)])
        assert result.exit_code == 2 and message in result.stderr, result.stderr
        assert not (tmp_path / name).exists()
    path = write(tmp_path)
    assert runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "a"),
                               "--workers", "1"]).exit_code == 0
    changed = write(tmp_path, "changed.toml", batch=3)
    result = runner.invoke(app, ["sweep", str(changed), "--out", str(tmp_path / "a"),
                                 "--workers", "1"])
    assert result.exit_code == 2 and "sweep.batch" in result.stderr
    result = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "b"),
                                 "--scheduler", "tcp://127.0.0.1:9"])
    assert result.exit_code == 2 and "cannot reach a Dask scheduler" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_match_sweep_on_a_circle_matches_the_orbits(tmp_path):
    """``run = "match"`` on a circle base case sweeps the orbit matching: its columns are
    the turn-matched pendulum's parameters and the orbit, each row what orbit_match
    gives for that sample."""
    from towcable.matching.orbit import orbit_match
    from towcable.sweeps.tasks import ORBIT_MATCH_FIGURES

    path = tmp_path / "orbits.toml"
    path.write_text('[tow]\npath = "circle"\nturn_radius = 2000.0\n[cable]\nelements = 6\n'
                    '[sweep]\nrun = "match"\n[sweep.grid]\n'
                    '"tow.turn_radius" = [1000.0, 4000.0]\n')
    outcome = run_sweep(path, tmp_path / "out", workers=1)
    assert outcome.figures == ORBIT_MATCH_FIGURES
    for row in outcome.rows:
        assert row["success"], row["message"]
        case = tc.Case().updated({"tow": {"path": "circle",
                                          "turn_radius": row["tow.turn_radius"]},
                                  "cable": {"elements": 6}})
        match = orbit_match(case)
        assert row["turn_drag_fraction"] == pytest.approx(
            match.parameters.turn_drag_fraction, rel=1e-12)
        assert row["p2"] == pytest.approx(match.parameters.p2, rel=1e-12)
