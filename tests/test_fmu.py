"""FMU export: FMPy validates and simulates every exported model against towcable's own
run, a plain C program (no Python) runs the binary, directional derivatives equal central
differences, state get/set round-trips bit for bit, bad input is one line."""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import towcable as tc
from towcable.cli import app
from towcable.output.fmu import export_fmu, fmi_headers

fmpy = pytest.importorskip("fmpy", reason="FMU tests need FMPy (pip install 'towcable[fmu]')")

#: The case study's maneuver as FMPy's input table (a repeated time marks a step).
CASE_STUDY_INPUT = np.array(
    [(0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (10.0, 0.5, 0.0), (30.0, 0.5, 0.0),
     (30.0, 0.0, 0.0), (300.0, 0.0, 0.0)],
    dtype=[("time", float), ("aircraft_acceleration", float), ("reel_acceleration", float)])


@pytest.fixture(scope="module")
def fmus(tmp_path_factory, full_calibration):
    folder = tmp_path_factory.mktemp("fmu")
    case = tc.builtin_case()
    return {
        "single": (export_fmu(case, "single", folder / "single.fmu").path, None),
        "improved": (export_fmu(case, "improved", folder / "improved.fmu").path, None),
        "calibrated": (export_fmu(case, "calibrated", folder / "calibrated.fmu",
                                  calibration=full_calibration).path, full_calibration),
    }


NAMES = ["single", "improved", "calibrated"]


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validates_every_export(fmus, name):
    from fmpy.validation import validate_fmu

    path, _ = fmus[name]
    assert validate_fmu(str(path)) == []
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
    assert {"modelDescription.xml", "sources/fmi2_wrapper.c", "sources/towcable_model.c",
            f"binaries/linux64/towcable_{name}.so"} <= names
    md = fmpy.read_model_description(str(path))
    assert md.modelExchange is not None and md.coSimulation is not None
    variables = {v.name: v for v in md.modelVariables}
    for output in ("tip_behind", "tip_below", "theta", "speed", "cable_length"):
        assert variables[output].causality == "output"
    for given in ("aircraft_acceleration", "reel_acceleration"):
        assert variables[given].causality == "input" and variables[given].unit == "m/s2"
    assert variables["payload_mass"].causality == "parameter"
    assert float(variables["payload_mass"].start) == 200.0
    if name == "improved":
        assert float(variables["p2"].start) == pytest.approx(-0.0260, abs=5e-5)


@pytest.mark.parametrize("name", NAMES)
def test_the_fmu_flies_the_case_study_as_towcable_does(fmus, name):
    """Model Exchange with CVode at rtol 1e-10 within 3e-5 m of `towcable simulate`'s tip,
    Co-Simulation at a 0.01 s communication step within 1.5e-5 m (measured: 1e-5 m and
    5e-6 m or less for every model)."""
    path, calibration = fmus[name]
    case = tc.builtin_case()
    reference = tc.run(case, "single" if name == "single" else "improved",
                       calibration=calibration,
                       options=tc.SimulationOptions(rtol=1e-11, atol=1e-11,
                                                    output_interval=0.5))
    for kind, options, bound in (
            ("ModelExchange", {"solver": "CVode", "relative_tolerance": 1e-10,
                               "output_interval": 0.5}, 3e-5),
            ("CoSimulation", {"output_interval": 0.01}, 1.5e-5)):
        result = fmpy.simulate_fmu(str(path), fmi_type=kind, stop_time=300.0,
                                   input=CASE_STUDY_INPUT,
                                   output=["tip_behind", "tip_below", "speed"], **options)
        behind = np.interp(reference.t, result["time"], result["tip_behind"])
        below = np.interp(reference.t, result["time"], result["tip_below"])
        assert np.max(np.abs(behind - reference.tip_behind)) < bound, kind
        assert np.max(np.abs(below - reference.tip_below)) < bound, kind
        assert result["speed"][-1] == pytest.approx(55.0, abs=1e-9)


C_HOST = r"""
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment e, fmi2String name, fmi2Status s,
                   fmi2String category, fmi2String message, ...) {
    (void)e; (void)name; (void)s; (void)category;
    va_list args; va_start(args, message); vfprintf(stderr, message, args); va_end(args);
}

#define LOAD(f) f##TYPE *f = (f##TYPE *)dlsym(lib, #f); if (!f) return 2;

int main(int argc, char **argv) {
    void *lib = dlopen(argv[1], RTLD_NOW);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2GetReal) LOAD(fmi2DoStep)
    LOAD(fmi2FreeInstance)
    fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
    fmi2Component c = fmi2Instantiate("host", fmi2CoSimulation, argv[2], "", &cb,
                                      fmi2False, fmi2False);
    if (!c) return 3;
    fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    fmi2ValueReference u1 = INPUT_VR, tip[2] = {TIP_VR, TIP_VR + 1};
    for (int k = 0; k < 30000; k++) {
        double t = 0.01 * k;
        double a = (t >= 10.0 - 1e-9 && t < 30.0 - 1e-9) ? 0.5 : 0.0;
        fmi2SetReal(c, &u1, 1, &a);
        if (fmi2DoStep(c, t, 0.01, fmi2True) != fmi2OK) return 4;
        if ((k + 1) % 1000 == 0) {
            double y[2];
            fmi2GetReal(c, tip, 2, y);
            printf("%.17g %.17g %.17g\n", 0.01 * (k + 1), y[0], y[1]);
        }
    }
    fmi2FreeInstance(c);
    return 0;
}
"""


def test_a_plain_c_program_runs_the_binary_and_prints_fmpys_tip(fmus, tmp_path):
    """No Python at run time: a C host dlopens the FMU's binary, runs 30 000
    Co-Simulation steps of 0.01 s through the case study and prints the tip every 10 s;
    it equals FMPy's Co-Simulation of the same FMU to round-off."""
    path, _ = fmus["improved"]
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc, "a C compiler is needed (the FMU export needs one too)"
    md = fmpy.read_model_description(str(path))
    refs = {v.name: v.valueReference for v in md.modelVariables}
    source = tmp_path / "host.c"
    source.write_text(C_HOST)
    host = tmp_path / "host"
    subprocess.run([cc, "-std=c99", f"-I{fmi_headers()}",
                    f"-DINPUT_VR={refs['aircraft_acceleration']}",
                    f"-DTIP_VR={refs['tip_behind']}", str(source), "-o", str(host), "-ldl"],
                   check=True)
    assert refs["tip_below"] == refs["tip_behind"] + 1
    unzipped = tmp_path / "unzipped"
    with zipfile.ZipFile(path) as archive:
        archive.extractall(unzipped)
    binary = unzipped / "binaries" / "linux64" / "towcable_improved.so"
    env = {"PATH": "/usr/bin:/bin"}  # no Python anywhere near it
    printed = subprocess.run([str(host), str(binary), md.guid], capture_output=True,
                             text=True, check=True, env=env).stdout.split()
    table = np.array(printed, dtype=float).reshape(-1, 3)
    assert table.shape == (30, 3)
    result = fmpy.simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=300.0,
                               input=CASE_STUDY_INPUT, output_interval=0.01,
                               output=["tip_behind", "tip_below"])
    for t, behind, below in table:
        k = int(np.argmin(np.abs(result["time"] - t)))
        assert behind == pytest.approx(result["tip_behind"][k], abs=1e-9)
        assert below == pytest.approx(result["tip_below"][k], abs=1e-9)


