"""The command line: end to end on the built-in case and a case file; every bad input."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from towcable.cli import app
from towcable.simulation.result import MANIFEST, write_outputs

runner = CliRunner()


def invoke(*args: str):
    return runner.invoke(app, list(args))


def test_params_round_trips(tmp_path):
    result = invoke("params")
    assert result.exit_code == 0
    path = tmp_path / "case.toml"
    path.write_text(result.stdout)
    again = invoke("equilibrium", str(path), "--model", "single", "--json")
    assert again.exit_code == 0, again.stderr
    data = json.loads(again.stdout)
    assert set(data) == {"model", "speed_m_s", "theta_deg", "tip_behind_m", "tip_below_m",
                         "chord_length_m"}
    assert data["theta_deg"] == pytest.approx(12.147, abs=1e-3)


def test_the_default_model_is_the_multi_link_truth(tmp_path):
    """simulate and equilibrium default to the model a user should trust."""
    data = json.loads(invoke("equilibrium", "--json").stdout)
    assert data["model"] == "multi" and data["theta_deg"] == pytest.approx(46.35, abs=0.01)
    result = invoke("simulate", "--no-plot", "--rtol", "1e-5",
                    "--output-interval", "2.0", "--out", str(tmp_path / "r"))
    assert result.exit_code == 0, result.stderr
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["model"] == "multi"
    with (tmp_path / "r" / "timeseries.csv").open() as handle:
        times = [float(row["t_s"]) for row in csv.DictReader(handle)]
    assert times[:3] == [0.0, 2.0, 4.0] and times[-1] == 300.0
    for option, value, words in (("--rtol", "0", "--rtol = 0.0: Input should be greater"),
                                 ("--output-interval", "-1", "--output-interval = -1.0"),
                                 ("--output-interval", "900", "at most the maneuver's")):
        bad = invoke("simulate", "--no-plot", option, value, "--out", str(tmp_path / "b"))
        assert bad.exit_code == 2 and words in bad.stderr, bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1 and not (tmp_path / "b").exists()


def test_a_second_run_leaves_only_its_own_files(tmp_path):
    """simulate with its figure, then --no-plot into the same folder: the first run's
    PNG goes, the user's own file stays."""
    out = tmp_path / "run"
    assert invoke("simulate", "--model", "single", "--out", str(out)).exit_code == 0
    (out / "notes.txt").write_text("mine")
    assert (out / "tip_trajectory.png").exists()
    assert invoke("simulate", "--model", "single", "--no-plot", "--out",
                  str(out)).exit_code == 0
    assert {p.name for p in out.iterdir()} == {"timeseries.csv", "summary.json",
                                              "notes.txt", MANIFEST}
    assert (out / "notes.txt").read_text() == "mine"


def test_equilibrium_speed_option():
    data = json.loads(invoke("equilibrium", "--speed", "60", "--json").stdout)
    assert data["speed_m_s"] == 60.0
    assert data["theta_deg"] > 12.15  # faster tow, more drag, larger angle


@pytest.mark.parametrize("speed", [20.0, 45.0, 60.0, 85.0])
def test_equilibrium_json_is_eq7_as_printed(speed):
    """``towcable equilibrium --model single --json`` against eq. 7 as printed, 1e-9."""
    from .test_single_link import eq7_as_printed

    data = json.loads(invoke("equilibrium", "--model", "single", "--speed", str(speed),
                             "--json").stdout)
    theta = eq7_as_printed(speed)
    assert math.radians(data["theta_deg"]) == pytest.approx(theta, rel=1e-9)
    assert data["tip_behind_m"] == pytest.approx(1500.0 * math.sin(theta), rel=1e-9)
    assert data["tip_below_m"] == pytest.approx(1500.0 * math.cos(theta), rel=1e-9)


def test_simulate_writes_files(tmp_path):
    out = tmp_path / "run"
    result = invoke("simulate", "--model", "single", "--out", str(out))
    assert result.exit_code == 0, result.stderr
    assert {p.name for p in out.iterdir() if p.name != MANIFEST} == {
       "timeseries.csv", "summary.json",
                                              "tip_trajectory.png"}
    with (out / "timeseries.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    required = {"t_s", "tip_behind_m", "tip_below_m", "theta_deg", "cable_length_m",
                "speed_m_s", "aircraft_acceleration_m_s2", "reel_acceleration_m_s2"}
    assert required <= set(rows[0])
    assert float(rows[-1]["t_s"]) == 300.0
    assert float(rows[-1]["speed_m_s"]) == pytest.approx(55.0)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True
    assert summary["final_tip_behind_m"] == pytest.approx(float(rows[-1]["tip_behind_m"]))


