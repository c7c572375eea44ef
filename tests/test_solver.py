"""The compiled multi-link integrator: block LU, coloured Jacobian, accuracy per method."""

from __future__ import annotations

import numpy as np
import pytest

from towcable.kernels import block_tridiagonal as bt
from towcable.kernels import multi_link_solver as solver
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

from .conftest import case_with


def _dense(lower, diag, upper):
    nb, b = diag.shape[0], diag.shape[1]
    full = np.zeros((nb * b, nb * b))
    for i in range(nb):
        full[i * b:(i + 1) * b, i * b:(i + 1) * b] = diag[i]
        if i > 0:
            full[i * b:(i + 1) * b, (i - 1) * b:i * b] = lower[i]
        if i < nb - 1:
            full[i * b:(i + 1) * b, (i + 1) * b:(i + 2) * b] = upper[i]
    return full


@pytest.mark.parametrize("b", [4, 6])
@pytest.mark.parametrize("nb", [1, 2, 7, 40])
def test_block_lu_solves_like_dense(nb, b):
    rng = np.random.default_rng(nb)
    lower, diag, upper = (rng.normal(size=(nb, b, b)) for _ in range(3))
    scale = 0.7
    inv = np.zeros((nb, b, b))
    gain = np.zeros((nb, b, b))
    assert bt.factor(lower, diag, upper, scale, inv, gain)
    rhs = rng.normal(size=b * nb)
    x = rhs.copy()
    bt.solve(lower, scale, inv, gain, x)
    matrix = np.eye(b * nb) - scale * _dense(lower, diag, upper)
    np.testing.assert_allclose(matrix @ x, rhs, atol=1e-9)
    np.testing.assert_allclose(bt.matvec(lower, diag, upper, x),
                               _dense(lower, diag, upper) @ x, atol=1e-12)


def test_block_lu_reports_a_singular_pivot_block():
    diag = np.zeros((3, 4, 4))
    diag[1] = np.eye(4)  # I - 1 * I = 0: the second Schur complement is singular
    inv, gain = np.zeros((3, 4, 4)), np.zeros((3, 4, 4))
    assert not bt.factor(np.zeros((3, 4, 4)), diag, np.zeros((3, 4, 4)), 1.0, inv, gain)


def test_the_integrators_newton_algebra_is_the_block_lu_of_the_cables_size():
    """The integrators factor and solve through newton_factor / newton_solve, whose block
    size is fixed when compiled from the kernel arguments (4 plane, 6 with the 3-D
    marker): the same numbers as the block LU, and blocks of the other size refused."""
    from numba import njit

    @njit
    def factor_and_solve(args, lower, diag, upper, inv, gain, rhs):
        ok = solver.newton_factor(args, lower, diag, upper, 0.7, inv, gain)
        solver.newton_solve(args, lower, 0.7, inv, gain, rhs)
        return ok

    plane_args = MultiLinkSystem.from_case(case_with())._args
    rng = np.random.default_rng(5)
    for args, b in ((plane_args, 4), (solver.spatial_args(plane_args), 6)):
        lower, diag, upper = (rng.normal(size=(5, b, b)) for _ in range(3))
        rhs = rng.normal(size=5 * b)
        x = rhs.copy()
        assert factor_and_solve(args, lower, diag, upper, np.zeros((5, b, b)),
                                np.zeros((5, b, b)), x)
        y = rhs.copy()
        inv, gain = np.zeros((5, b, b)), np.zeros((5, b, b))
        assert bt.factor(lower, diag, upper, 0.7, inv, gain)
        bt.solve(lower, 0.7, inv, gain, y)
        assert np.array_equal(x, y)
        other = np.zeros((5, 10 - b, 10 - b))
        with pytest.raises(ValueError, match="another size"):
            factor_and_solve(args, other, other, other, other.copy(), other.copy(),
                             np.zeros(5 * (10 - b)))


@pytest.mark.parametrize("evaluation", ["midpoint", "nodes"])
@pytest.mark.parametrize("magnitude", ["normal", "full"])
def test_coloured_jacobian_equals_dense_finite_differences(evaluation, magnitude):
    """On random states near the static shape: the compiled block Jacobian matches a dense
    central-difference Jacobian within 1e-6 relative, and nothing lies outside the band."""
    case = case_with(cable={"elements": 8}, multilink={"drag_evaluation": evaluation,
                                                       "drag_magnitude": magnitude},
                     maneuver={"reel_acceleration": {"kind": "segments",
                                                     "segments": [[0.0, 20.0, 0.2]]}})
    system = MultiLinkSystem.from_case(case)
    rng = np.random.default_rng(1)
    base = system.initial_state()
    for trial in range(3):
        y = base + rng.normal(scale=[0.5, 0.5, 2.0, 2.0] * system.elements)
        t = 5.0 + trial
        coef, lefts = system.chunk_inputs(0.0, 20.0)
        lengths = system.unstrained(t)
        args = system._args
        f0 = solver.evaluate(t, y, coef, lefts, lengths, system._sum_below, args)
        np.testing.assert_allclose(f0, system.rhs(t, y), rtol=1e-12, atol=1e-12)
        nb = system.elements
        lower, diag, upper = (np.zeros((nb, 4, 4)) for _ in range(3))
        solver.fd_jacobian(t, y, f0, coef, lefts, lengths, system._sum_below, args,
                           lower, diag, upper)
        dense = np.zeros((y.size, y.size))
        for j in range(y.size):
            h = 1e-6 * max(1.0, abs(y[j]))
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            dense[:, j] = (system.rhs(t, yp) - system.rhs(t, ym)) / (2 * h)
        blocks = _dense(lower, diag, upper)
        assert np.linalg.norm(blocks - dense) < 1e-6 * np.linalg.norm(dense)
        outside = np.abs(dense[blocks == 0.0])
        assert outside.max(initial=0.0) < 1e-9 * np.abs(dense).max()