def _model(path: Path, tmp_path: Path):
    from fmpy.fmi2 import FMU2Model

    md = fmpy.read_model_description(str(path))
    unzipped = fmpy.extract(str(path), unzipdir=str(tmp_path / "me"))
    model = FMU2Model(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.modelExchange.modelIdentifier, instanceName="m")
    model.instantiate()
    model.setupExperiment(startTime=0.0)
    model.enterInitializationMode()
    model.exitInitializationMode()
    return md, model


def test_directional_derivatives_are_central_differences(fmus, tmp_path):
    """d(derivatives, tip)/d(states, inputs) from CasADi's Jacobian against central
    differences of the FMU's own derivatives and outputs, away from the steady tow."""
    path, _ = fmus["improved"]
    md, model = _model(path, tmp_path)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    states = [v.name for v in md.modelVariables if v.derivative is not None]
    states = [s.removeprefix("der(").removesuffix(")") for s in states]
    knowns = [refs[s] for s in states] + [refs["aircraft_acceleration"],
                                          refs["reel_acceleration"]]
    unknowns = [refs[f"der({s})"] for s in states] + [refs["tip_behind"], refs["tip_below"]]
    point = np.array(model.getReal(knowns)) + np.array([1.0, 0.05, 0.01, 20.0, 1.5, 0.3,
                                                        -0.2])
    model.setReal(knowns, list(point))
    for j, ref in enumerate(knowns):
        seed = [0.0] * len(knowns)
        seed[j] = 1.0
        exact = np.array(model.getDirectionalDerivative(unknowns, knowns, seed))
        h = 1e-6 * max(1.0, abs(point[j]))
        values = []
        for sign in (1.0, -1.0):
            model.setReal([ref], [point[j] + sign * h])
            values.append(np.array(model.getReal(unknowns)))
        model.setReal([ref], [point[j]])
        central = (values[0] - values[1]) / (2 * h)
        np.testing.assert_allclose(exact, central, rtol=1e-6, atol=1e-9)
    model.terminate()
    model.freeInstance()


