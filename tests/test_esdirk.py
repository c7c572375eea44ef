"""The ESDIRK 4(3) integrator: its tableau (order conditions, stability) and its cost
against TR-BDF2 at matched accuracy, on counts."""

from __future__ import annotations

import numpy as np
import pytest

from towcable.case.case import builtin_case
from towcable.kernels.esdirk import TABLEAUX
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.systems.multi import MultiLinkSystem

A, C, E, ALPHA, GAMMA, EMBEDDED = TABLEAUX["ESDIRK43"]
B = A[-1]  # stiffly accurate: the solution is the last stage
B_HAT = A[-1] - E  # the embedded solution


def _order_conditions(b: np.ndarray) -> list[tuple[float, float]]:
    """(value, exact) for the eight Runge-Kutta conditions up to order 4."""
    ac = A @ C
    return [(b.sum(), 1.0), (b @ C, 1 / 2), (b @ C**2, 1 / 3), (b @ ac, 1 / 6),
            (b @ C**3, 1 / 4), (b @ (C * ac), 1 / 8), (b @ (A @ C**2), 1 / 12),
            (b @ (A @ ac), 1 / 24)]


def test_tableau_is_an_esdirk_with_row_sums_as_nodes():
    assert np.all(A[0] == 0.0)  # explicit first stage
    assert np.allclose(np.diag(A)[1:], GAMMA)
    assert np.allclose(np.triu(A, 1), 0.0)
    np.testing.assert_allclose(A.sum(axis=1), C, atol=1e-15)
    assert C[-1] == pytest.approx(1.0, abs=1e-14)  # stiffly accurate: ends at t + h
    assert C[-2] == pytest.approx(1.0, abs=1e-14)  # ... and so does the embedded method


def test_main_method_has_order_four_and_embedded_order_three():
    for value, exact in _order_conditions(B):
        assert value == pytest.approx(exact, abs=1e-10)
    for value, exact in _order_conditions(B_HAT)[:4]:
        assert value == pytest.approx(exact, abs=1e-10)
    # the embedded method is exactly one order lower, so the estimate is O(h^4)
    assert max(abs(v - x) for v, x in _order_conditions(B_HAT)[4:]) > 1e-4
    assert EMBEDDED == 3


def _stability(z: complex, b: np.ndarray) -> complex:
    s = C.size
    return complex(1.0 + z * b @ np.linalg.solve(np.eye(s) - z * A, np.ones(s)))


def test_method_is_a_and_l_stable():
    """|R(iy)| <= 1 on the imaginary axis (the cable's lightly damped string modes sit
    there), on a left half-plane sample (the axial modes), and R(-inf) = 0."""
    for y in np.concatenate([np.linspace(-50, 50, 2001), [-1e6, 1e6]]):
        assert abs(_stability(1j * y, B)) <= 1.0 + 1e-12
    rng = np.random.default_rng(0)
    for z in -np.abs(rng.normal(scale=20, size=300)) + 1j * rng.normal(scale=20, size=300):
        assert abs(_stability(z, B)) <= 1.0 + 1e-12
    # R(z) ~ 2.2 / |z| as z -> -inf (measured 2.2e-6 at -1e6, 2.2e-7 at -1e7); further
    # out the sum 1 + z b (I - z A)^-1 1 cancels to round-off (1e-7 at -1e9)
    for z in (-1e5, -1e6, -1e7):
        assert abs(_stability(z, B)) < 3.0 / abs(z)
    # The embedded solution (stage 4) is A-stable but not L-stable, |R(-inf)| = 0.55;
    # the integrator filters the estimate through the Newton matrix for that reason.
    for y in np.linspace(-50, 50, 501):
        assert abs(_stability(1j * y, B_HAT)) <= 1.0 + 1e-12
    assert abs(_stability(-1e9, B_HAT)) == pytest.approx(0.5525, abs=1e-3)


DOUBLET = [[10.0, 20.0, 0.5], [20.0, 40.0, -0.5], [40.0, 50.0, 0.5]]


def test_esdirk_is_more_accurate_than_trbdf2_for_a_third_of_the_work():
    """The MoorDyn race's doublet at n = 9 (benchmarks/moordyn_race.py): ESDIRK 4(3) at
    tol 1e-4 (measured 1.4 mm, 773 RHS) beats TR-BDF2 at 1e-5 (2.5 mm, 2 668 RHS)."""
    case = builtin_case().updated({
        "cable": {"elements": 9},
        "multilink": {"drag_evaluation": "nodes", "tangential_area": "perimeter"},
        "maneuver": {"duration": 120.0, "aircraft_acceleration": DOUBLET}})
    system = MultiLinkSystem.from_case(case)

    def run(method: str, tol: float):
        return simulate(system, options=SimulationOptions(method=method, rtol=tol, atol=tol,
                                                          output_interval=1.0))

    reference = run("ESDIRK43", 1e-10)
    fast, slow = run("ESDIRK43", 1e-4), run("TRBDF2", 1e-5)

    def error(r):
        return float(np.max(np.hypot(r.tip_behind - reference.tip_behind,
                                     r.tip_below - reference.tip_below)))

    assert error(fast) < 0.7 * error(slow)
    assert fast.nfev < 0.5 * slow.nfev


@pytest.mark.parametrize("method", ["ESDIRK43", "TRBDF2"])
def test_one_call_run_is_the_segment_by_segment_run_bit_for_bit(method):
    """The plane cable's whole-run kernel (kernels/multi_link_run.py) against the Python
    loop over segments (which storing node histories selects): same steps, same bits."""
    case = builtin_case().updated({"cable": {"elements": 9},
                                   "maneuver": {"duration": 60.0,
                                                "aircraft_acceleration": DOUBLET}})
    system = MultiLinkSystem.from_case(case)
    whole = simulate(system, options=SimulationOptions(method=method, rtol=1e-6, atol=1e-6))
    loop = simulate(system, options=SimulationOptions(method=method, rtol=1e-6, atol=1e-6,
                                                      store_nodes=True))
    assert whole.success and loop.success
    assert whole.nfev == loop.nfev
    assert whole.outputs.keys() == loop.outputs.keys()
    for name in whole.outputs:
        np.testing.assert_array_equal(whole.outputs[name], loop.outputs[name], err_msg=name)
    np.testing.assert_array_equal(whole.final_state, loop.final_state)
