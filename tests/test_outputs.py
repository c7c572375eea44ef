"""Pictures and hand-over formats: animation, NetCDF node histories, MoorDyn export."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

import towcable as tc
from towcable.cli import app
from towcable.output.animate import cable_animation, frame_indices

from .conftest import case_with

runner = CliRunner()
SHORT = {"duration": 60.0, "aircraft_acceleration": [[5.0, 15.0, 0.5]],
         "reel_acceleration": [[20.0, 30.0, 0.3], [30.0, 40.0, -0.3]]}


def test_frames_are_bounded_and_end_on_the_last_sample():
    assert frame_indices(10)[-1] == 9 and len(frame_indices(10)) == 10
    assert len(frame_indices(100_000)) <= 300 and frame_indices(100_000)[-1] == 99_999
    assert len(frame_indices(1000, every=7)) <= 300


def test_animation_file_has_the_frames_and_size(tmp_path):
    from PIL import Image

    case = case_with(maneuver=SHORT, cable={"elements": 6})
    run = tc.run(case, "multi", options=tc.SimulationOptions(store_nodes=True,
                                                             output_interval=0.5))
    path = tmp_path / "cable.gif"
    frames = cable_animation(run.t, run.nodes.behind, run.nodes.below, run["speed"],
                             run["cable_length"], path, every=2)
    assert frames == len(frame_indices(run.t.size, every=2))
    with Image.open(path) as image:
        assert image.n_frames == frames
        assert image.size == (512, 400)


def test_animate_command_from_a_case_and_from_a_run_folder(tmp_path):
    case_file = tmp_path / "case.toml"
    case_file.write_text("[cable]\nelements = 6\n[maneuver]\nduration = 40.0\n"
                         "aircraft_acceleration = [[5.0, 15.0, 0.5]]\n")
    result = runner.invoke(app, ["animate", str(case_file), "--out", str(tmp_path / "a.gif"),
                                 "--no-simple"])
    assert result.exit_code == 0, result.stderr
    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["simulate", str(case_file), "--model", "multi", "--nodes",
                                 "--format", "netcdf", "--out", str(run_dir)])
    assert result.exit_code == 0, result.stderr
    result = runner.invoke(app, ["animate", str(run_dir), "--out", str(tmp_path / "b.gif")])
    assert result.exit_code == 0, result.stderr
    plain = tmp_path / "plain"
    assert runner.invoke(app, ["simulate", str(case_file), "--model", "multi",
                               "--out", str(plain)]).exit_code == 0
    result = runner.invoke(app, ["animate", str(plain), "--out", str(tmp_path / "c.gif")])
    assert result.exit_code == 2 and "--nodes" in result.stderr
    assert not (tmp_path / "c.gif").exists()
    result = runner.invoke(app, ["animate", "--out", str(tmp_path / "d.avi")])
    assert result.exit_code == 2 and ".gif" in result.stderr
    blocker = tmp_path / "file"
    blocker.write_text("x")
    result = runner.invoke(app, ["animate", str(case_file), "--out",
                                 str(blocker / "e.gif"), "--no-simple"])
    assert result.exit_code == 2 and len(result.stderr.strip().splitlines()) == 1


def test_netcdf_round_trips_exactly_and_needs_no_towcable(tmp_path):
    from towcable.output.export import write_netcdf

    case = case_with(cable={"elements": 40}, maneuver={
        **SHORT, "reel_acceleration": [[20.0, 30.0, 1.0], [30.0, 40.0, -1.0]]})  # 100 m out
    run = tc.run(case, "multi", options=tc.SimulationOptions(store_nodes=True))
    assert run.success and np.nanmax(run["elements"]) > 40  # the reel re-meshed
    path = write_netcdf(run, case, tmp_path / "nodes.nc")
    script = (
        "import sys, json, xarray as xr\n"
        f"d = xr.open_dataset({str(path)!r})\n"
        "assert 'towcable' not in sys.modules\n"
        "print(json.dumps({'dims': dict(d.sizes), 'units': d['behind'].attrs['units'],"
        " 'tension_units': d['tension'].attrs['units'], 'compressed':"
        " bool(d['behind'].encoding.get('zlib')), 'case': json.loads(d.attrs['case'])"
        "['cable']['elements']}))\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True)
    info = json.loads(out.stdout)
    assert info["dims"]["time"] == run.t.size and info["units"] == "m"
    assert info["tension_units"] == "N" and info["compressed"] and info["case"] == 40
    import xarray as xr

    with xr.open_dataset(path) as data:
        np.testing.assert_array_equal(data["behind"].values, run.nodes.behind)
        np.testing.assert_array_equal(data["below"].values, run.nodes.below)
        np.testing.assert_array_equal(data["tension"].values, run.nodes.tension)
        np.testing.assert_array_equal(data["time"].values, run.t)
        np.testing.assert_allclose(data["tension"].values[:, 0], run["top_tension"],
                                   rtol=1e-12)


def test_netcdf_format_needs_nodes(tmp_path):
    result = runner.invoke(app, ["simulate", "--format", "netcdf", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "--nodes" in result.stderr
    result = runner.invoke(app, ["simulate", "--format", "hdf5", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2 and "csv or netcdf" in result.stderr
    assert not (tmp_path / "x").exists()


def test_moordyn_export_command(tmp_path):
    path = tmp_path / "md.txt"
    result = runner.invoke(app, ["export", "moordyn", "--out", str(path)])
    assert result.exit_code == 0, result.stderr
    text = path.read_text()
    assert text.splitlines()[1].startswith("# towcable export")
    assert "LINE TYPES" in text and "1 Coupled" in text
    assert "note: MoorDyn lumps drag at nodes" in result.stderr  # Table 1 uses midpoints


@pytest.mark.skipif(
    not __import__("towcable.output.crosscheck", fromlist=["x"]).moordyn_available(),
    reason="moordyn is not installed")
def test_moordyn_reads_the_export_and_matches_the_statics():
    from towcable.output.crosscheck import run_moordyn
    from towcable.output.export import moordyn_file

    case = case_with(multilink={"drag_evaluation": "nodes", "tangential_area": "perimeter"},
                     maneuver={"duration": 1.0, "aircraft_acceleration": []})
    md = run_moordyn(case, input_text=moordyn_file(case), output_interval=0.5)
    eq = tc.equilibrium(case, "multi")
    assert md.settle_drift < 1e-6
    assert abs(md.tip_behind[0] - eq.tip_behind) < 1e-7  # m; measured 1.5e-8
    assert abs(md.tip_below[0] - eq.tip_below) < 1e-7  # measured 1.6e-8


def _documented_keys():
    """The keys of docs/outputs.md's tables, as regular expressions."""
    import re
    from pathlib import Path

    text = (Path(__file__).parent.parent / "docs" / "outputs.md").read_text()
    patterns = []
    for cell in re.findall(r"`([^`]+)`", text):
        body = re.escape(cell).replace(r"\{j\}", r"\d+").replace(r"\*", r"[A-Za-z0-9_]+")
        patterns.append(re.compile(f"^{body}$"))
    return patterns