def test_fmu_state_round_trips_bit_for_bit(fmus, tmp_path):
    path, _ = fmus["calibrated"]
    md, model = _model(path, tmp_path)
    refs = [v.valueReference for v in md.modelVariables if v.causality != "output"
            or v.derivative is None]
    model.setReal([0, 1], [47.25, 0.8123456789012345])
    saved = model.getFMUstate()
    before = model.getReal(refs)
    blob = model.serializeFMUstate(saved)
    model.setReal([0, 1], [60.0, 0.1])
    restored = model.deSerializeFMUstate(blob)
    model.setFMUstate(restored)
    assert model.getReal(refs) == before  # the same bits
    model.freeFMUstate(saved)
    model.freeFMUstate(restored)
    model.terminate()
    model.freeInstance()


@pytest.mark.parametrize("args, words", [
    (["--model", "multi"], "export moordyn"),
    (["--model", "exact"], "no equations of its own"),
    (["--model", "spline"], "must be one of single, improved"),
    (["--out", "{tmp}/model.zip"], "ends in .fmu"),
    (["--out", "{tmp}/afile/model.fmu"], "cannot write there"),
    (["{circle}"], "plane-only"),
])
def test_bad_exports_are_one_line_and_write_nothing(tmp_path, args, words):
    (tmp_path / "afile").write_text("a file, not a folder")
    circle = tmp_path / "circle.toml"
    circle.write_text('[tow]\npath = "circle"\nturn_radius = 2000.0\n'
                      "[maneuver]\naircraft_acceleration = []\n")
    argv = [a.format(tmp=tmp_path, circle=circle) for a in args]
    if not any(a.startswith("--out") for a in argv):
        argv += ["--out", str(tmp_path / "model.fmu")]
    before = sorted(p.name for p in tmp_path.iterdir())
    result = CliRunner().invoke(app, ["export", "fmu", *argv])
    assert result.exit_code == 2, result.stderr
    assert words in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_a_source_fmu_builds_with_fmpys_compile(tmp_path):
    """--sources-only needs no compiler; `fmpy compile` (cmake, warnings as errors)
    builds it."""
    import sys

    path = tmp_path / "source.fmu"
    result = CliRunner().invoke(app, ["export", "fmu", "--sources-only", "--out", str(path)])
    assert result.exit_code == 0, result.stderr
    with zipfile.ZipFile(path) as archive:
        assert not any(n.startswith("binaries/") for n in archive.namelist())
    subprocess.run([sys.executable, "-c", "import sys; from fmpy.cli import main; "
                    "sys.argv[0] = 'fmpy'; main()", "compile", "--warning-as-error",
                    str(path)], check=True, capture_output=True)
    run = fmpy.simulate_fmu(str(path), stop_time=20.0, output=["tip_behind"])
    assert run["tip_behind"][-1] == pytest.approx(
        tc.equilibrium(tc.builtin_case(), "improved").tip_behind, abs=1e-6)