def test_simulate_no_plot_writes_no_figure_and_never_imports_matplotlib(tmp_path):
    """--no-plot is the scripted, fast-start path: CSV and JSON only, and (checked in a
    new process) matplotlib is never imported."""
    out = tmp_path / "run"
    code = ("import sys; from towcable.cli import main; sys.argv = ['towcable', "
            f"'simulate', '--no-plot', '--out', {str(out)!r}]\n"
            "try:\n    main()\nexcept SystemExit as exc:\n    assert exc.code == 0\n"
            "assert 'matplotlib' not in sys.modules, 'matplotlib was imported'")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert {p.name for p in out.iterdir() if p.name != MANIFEST} == {
       "timeseries.csv", "summary.json"}


def test_help_and_bad_options_import_no_numerical_layer():
    """``--help`` and a usage error answer before numpy, numba, scipy or matplotlib are
    imported (checked in a new process): each command imports what it uses in its body.
    (pydantic may come: typer's own parameter adapters import it.)"""
    code = ("import sys; from towcable.cli import main\n"
            "for argv in (['--help'], ['simulate', '--help'], ['simulate', '--bogus']):\n"
            "    sys.argv = ['towcable', *argv]\n"
            "    try:\n        main()\n    except SystemExit:\n        pass\n"
            "heavy = [m for m in ('numpy', 'numba', 'matplotlib', 'scipy')\n"
            "         if m in sys.modules]\n"
            "assert not heavy, heavy")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "error: No such option: --bogus" in proc.stderr


