"""An FMU of a simple model with the tow aircraft ([aircraft]): inputs thrust command and
reel acceleration, flown by FMPy against the aircraft plant integrated here by scipy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from typer.testing import CliRunner

from towcable.cli import app
from towcable.control.aircraft_tow import AircraftTow
from towcable.output.fmu import export_fmu

from .conftest import case_with

fmpy = pytest.importorskip("fmpy", reason="FMU tests need FMPy (pip install 'towcable[fmu]')")


@pytest.mark.parametrize("name", ["single", "improved"])
def test_the_fmu_with_the_aircraft_flies_the_plants_thrust_step(tmp_path, name):
    """FMPy validates the export; its inputs are `thrust_command` [N] (starting at the
    trim) and `reel_acceleration`, its states gain `thrust`; it rests at the trim, and
    after a 500 N thrust step at 10 s its speed follows the plant (towcable's
    AircraftTow, integrated here at rtol 1e-11) within 6e-6 m/s on Model Exchange
    (CVode at 1e-8; measured 4e-7 single, 1.9e-6 improved) and 1.2e-8 m/s on
    Co-Simulation (RK4 at 0.01 s; measured 3e-10, 3.7e-9) over 110 s, while the aircraft
    gains 12 m/s."""
    from fmpy.validation import validate_fmu

    case = case_with(aircraft={})
    path = export_fmu(case, name, tmp_path / f"{name}.fmu").path
    assert validate_fmu(str(path)) == []
    variables = {v.name: v for v in fmpy.read_model_description(str(path)).modelVariables}
    tow = AircraftTow(case, name)
    trim = tow.dynamics.trim
    assert variables["thrust_command"].causality == "input"
    assert float(variables["thrust_command"].start) == pytest.approx(trim, rel=1e-9)
    assert float(variables["thrust"].start) == pytest.approx(trim, rel=1e-9)
    assert variables["aircraft_mass"].causality == "parameter"
    table = np.array([(0.0, trim, 0.0), (10.0, trim, 0.0), (10.0, trim + 500.0, 0.0),
                      (120.0, trim + 500.0, 0.0)],
                     dtype=[("time", float), ("thrust_command", float),
                            ("reel_acceleration", float)])
    before = solve_ivp(lambda _t, z: tow.rates(z, trim, 0.0), (0.0, 10.0),
                       tow.initial_state(), method="LSODA", rtol=1e-11, atol=1e-11)
    after = solve_ivp(lambda _t, z: tow.rates(z, trim + 500.0, 0.0), (10.0, 120.0),
                      before.y[:, -1], method="LSODA", rtol=1e-11, atol=1e-11,
                      dense_output=True)
    for kind, tolerance in (("ModelExchange", 6e-6), ("CoSimulation", 1.2e-8)):
        run = fmpy.simulate_fmu(str(path), fmi_type=kind, stop_time=120.0, input=table,
                                output=["speed", "thrust"], output_interval=1.0,
                                relative_tolerance=1e-8)
        t = run["time"]
        assert np.max(np.abs(run["speed"][t < 9.5] - case.tow.speed)) < 1e-9, kind
        late = t > 10.5
        assert np.max(np.abs(run["speed"][late] - after.sol(t[late])[0])) < tolerance, kind
    assert after.y[0, -1] - case.tow.speed == pytest.approx(12.2, abs=0.4)


def test_the_reduced_cable_is_not_exported_with_the_aircraft(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text("[aircraft]\n")
    done = CliRunner().invoke(app, ["export", "fmu", str(case), "--model", "reduced",
                                    "--reduce", "8", "--out", str(tmp_path / "m.fmu")])
    assert done.exit_code == 2
    assert "exports the cable without the aircraft" in " ".join(done.stderr.split())
    assert not (tmp_path / "m.fmu").exists()