@pytest.fixture(scope="module")
def reference():
    case = case_with(maneuver={"duration": 60.0})
    opts = SimulationOptions(method="LSODA", rtol=1e-11, atol=1e-11, output_interval=1.0)
    return case, simulate(MultiLinkSystem.from_case(case), options=opts)


# Stated accuracy on the case study's first 60 s (tip, against LSODA at 1e-11), each
# bound about twice the measured error (docs/validation.md): ESDIRK43 3.9e-5 m at 1e-5
# and 1.2e-8 m at 1e-8 (near the reference's own floor); TRBDF2 2.3e-3 m at 1e-5 and
# 1.4e-5 m at 1e-8; LSODA 8.9e-7 m at 1e-8; BDF 4.0e-5 m and Radau 1.1e-5 m at 1e-6.
METHODS = [("ESDIRK43", 1e-5, 8e-5), ("ESDIRK43", 1e-8, 3e-8),
           ("TRBDF2", 1e-5, 5e-3), ("TRBDF2", 1e-8, 3e-5), ("LSODA", 1e-8, 2e-6),
           ("BDF", 1e-6, 8e-5), ("Radau", 1e-6, 2.5e-5)]


@pytest.mark.parametrize("method, tol, stated", METHODS)
def test_every_method_meets_its_stated_error(reference, method, tol, stated):
    case, ref = reference
    opts = SimulationOptions(method=method, rtol=tol, atol=tol, output_interval=1.0)
    run = simulate(MultiLinkSystem.from_case(case), options=opts)
    assert run.success, run.message
    error = max(np.max(np.abs(run.tip_behind - ref.tip_behind)),
                np.max(np.abs(run.tip_below - ref.tip_below)))
    assert error < stated


@pytest.mark.parametrize("method, tolerances", [
    ("TRBDF2", (1e-4, 1e-6, 1e-8)),  # measured 1.3e-2, 2.8e-4, 1.4e-5 m
    ("ESDIRK43", (1e-4, 1e-5, 1e-6)),  # measured 7.1e-4, 3.9e-5, 6.6e-7 m
])
def test_error_falls_with_tolerance(reference, method, tolerances):
    case, ref = reference
    errors = []
    for tol in tolerances:
        run = simulate(MultiLinkSystem.from_case(case),
                       options=SimulationOptions(method=method, rtol=tol, atol=tol,
                                                 output_interval=1.0))
        errors.append(max(np.max(np.abs(run.tip_behind - ref.tip_behind)),
                          np.max(np.abs(run.tip_below - ref.tip_below))))
    assert errors[0] > 10 * errors[1] > 100 * errors[2]


def test_trbdf2_refuses_single_link():
    from towcable.systems.single import SingleLinkSystem

    with pytest.raises(ValueError, match="TRBDF2"):
        simulate(SingleLinkSystem(case_with()), options=SimulationOptions(method="TRBDF2"))


@pytest.mark.parametrize("method, tol, stated", [
    ("DOPRI5", 1e-6, 0.05), ("DOPRI5", 1e-8, 2e-3), ("DOP853", 1e-8, 2e-3),
    ("RK45", 1e-8, 2e-3), ("LSODA", 1e-8, 2e-2),
])
def test_simple_model_methods_meet_their_stated_error(method, tol, stated):
    """Every integrator of the improved model against DOP853 at 1e-12 over the case study
    (stated errors from benchmarks/simple_models.py: DOPRI5 ~0.15 mm at 1e-8)."""
    from towcable.matching import plane as matching

    system = matching.improved_system(case_with())
    reference = simulate(system, options=SimulationOptions(method="DOP853", rtol=1e-12,
                                                           atol=1e-12))
    run = simulate(system, options=SimulationOptions(method=method, rtol=tol, atol=tol))
    assert run.success
    error = np.max(np.hypot(run.tip_behind - reference.tip_behind,
                            run.tip_below - reference.tip_below))
    assert error < stated
