"""Orbits in the turning frame: the linearisation against closed forms (a chain turned
in vacuum, the conical pendulum), the plane limit, and the stability verdicts against
the nonlinear 3-D time simulation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from towcable.api import linearize as any_linearize
from towcable.api import make_system
from towcable.case.constants import CableConstants
from towcable.control.linearize import linearize
from towcable.control.stability import orbit_stability
from towcable.control.turning import linearize_orbit
from towcable.kernels import multi_link_numpy
from towcable.kernels.multi_link_3d import rhs_3d
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.statics.orbit import orbit_branches, orbit_equilibrium

from .conftest import case_with
from .test_modes import hanging_chain_frequencies

STEADY = {"aircraft_acceleration": []}


def _circle(radius: float, speed: float = 45.0, **sections) -> object:
    tow = {"path": "circle", "turn_radius": radius, "speed": speed, **sections.pop("tow", {})}
    return case_with(tow=tow, maneuver={**STEADY, **sections.pop("maneuver", {})},
                     **sections)


@pytest.mark.parametrize(("evaluation", "magnitude"), [("midpoint", "normal"),
                                                       ("nodes", "full")])
def test_the_numpy_3d_right_hand_side_is_the_compiled_one(evaluation, magnitude):
    """The complex-step linearisation differentiates the numpy form; on a perturbed
    orbit, with reel, speed change, turn acceleration and wind, it equals the kernel."""
    case = _circle(800.0, cable={"elements": 7},
                   multilink={"drag_evaluation": evaluation, "drag_magnitude": magnitude})
    orbit = orbit_equilibrium(case)
    y = orbit.state() + np.random.default_rng(3).normal(scale=0.3, size=42)
    args = CableConstants.from_params(case).kernel_args()
    inputs = (orbit.unstrained, 0.4, 47.0, 0.2, 0.05, 0.002, 0.03, -0.02, 0.7)
    compiled = rhs_3d(y, *inputs, *args)
    plain = multi_link_numpy.rhs_3d(y, *inputs, *args)
    assert np.max(np.abs(plain - compiled)) <= 1e-13 * np.max(np.abs(compiled))


def test_a_chain_turned_in_vacuum_has_the_hanging_chains_frequencies_shifted():
    """No air: the chain whose top circles 1 m from the axis at Omega = 0.05 rad/s has
    turning-frame eigenvalues +-i |omega_k +- Omega|, omega_k the hanging chain's
    transverse frequencies, to 1e-6 relative (measured 2.0e-7: the top's 1 m circle)."""
    n, omega = 12, 0.05
    case = _circle(1.0, speed=omega * 1.0, environment={"air_density": 0.0},
                   cable={"elements": n})
    c = case.cable
    chain = hanging_chain_frequencies(n, c.length, c.mass_per_length, case.payload.mass,
                                      case.environment.gravity, c.axial_stiffness)
    expected = np.sort(np.concatenate([chain + omega, np.abs(chain - omega)]))
    lm = linearize_orbit(case, "multi")
    values = np.linalg.eigvals(lm.A[:6 * n, :6 * n])
    upper = values[values.imag > 0]
    transverse = np.sort(upper[np.abs(upper.real) < 1e-6 * np.abs(upper)].imag)
    assert transverse.size == 2 * n
    np.testing.assert_allclose(transverse, expected, rtol=1e-6)


def test_the_pendulums_orbit_eigenvalues_are_the_conical_pendulums():
    """No air: the spherical pendulum on its orbit (suspension 100 m from the axis,
    Omega = 0.06 rad/s) against the small oscillations written out here, in tangent
    coordinates q of the link about its steady angle alpha from the vertical:
    M q'' = G q' - K q with M = m l^2, G = 2 m l^2 Omega cos(alpha) [[0, 1], [-1, 0]],
    K = l (F . n) I - m l^2 Omega^2 diag(cos^2 alpha, 1), F = m (Omega^2 rho, -g)."""
    radius, omega = 100.0, 0.06
    case = _circle(radius, speed=omega * radius, environment={"air_density": 0.0})
    lm = linearize_orbit(case, "single")
    swing = [lm.states.index(s) for s in ("theta", "theta_rate", "phi", "phi_rate")]
    got = np.linalg.eigvals(lm.A[np.ix_(swing, swing)])
    got = got[np.argsort(got.imag)]  # by frequency: the real parts are round-off
    p = lm.orbit.payload
    length, g = float(np.linalg.norm(p)), case.environment.gravity
    rho = math.hypot(p[0], p[1] - radius)  # payload from the axis
    alpha = math.atan2(rho - radius, -p[2])
    assert math.tan(alpha) == pytest.approx(omega**2 * rho / g, rel=1e-9)  # the orbit
    along = omega**2 * rho * math.sin(alpha) + g * math.cos(alpha)  # F . n per mass
    k = length * along * np.eye(2) - length**2 * omega**2 * np.diag(
        [math.cos(alpha) ** 2, 1.0])
    gyro = 2 * length**2 * omega * math.cos(alpha) * np.array([[0.0, 1.0], [-1.0, 0.0]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-k / length**2, gyro / length**2]])
    expected = np.linalg.eigvals(a)
    expected = expected[np.argsort(expected.imag)]
    np.testing.assert_allclose(got.imag, expected.imag, rtol=1e-7)
    assert np.max(np.abs(got.real)) < 1e-9