def test_the_docs_fmpy_example_runs(tmp_path, monkeypatch):
    """docs/export.md's FMPy example, run as written."""
    text = (Path(__file__).parent.parent / "docs" / "export.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "docs/export.md has no python example"
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["export", "fmu", "--out", "towcable.fmu"])
    assert result.exit_code == 0, result.stderr
    namespace: dict[str, object] = {}
    exec(compile(blocks[0], "docs/export.md", "exec"), namespace)
    assert abs(float(namespace["error"])) < 1e-4  # type: ignore[arg-type]


def test_a_failing_compiler_is_one_line_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", shutil.which("false") or "/bin/false")
    result = CliRunner().invoke(app, ["export", "fmu", "--out", str(tmp_path / "m.fmu")])
    assert result.exit_code == 2 and "compiling the FMU failed" in result.stderr
    assert "--sources-only" in result.stderr and not list(tmp_path.iterdir())


def test_the_reduced_cable_exports_and_flies_as_its_linear_model(tmp_path):
    """`export fmu --model reduced --reduce 12`: FMPy validates it, and Model Exchange
    (CVode, rtol 1e-10) flies the case study's maneuver within 1e-6 m of the reduced
    model integrated by scipy (piece by piece between the input's steps)."""
    from fmpy.validation import validate_fmu
    from scipy.integrate import solve_ivp

    from towcable.api import linearize
    from towcable.control.reduction import reduce

    path = tmp_path / "reduced.fmu"
    done = CliRunner().invoke(app, ["export", "fmu", "--model", "reduced", "--reduce", "12",
                                    "--out", str(path)])
    assert done.exit_code == 0, done.output
    assert validate_fmu(str(path)) == []
    variables = {v.name: v for v in fmpy.read_model_description(str(path)).modelVariables}
    assert variables["balanced_1"].unit == "1" and variables["speed"].unit == "m/s"
    result = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", stop_time=300.0,
                               input=CASE_STUDY_INPUT, output=["tip_behind", "tip_below"],
                               solver="CVode", relative_tolerance=1e-10, output_interval=1.0)
    lm = reduce(linearize(tc.builtin_case(), "multi"), 12)
    x = lm.operating_point.state
    ys = []
    for start, end, u1 in ((0.0, 10.0, 0.0), (10.0, 30.0, 0.5), (30.0, 300.0, 0.0)):
        sol = solve_ivp(lambda _t, z, u1=u1: lm.nonlinear(z, np.array([u1, 0.0])),
                        (start, end), x, dense_output=True, rtol=1e-12, atol=1e-10,
                        method="DOP853")
        times = result["time"][(result["time"] >= start) & (result["time"] < end)]
        ys += [lm.output_map(sol.sol(t)) for t in times]
        x = sol.sol(end)
    ys.append(lm.output_map(x))
    ys = np.array(ys)
    assert np.max(np.abs(ys[:, 0] - result["tip_behind"])) < 1e-6
    assert np.max(np.abs(ys[:, 1] - result["tip_below"])) < 1e-6
    bad = CliRunner().invoke(app, ["export", "fmu", "--model", "reduced", "--out",
                                   str(tmp_path / "x.fmu")])
    assert bad.exit_code == 2 and "--reduce N" in bad.output