def test_every_output_key_is_in_the_table_of_output_keys(tmp_path):
    """docs/outputs.md is the one table of output keys: every key simulate, equilibrium
    (plane and orbit) and modes write stands in it, and the directions agree."""
    import csv
    import json

    from towcable.cli import app

    runner = CliRunner()
    patterns = _documented_keys()
    keys: set[str] = set()
    circle = tmp_path / "circle.toml"
    circle.write_text('[tow]\npath = "circle"\nturn_radius = 2000.0\n'
                      "[maneuver]\nduration = 20.0\n")
    short = tmp_path / "short.toml"
    short.write_text("[maneuver]\nduration = 20.0\nreel_acceleration = [[1.0, 3.0, 0.5]]\n")
    gusty = tmp_path / "gusty.toml"
    gusty.write_text('[tow]\naltitude = 3000.0\n[maneuver]\nduration = 20.0\n'
                     '[environment.turbulence]\nmodel = "dryden"\nintensity = "light"\n')
    for case in (short, circle, gusty):
        for model in ("single", "improved", "multi"):
            out = tmp_path / f"{case.stem}-{model}"
            result = runner.invoke(app, ["simulate", str(case), "--model", model, "--no-plot",
                                         "--out", str(out), *(["--nodes"] if model == "multi"
                                                              else [])])
            assert result.exit_code == 0, result.stderr
            keys |= set(json.loads((out / "summary.json").read_text())) - {"case"}
            with (out / "timeseries.csv").open() as handle:
                keys |= set(next(csv.reader(handle)))
            eq = runner.invoke(app, ["equilibrium", str(case), "--model", model, "--json"])
            keys |= set(json.loads(eq.stdout))
    for command in (["linearize", str(circle), "--model", "multi", "--json"],
                    ["modes", str(circle), "--json"]):
        keys |= set(json.loads(runner.invoke(app, command).stdout)) - {
            "A", "B", "C", "D", "states", "inputs", "outputs", "eigenvalues", "modes",
            "swing_comparison", "model", "cable_length_m"}
    design = tmp_path / "design.toml"
    design.write_text('[tow]\npath = "circle"\npayload_radius = 500.0\n'
                      '[cable]\nelements = 4\n')
    designed = json.loads(runner.invoke(app, ["equilibrium", str(design), "--json"]).stdout)
    keys |= set(designed) | set(designed["solutions"][0])
    modes = json.loads(runner.invoke(app, ["modes", "--json"]).stdout)
    keys |= set(modes["modes"][0]) - {"shape", "kind", "axial_fraction"}
    keys |= set(modes["swing_comparison"]["single"]) - {"theta_eigenvalues"}
    missing = sorted(k for k in keys if not any(p.match(k) for p in patterns))
    assert not missing, missing
    orbit = json.loads(runner.invoke(app, ["equilibrium", str(circle), "--json"]).stdout)
    # one direction convention: the last node is the payload, as tip_* say
    assert orbit["nodes_behind_m"][-1] == pytest.approx(orbit["tip_behind_m"], abs=1e-9)
    assert orbit["nodes_lateral_m"][-1] == pytest.approx(orbit["tip_lateral_m"], abs=1e-9)
    assert orbit["nodes_below_m"][-1] == pytest.approx(orbit["tip_below_m"], abs=1e-9)