def test_as_the_radius_grows_the_orbit_modes_tend_to_the_plane_ones_and_lateral_ones():
    """Every plane eigenvalue of the straight tow (n = 8) has a turning-frame one within
    7.2e-5 relative at R = 1e5 m; the miss falls as 1/R^2 (measured 7.15e-3, 7.15e-5,
    7.15e-7 at 1e4, 1e5, 1e6 m); the 2 n left over are the lateral modes."""
    n = 8
    plane = case_with(cable={"elements": n}, maneuver=STEADY)
    flat = np.linalg.eigvals(linearize(plane, "multi").A[:4 * n, :4 * n])
    misses = []
    for radius in (1e4, 1e5, 1e6):
        lm = any_linearize(plane.updated({"tow": {"path": "circle",
                                                  "turn_radius": radius}}), "multi")
        turning = list(np.linalg.eigvals(lm.A[:6 * n, :6 * n]))
        worst = 0.0
        for e in flat:
            j = int(np.argmin(np.abs(np.array(turning) - e)))
            worst = max(worst, abs(turning.pop(j) - e) / abs(e))
        misses.append(worst)
        assert len(turning) == 2 * n
    assert misses[1] < 7.2e-5
    assert 95 < misses[0] / misses[1] < 105 and 95 < misses[1] / misses[2] < 105


def _fitted_rate(case, orbit, amplitude: float, duration: float) -> tuple[complex, complex]:
    """The leading eigenvalue, and the one fitted to the payload's motion when the 3-D
    cable is started on the orbit displaced along that mode (towcable's own integrator,
    rtol 1e-10): Prony's method of order 2 (a damped oscillation) or 1 (a real mode)."""
    verdict = orbit_stability(case, orbit=orbit)
    lam = verdict.leading_eigenvalue
    k = 6 * case.cable.elements
    values, vectors = np.linalg.eig(verdict.linear.A[:k, :k])
    v = vectors[:, np.argmin(np.abs(values - lam))]
    v = np.real(v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v))])))
    start = orbit.state() + amplitude * v / np.max(np.abs(v))
    system = make_system(case, "multi")
    object.__setattr__(system, "initial_state", lambda: start)
    dt = 1.0
    run = simulate(system, duration, SimulationOptions(rtol=1e-10, atol=1e-10,
                                                       output_interval=dt))
    assert run.success, run.message
    d = np.stack([run.tip_behind - orbit.tip_behind, run["tip_lateral"] - orbit.tip_lateral,
                  run.tip_below - orbit.payload_depth], axis=1)
    if lam.imag == 0.0:
        c = float(np.sum(d[1:] * d[:-1]) / np.sum(d[:-1] ** 2))
        return lam, complex(math.log(c) / dt, 0.0)
    x = np.stack([d[1:-1].ravel(), d[:-2].ravel()], axis=1)
    c1, c0 = np.linalg.lstsq(x, d[2:].ravel(), rcond=None)[0]
    z = np.roots([1.0, -c1, -c0])
    return lam, complex(np.log(z[np.argmax(z.imag)]) / dt)


