"""The batch entry point runs the same kernel, step for step, as towcable.run."""

from __future__ import annotations

import numpy as np
import pytest

import towcable as tc
from towcable.analysis.batch import run_batch

from .conftest import case_with


@pytest.mark.parametrize("model", ["single", "improved"])
def test_parameter_sets_equal_individual_runs_exactly(model):
    case = case_with(maneuver={"duration": 120.0})
    sets = {"payload.mass": [150.0, 250.0, 300.0], "k1": [20.0, 29.0, 35.0],
            "payload.drag_coefficient": [0.4, 0.47, 0.5]}
    batch = run_batch(case, model, parameters=sets)
    assert batch.success.all() and batch.tip_below.shape == (3, 241)
    for r in range(3):
        changed = case.updated({"payload": {"mass": sets["payload.mass"][r],
                                            "drag_coefficient": sets[
                                                "payload.drag_coefficient"][r]},
                                "matching": {"k1": sets["k1"][r]}})
        ref = tc.run(changed, model)
        # The same steps (same counts); the tip to round-off (numpy's sin takes another
        # SIMD path on the batch's strided arrays, a last-bit difference).
        assert batch.nfev[r] == ref.nfev
        np.testing.assert_allclose(batch.tip_below[r], ref.tip_below, rtol=1e-14, atol=0)
        np.testing.assert_allclose(batch.tip_behind[r], ref.tip_behind, rtol=1e-14, atol=0)


def test_maneuvers_equal_individual_runs_exactly():
    case = tc.builtin_case()
    histories = [{"aircraft_acceleration": [[10.0, 30.0, a]],
                  "reel_acceleration": [[50.0, 60.0, 0.2], [60.0, 70.0, -0.2]]}
                 for a in (0.2, 0.5)]
    batch = run_batch(case, "improved", maneuvers=histories)
    for r, m in enumerate(histories):
        ref = tc.run(case.updated({"maneuver": m}), "improved")
        assert batch.nfev[r] == ref.nfev
        np.testing.assert_allclose(batch.tip_below[r], ref.tip_below, rtol=1e-14, atol=0)


def test_bad_batches_are_refused():
    case = tc.builtin_case()
    with pytest.raises(ValueError, match=r"unknown parameter .cable\.length."):
        run_batch(case, parameters={"cable.length": [1.0]})
    with pytest.raises(ValueError, match="either"):
        run_batch(case)
    with pytest.raises(ValueError, match=r"payload\.mass"):
        run_batch(case, parameters={"payload.mass": [1.0, float("nan")]})
    with pytest.raises(ValueError, match="speed"):
        run_batch(case, maneuvers=[{"aircraft_acceleration": [[0.0, 100.0, -1.0]]}])
    with pytest.raises(ValueError, match="model"):
        run_batch(case, "multi", parameters={"k1": [1.0]})  # type: ignore[arg-type]



@pytest.mark.parametrize("model", ["single", "improved"])
def test_whole_run_in_one_call_equals_the_segment_by_segment_run(model):
    """The one-call path of the simple models (no Python between segments) is the
    segment-by-segment loop step for step: same RHS count, same samples, same outputs
    (the loop is forced by asking for node histories, which a single link has none of)."""
    from towcable.simulation.simulate import SimulationOptions, simulate

    case = tc.builtin_case().updated({"maneuver": {
        "reel_acceleration": [[50.0, 60.0, 0.4], [60.0, 70.0, -0.4]]}})
    system = tc.make_system(case, model)
    whole = simulate(system)
    loop = simulate(system, options=SimulationOptions(store_nodes=True))
    assert whole.success and loop.success
    assert whole.nfev == loop.nfev
    np.testing.assert_array_equal(whole.t, loop.t)
    assert set(whole.outputs) == set(loop.outputs)
    for key in loop.outputs:
        np.testing.assert_array_equal(whole.outputs[key], loop.outputs[key], err_msg=key)
    np.testing.assert_array_equal(whole.final_state, loop.final_state)


def test_maneuver_profile_is_built_once_per_maneuver():
    case = tc.builtin_case()
    assert case.profile() is case.profile()
    other = case.updated({"tow": {"speed": 50.0}})
    assert other.profile() is not case.profile()