def test_the_frames_docs_outputs_states():
    """docs/outputs.md's frames: heading from east, counter-clockwise, so a left turn
    (positive radius) heads north of east after t = 0; lateral positive to the right, so
    the payload trailing inside a left turn (its orbit radius below the aircraft's) has
    tip_lateral < 0: -227.9 m for Table 1 at R = 3000 m, as the docs print."""
    import math

    from towcable.case.path import flight_profile
    from towcable.statics.orbit import orbit_equilibrium

    circle = tc.builtin_case().updated({"tow": {"path": "circle", "turn_radius": 3000.0}})
    profile = flight_profile(circle)
    t = 10.0
    assert float(profile.heading(t)) == pytest.approx(45.0 * t / 3000.0, rel=1e-9)
    east, north = profile.air_track(np.array([t]))
    # a chord of the circle through the angle heading(t): to the north-east of the start
    assert north[0] > 0 and east[0] > 0
    assert math.hypot(east[0], north[0]) == pytest.approx(
        2 * 3000.0 * math.sin(45.0 * t / 3000.0 / 2), rel=1e-9)
    orbit = orbit_equilibrium(circle)
    assert abs(orbit.payload_radius) < 3000.0 and orbit.tip_lateral < 0.0
    assert orbit.tip_lateral == pytest.approx(-227.9, abs=0.05)