def test_simulate_case_file(tmp_path):
    case = tmp_path / "short.toml"
    case.write_text("[tow]\nspeed = 50.0\n[maneuver]\nduration = 40.0\n"
                    "aircraft_acceleration = [[5.0, 10.0, -1.0]]\n"
                    "reel_acceleration = [[0.0, 4.0, 0.5], [4.0, 8.0, -0.5]]\n")
    out = tmp_path / "out"
    result = invoke("simulate", str(case), "--out", str(out))
    assert result.exit_code == 0, result.stderr
    with (out / "timeseries.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert float(rows[-1]["speed_m_s"]) == pytest.approx(45.0)
    assert float(rows[-1]["cable_length_m"]) == pytest.approx(1508.0)


BAD_CASES = [
    ("", "[payload]\nmass = 0\n", "payload.mass"),
    ("", "[payload]\nmass = -200.0\n", "payload.mass"),
    ("", "[cable]\nlength = 0.0\n", "cable.length"),
    ("", "[cable]\nelements = 0\n", "cable.elements"),
    ("", "[cable]\ndensity = -1.0\n", "cable.density"),
    ("", "[cable]\nnormal_drag_coefficient = -0.1\n", "cable.normal_drag_coefficient"),
    ("", "[payload]\ndrag_coefficient = -0.47\n", "payload.drag_coefficient"),
    ("", "[tow]\nspeed = 0.0\n", "tow.speed"),
    ("", "[tow]\nspeed = -45.0\n", "tow.speed"),
    ("", "[payload]\nmass = nan\n", "payload.mass"),
    ("", "[cable]\nlength = inf\n", "cable.length"),
    ("", "[payload]\nmass = \"heavy\"\n", "payload.mass"),
    ("", "[cable]\nelements = 9.5\n", "cable.elements"),
    ("", "[payload]\nmass = true\n", "payload.mass"),
    ("", "[payloads]\nmass = 1.0\n", "payloads"),
    ("", "[payload]\nmas = 1.0\n", "payload.mas"),
    ("", "[payload\nmass = 1.0\n", "invalid TOML"),
    ("", "[maneuver]\naircraft_acceleration = [[30.0, 10.0, 0.5]]\n", "reversed"),
    ("", "[maneuver]\naircraft_acceleration = [[0.0, 20.0, 0.5], [10.0, 30.0, 0.1]]\n",
     "overlap"),
    ("", "[maneuver]\naircraft_acceleration = [[0.0, 100.0, -1.0]]\n", "speed"),
    ("", "[maneuver]\nreel_acceleration = [[0.0, 60.0, -1.0]]\n", "cable length"),
    ("", "[maneuver]\naircraft_acceleration = 0.5\n", "maneuver.aircraft_acceleration"),
    ("", "[maneuver]\naircraft_acceleration = [[0.0, 400.0, 0.1]]\n", "duration"),
]


@pytest.mark.parametrize("prefix, text, key", BAD_CASES)
def test_bad_case_file(tmp_path, prefix, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(prefix + text)
    out = tmp_path / "out"
    for command in (["equilibrium", str(path)], ["simulate", str(path), "--out", str(out)]):
        result = invoke(*command)
        assert result.exit_code == 2
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1, result.stderr
        assert lines[0].startswith("error: ")
        assert key in lines[0]
        assert "Traceback" not in result.output
    assert not out.exists()


def test_missing_and_unreadable_files(tmp_path):
    result = invoke("equilibrium", str(tmp_path / "nope.toml"))
    assert result.exit_code == 2 and "not found" in result.stderr
    result = invoke("equilibrium", str(tmp_path))  # a folder is not a readable file
    assert result.exit_code == 2 and "cannot read" in result.stderr
    result = invoke("equilibrium", "--speed", "-3")
    assert result.exit_code == 2 and "tow.speed" in result.stderr


def test_missing_csv(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text('[maneuver]\naircraft_acceleration = "missing.csv"\n')
    result = invoke("simulate", str(path), "--out", str(tmp_path / "o"))
    assert result.exit_code == 2 and "missing.csv" in result.stderr


def test_output_folder_never_half_written(tmp_path):
    target = tmp_path / "out"
    target.mkdir()
    (target / "keep.txt").write_text("old")

    def broken(path):
        raise OSError("disk full")

    with pytest.raises(OSError):
        write_outputs(target, {"a.csv": "new", "b.png": broken})
    assert sorted(p.name for p in target.iterdir()) == ["keep.txt"]
    assert not any(p.name.startswith(".out.") for p in tmp_path.iterdir())
    fresh = tmp_path / "fresh"
    with pytest.raises(OSError):
        write_outputs(fresh, {"a.csv": "new", "b.png": broken})
    assert not fresh.exists()


def test_real_entry_point_has_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[cable]\nelements = -2\n")
    proc = subprocess.run([sys.executable, "-m", "towcable.cli", "equilibrium", str(path)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "cable.elements" in proc.stderr
    assert "Traceback" not in proc.stderr


def _commands():
    import typer.main

    group = typer.main.get_command(app)
    found = []
    for name, command in group.commands.items():  # type: ignore[attr-defined]
        if hasattr(command, "commands"):
            found += [((name, sub), c) for sub, c in command.commands.items()]
        else:
            found.append(((name,), command))
    return found


@pytest.mark.parametrize("path, command", _commands(), ids=lambda v: " ".join(v)
                         if isinstance(v, tuple) else "")
def test_help_shows_every_unit_and_section_name(path, command):
    """Every bracketed unit or section name in a command's help ("[m/s]", "[plan]")
    reaches its --help as written (rich markup used to swallow them)."""
    import re

    texts = [command.help or ""] + [getattr(p, "help", None) or "" for p in command.params]
    brackets = {b for t in texts for b in re.findall(r"\[[^\]\s][^\]]*\]", t)}
    def flat(text: str) -> str:  # click wraps lines, also after a hyphen
        return re.sub(r"-\s+", "-", " ".join(text.split()))

    rendered = flat(invoke(*path, "--help").stdout)
    missing = [b for b in brackets if flat(b) not in rendered]
    assert not missing, missing


def test_help_names_the_units_users_look_for():
    assert "tow speed [m/s]" in " ".join(invoke("equilibrium", "--help").stdout.split())
    assert "[plan] section" in " ".join(invoke("plan", "--help").stdout.split())
    assert "[m/s]" in invoke("modes", "--help").stdout


def test_the_version_is_the_installed_one_and_the_changelogs():
    """``towcable --version`` and ``towcable.__version__`` read the installed metadata,
    which is pyproject.toml's version, the changelog's newest release."""
    import re
    import tomllib
    from importlib.metadata import version
    from pathlib import Path

    import towcable

    root = Path(__file__).resolve().parent.parent
    declared = tomllib.loads((root / "pyproject.toml").read_text())["project"]["version"]
    newest = re.search(r"^## (\S+)", (root / "CHANGELOG.md").read_text(), re.M)
    assert newest is not None and newest.group(1) == declared == version("towcable")
    assert towcable.__version__ == declared
    result = CliRunner().invoke(app, ["--version"])
    assert result.exit_code == 0 and result.stdout.strip() == f"towcable {declared}"


def test_an_output_too_large_for_memory_is_refused_before_the_run(tmp_path):
    """``duration = 1e9`` s: the samples times the columns are weighed against the memory
    there is before anything runs (it used to hold 13 GB first): one line naming
    ``--output-interval``, nothing written, and fast."""
    import time

    path = tmp_path / "long.toml"
    path.write_text("[maneuver]\nduration = 1e9\n")
    out = tmp_path / "out"
    started = time.perf_counter()
    result = invoke("simulate", str(path), "--model", "improved", "--out", str(out))
    assert time.perf_counter() - started < 30
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "--output-interval" in lines[0] and "GiB" in lines[0]
    assert not out.exists()
