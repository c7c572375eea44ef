"""Cable modes against closed forms: the discrete hanging chain in still air, and a heavy
payload on a light cable (pendulum and taut string)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from towcable.control.modes import cable_modes

from .conftest import case_with


def hanging_chain_frequencies(n, length, w, m_p, g, ea):
    """Transverse small oscillations of the vertical lumped chain, written out here:
    m_j x_j'' = T_{j-1} (x_{j-1} - x_j) / l_{j-1} - T_j (x_j - x_{j+1}) / l_j [rad/s]."""
    element = length / n
    mass = np.full(n, w * element)
    mass[-1] = 0.5 * w * element + m_p
    tension = np.array([g * mass[k:].sum() for k in range(n)])  # element k: nodes k+1..n
    stretched = element * (1 + tension / ea)
    stiffness = np.zeros((n, n))
    for k in range(n):  # element k joins node k (aircraft for k = 0) and node k + 1
        s = tension[k] / stretched[k]
        lower = k  # index of node k + 1
        stiffness[lower, lower] += s
        if k > 0:
            stiffness[k - 1, k - 1] += s
            stiffness[k - 1, lower] -= s
            stiffness[lower, k - 1] -= s
    omega2 = np.linalg.eigvals(np.diag(1 / mass) @ stiffness)
    return np.sort(np.sqrt(np.real(omega2)))


def test_still_air_transverse_modes_are_the_hanging_chain_exactly():
    n = 12
    case = case_with(environment={"air_density": 0.0}, cable={"elements": n},
                     maneuver={"aircraft_acceleration": []})
    modes, _ = cable_modes(case)
    c = case.cable
    expected = hanging_chain_frequencies(n, c.length, c.mass_per_length, case.payload.mass,
                                         case.environment.gravity, c.axial_stiffness)
    transverse = sorted(2 * math.pi * m.frequency_hz for m in modes
                        if m.kind in ("swing", "transverse"))
    assert len(transverse) == n
    np.testing.assert_allclose(transverse, expected, rtol=1e-6)
    assert all(m.damping_ratio < 1e-9 for m in modes if m.kind != "axial")  # no air
    assert all(m.axial_fraction < 1e-9 for m in modes if m.kind != "axial")
    assert modes[0].kind == "swing"


def test_heavy_payload_light_cable_pendulum_and_string():
    n, m_p = 200, 1.0e5  # the cable weighs 14 kg: m_p / (w L) = 7000
    case = case_with(environment={"air_density": 0.0}, payload={"mass": m_p},
                     cable={"elements": n, "youngs_modulus": 1.2e14},  # strain 0.26 %
                     maneuver={"aircraft_acceleration": []})
    modes, lm = cable_modes(case)
    g, w = case.environment.gravity, case.cable.mass_per_length
    length = lm.operating_point.tip_below  # stretched
    tension = m_p * g
    w = w * case.cable.length / length  # mass per stretched length
    swing = next(m for m in modes if m.kind == "swing")
    assert 2 * math.pi * swing.frequency_hz == pytest.approx(math.sqrt(g / length), rel=1e-3)
    strings = sorted(2 * math.pi * m.frequency_hz for m in modes if m.kind == "transverse")
    for k in (1, 2, 3):
        assert strings[k - 1] == pytest.approx(k * math.pi * math.sqrt(tension / w) / length,
                                               rel=1e-3)


def test_the_calibrated_swing_is_within_ten_percent_of_the_cables(full_calibration,
                                                                   tmp_path):
    """docs/control.md: the calibration moves the simple model's slowest pole to within
    10 % of the cable's (measured -0.04519 against -0.04846 1/s: 6.7 %), where the
    improved model's is 26 % off; modes --calibration reports the same."""
    import json

    from typer.testing import CliRunner

    import towcable as tc
    from towcable.cli import app
    from towcable.control.linearize import linearize
    from towcable.control.modes import cable_modes, simple_swing

    case = tc.builtin_case()
    found, _ = cable_modes(case)
    cable = next(m for m in found if m.kind == "swing").eigenvalue.real
    calibrated = simple_swing(linearize(case, "improved", calibration=full_calibration))
    improved = simple_swing(linearize(case, "improved"))
    assert abs(calibrated["eigenvalue"][0] / cable - 1.0) < 0.1
    assert abs(improved["eigenvalue"][0] / cable - 1.0) > 0.2
    assert calibrated["eigenvalue"][0] == pytest.approx(-0.0452, abs=5e-5)
    path = tmp_path / "cal.json"
    path.write_text(full_calibration.to_json())
    result = CliRunner().invoke(app, ["modes", "--json", "--calibration", str(path)])
    assert result.exit_code == 0, result.stderr
    shown = json.loads(result.stdout)["swing_comparison"]
    assert shown["calibrated"]["eigenvalue"] == calibrated["eigenvalue"]
    assert shown["multi"]["time_constant_s"] == pytest.approx(-1.0 / cable)
