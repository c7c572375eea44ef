"""Linearisation: complex-step derivatives against central differences and against the
nonlinear models' response to small input steps."""

from __future__ import annotations

import numpy as np
import pytest

import towcable as tc
from towcable.case.errors import OperatingPointError
from towcable.control.linearize import linearize
from towcable.kernels import single_link as sl
from towcable.simulation.simulate import SimulationOptions

from .conftest import case_with


def central_jacobian(f, x0, h):
    cols = []
    for j in range(x0.size):
        e = np.zeros(x0.size)
        e[j] = h[j]
        cols.append((np.real(f(x0 + e)) - np.real(f(x0 - e))) / (2 * h[j]))
    return np.column_stack(cols)


def test_complex_safe_eq4_equals_the_compiled_kernel():
    rng = np.random.default_rng(3)
    for _ in range(50):
        args = (rng.uniform(20, 80), rng.uniform(-1, 1), rng.normal(0, 0.1),
                rng.uniform(200, 3000), rng.normal(0, 5), rng.normal(0, 1), 9.81,
                rng.uniform(0.01, 1.0), rng.uniform(50, 500))
        assert sl.theta_acceleration_any(*args) == pytest.approx(
            sl.theta_acceleration(*args), rel=1e-12, abs=1e-15)


@pytest.fixture(scope="module")
def calibration():
    from towcable.matching import calibration as cb

    return cb.calibrate(tc.builtin_case(), training_lengths=(1000.0, 2000.0),
                        maneuvers={"step": cb.TRAINING_MANEUVERS["step +10 m/s"]})


@pytest.mark.parametrize("model", ["single", "improved", "scheduled", "multi"])
def test_jacobians_equal_central_differences(model, calibration):
    case = case_with(cable={"elements": 9 if model == "scheduled" else 6})
    lm = linearize(case, "improved" if model == "scheduled" else model,
                   calibration=calibration if model == "scheduled" else None)
    x0 = lm.operating_point.state
    u0 = np.zeros(2)
    hx = 1e-6 * np.maximum(np.abs(x0), 1.0)
    a = central_jacobian(lambda x: lm.nonlinear(x, u0), x0, hx)
    b = central_jacobian(lambda u: lm.nonlinear(x0, u), u0, np.full(2, 1e-6))
    scale = np.abs(lm.A).max()
    np.testing.assert_allclose(lm.A, a, atol=1e-6 * scale, rtol=1e-5)
    np.testing.assert_allclose(lm.B, b, atol=1e-7, rtol=1e-6)
    c = central_jacobian(lm.output_map, x0, hx)
    np.testing.assert_allclose(lm.C[:3], c, atol=1e-8, rtol=1e-7)


def test_multi_link_jacobian_equals_the_compiled_kernels_fd():
    """The linear model's cable block is the compiled integrator's coloured Jacobian."""
    from towcable.kernels import multi_link_solver as solver
    from towcable.systems.multi import MultiLinkSystem

    case = case_with(cable={"elements": 8}, maneuver={"aircraft_acceleration": []})
    lm = linearize(case, "multi")
    system = MultiLinkSystem.from_case(case)
    y = lm.operating_point.state[:32]
    coef, lefts = system.chunk_inputs(0.0, 300.0)
    lengths = system.unstrained(0.0)
    args = system._args
    f0 = solver.evaluate(0.0, y, coef, lefts, lengths, system._sum_below, args)
    lower, diag, upper = (np.zeros((8, 4, 4)) for _ in range(3))
    solver.fd_jacobian(0.0, y, f0, coef, lefts, lengths, system._sum_below, args,
                       lower, diag, upper)
    for i in range(8):
        block = lm.A[4 * i: 4 * i + 4, 4 * i: 4 * i + 4]
        np.testing.assert_allclose(diag[i], block, rtol=1e-5, atol=1e-5 * np.abs(block).max())


def _step_error(case, model, kind, eps, calibration=None):
    """Max |nonlinear - linear| tip deviation, and the linear deviation's size [m]."""
    import control

    duration = 60.0
    amplitude = eps * 0.5  # 1e-3 of a typical 0.5 m/s^2 input
    schedule = [[0.0, duration, amplitude]]  # held: forced_response interpolates inputs
    stepped = case.updated({"maneuver": {"duration": duration,
                                         "aircraft_acceleration": schedule if kind == 0 else [],
                                         "reel_acceleration": schedule if kind == 1 else []}})
    run = tc.run(stepped, model, calibration=calibration,
                 options=SimulationOptions(rtol=1e-11, atol=1e-11, output_interval=0.5))
    assert run.success, run.message
    lm = linearize(case, model, calibration=calibration)
    u = np.zeros((2, run.t.size))
    u[kind] = amplitude
    response = control.forced_response(lm.to_control(), run.t, u)
    y = np.asarray(response.outputs)
    dx = run.tip_behind - run.tip_behind[0] - y[0]
    dz = run.tip_below - run.tip_below[0] - y[1]
    return float(np.max(np.hypot(dx, dz))), float(np.max(np.hypot(y[0], y[1])))