def test_a_stable_orbit_returns_at_its_leading_rate():
    """R = 500 m, 50 m/s, L = 3000 m (n = 10): started 0.5 m off along the leading mode,
    the cable returns at the predicted rate (measured -0.025184 against -0.025193 1/s,
    0.04 %) and frequency; asserted to 0.12 %."""
    case = _circle(500.0, speed=50.0, cable={"elements": 10, "length": 3000.0})
    (orbit,) = orbit_branches(case)
    lam, fitted = _fitted_rate(case, orbit, 0.5, 200.0)
    assert orbit_stability(case, orbit=orbit).stable and lam.real < 0
    assert fitted.real == pytest.approx(lam.real, rel=1.2e-3)
    assert fitted.imag == pytest.approx(lam.imag, rel=1.2e-3)


def test_an_unstable_orbit_leaves_at_its_growth_rate():
    """Thin air (0.01 kg/m^3), R = 500 m, 45 m/s, L = 3000 m: three orbits, the middle
    one unstable with a real eigenvalue of 0.01527 1/s; started 1 cm off it the cable
    leaves at that rate (measured 2.6e-7 relative; asserted 8e-7); the outer two are
    stable."""
    case = _circle(500.0, cable={"elements": 10, "length": 3000.0},
                   environment={"air_density": 0.01})
    branches = orbit_branches(case)
    assert len(branches) == 3
    verdicts = [orbit_stability(case, orbit=b) for b in branches]
    assert [v.stable for v in verdicts] == [True, False, True]
    lam, fitted = _fitted_rate(case, branches[1], 0.01, 150.0)
    assert lam.imag == 0.0 and lam.real > 0
    assert fitted.real == pytest.approx(lam.real, rel=8e-7)


def test_linearize_modes_and_equilibrium_on_a_circle(tmp_path):
    from typer.testing import CliRunner

    from towcable.cli import app

    path = tmp_path / "circle.toml"
    path.write_text('[tow]\npath = "circle"\nturn_radius = 1500.0\nspeed = 50.0\n'
                    '[cable]\nlength = 3000.0\nelements = 8\n')
    runner = CliRunner()
    lin = runner.invoke(app, ["linearize", str(path), "--model", "multi", "--json"])
    assert lin.exit_code == 0, lin.output
    data = json.loads(lin.stdout)
    assert data["frame"] == "turning" and data["turn_radius_m"] == 1500.0
    assert data["inputs"] == ["aircraft_acceleration", "reel_acceleration", "turn_rate"]
    assert data["outputs"][-2:] == ["tip_lateral", "top_tension"]
    assert np.array(data["A"]).shape == (6 * 8 + 3,) * 2
    assert np.array(data["D"]).shape == (5, 3)
    for model in ("single", "improved"):
        simple = runner.invoke(app, ["linearize", str(path), "--model", model, "--json"])
        assert simple.exit_code == 0, simple.output
        assert "phi_rate" in json.loads(simple.stdout)["states"]
    modes = runner.invoke(app, ["modes", str(path), "--json"])
    assert modes.exit_code == 0, modes.output
    found = json.loads(modes.stdout)
    assert found["frame"] == "turning"
    assert {m["kind"] for m in found["modes"]} >= {"swing"}
    assert all(len(row) == 3 for row in found["modes"][0]["shape"])
    assert found["swing_comparison"]["improved"]["eigenvalue"] is not None
    eq = runner.invoke(app, ["equilibrium", str(path), "--model", "multi", "--json"])
    assert eq.exit_code == 0, eq.output
    orbit = json.loads(eq.stdout)
    assert orbit["stable"] is True and orbit["leading_eigenvalue"][0] < 0
    assert orbit["neutral_states"] == ["speed", "cable_length", "reel_rate"]
    assert [b["stable"] for b in orbit["branches"]] == [True]
    missing = runner.invoke(app, ["equilibrium", str(path), "--branch", "3"])
    assert missing.exit_code != 0 and "branch = 3" in missing.output