@pytest.mark.parametrize("model", ["single", "improved", "multi"])
@pytest.mark.parametrize("kind", [0, 1])
def test_small_steps_follow_the_linear_model_to_second_order(model, kind):
    case = case_with(cable={"elements": 6}, maneuver={"aircraft_acceleration": []})
    err1, size1 = _step_error(case, model, kind, 1e-3)
    err2, size2 = _step_error(case, model, kind, 2e-3)
    assert size2 == pytest.approx(2 * size1, rel=1e-2)
    assert err1 < 2e-2 * size1  # O(eps): the linear model is the first-order response
    assert 2.5 < err2 / err1 < 6.0  # the discrepancy is quadratic in the step (ideally 4)


def test_scheduled_model_small_step(calibration):
    case = case_with(maneuver={"aircraft_acceleration": []})
    err1, size1 = _step_error(case, "improved", 0, 1e-3, calibration)
    err2, _ = _step_error(case, "improved", 0, 2e-3, calibration)
    assert err1 < 2e-2 * size1
    assert 2.5 < err2 / err1 < 6.0


def test_to_control_names_signals_and_bad_operating_points():
    lm = linearize(tc.builtin_case(), "improved")
    sys = lm.to_control()
    assert list(sys.input_labels) == ["aircraft_acceleration", "reel_acceleration"]
    assert list(sys.output_labels) == ["tip_behind", "tip_below", "cable_length", "top_tension"]
    assert list(sys.state_labels) == list(lm.states)
    with pytest.raises(ValueError, match="speed"):
        linearize(tc.builtin_case(), "single", speed=-3.0)
    with pytest.raises(OperatingPointError, match="payload drag"):
        linearize(case_with(payload={"drag_coefficient": 0.0}), "improved")
    lm = linearize(case_with(cable={"elements": 20}), "multi")
    assert lm.sparse().nnz < 0.2 * lm.A.size


def test_cli_linearize_and_modes(tmp_path):
    import json

    from typer.testing import CliRunner

    from towcable.cli import app

    runner = CliRunner()
    result = runner.invoke(app, ["linearize", "--model", "multi", "--json",
                                 "--out", str(tmp_path / "lm.mat")])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert set(data) == {"model", "speed_m_s", "cable_length_m", "states", "inputs",
                         "outputs", "A", "B", "C", "D", "eigenvalues", "frame",
                         "measurements"}
    assert data["frame"] == "plane"
    assert len(data["states"]) == 4 * 9 + 3 and all(len(e) == 2 for e in data["eigenvalues"])
    from scipy.io import loadmat

    assert loadmat(tmp_path / "lm.mat")["A"].shape == (39, 39)
    result = runner.invoke(app, ["modes", "--json", "--png", str(tmp_path / "m.png")])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert {"frequency_hz", "period_s", "damping_ratio", "kind", "shape"} <= set(data["modes"][0])
    assert data["modes"][0]["kind"] == "swing"
    assert {m["kind"] for m in data["modes"]} <= {"swing", "transverse", "axial"}
    assert set(data["swing_comparison"]) == {"multi", "single", "improved"}
    assert (tmp_path / "m.png").stat().st_size > 1000
    bad = runner.invoke(app, ["linearize", "--model", "improved", "--speed", "0"])
    assert bad.exit_code == 2 and "tow.speed" in bad.stderr
    nodrag = tmp_path / "nodrag.toml"
    nodrag.write_text("[payload]\ndrag_coefficient = 0.0\n")
    bad = runner.invoke(app, ["linearize", str(nodrag), "--model", "improved"])
    assert bad.exit_code == 2 and "payload drag" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1


def test_the_top_tension_output_at_the_steady_tow_is_its_closed_form():
    """The linear models' top_tension at their operating point: the single link's is
    sqrt((k V^2)^2 + (M g)^2) (its drag k V^2 and weight M g balanced by the link), the
    cable's its static shape's top tension."""
    import math

    from towcable.kernels import multi_link_numpy
    from towcable.kernels.single_link import link_tension_any

    case = tc.builtin_case()
    g, mp, mu = case.environment.gravity, case.payload.mass, case.lumped_mass_per_length
    drag = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient
    speed = case.tow.speed
    for model, factor in (("single", 1.0),):
        lm = linearize(case, model)
        speed_, theta, rate, length, ldot = lm.operating_point.state
        tension = link_tension_any(speed_, theta, rate, length, ldot, 0.0, 0.0, g,
                                   drag * factor, mp + mu * length)
        expected = math.hypot(drag * factor * speed**2, (mp + mu * length) * g)
        assert tension == pytest.approx(expected, rel=1e-12)
    lm = linearize(case, "multi")
    n = case.cable.elements
    x0 = lm.operating_point.state
    unstrained = np.concatenate([[case.cable.length - (n - 1) * case.cable.length / n],
                                 np.full(n - 1, case.cable.length / n)])
    from towcable.case.constants import CableConstants

    constants = CableConstants.from_params(case)
    top = multi_link_numpy.top_tension(x0, unstrained, 0.0, constants.axial_stiffness,
                                       constants.damping, 2)
    assert top == pytest.approx(lm.operating_point.top_tension, rel=1e-9)
