"""Property-based tests (hypothesis) over random valid and invalid cases.

The ranges drawn are those documented in docs/equations.md ("Validated input ranges").
Profiles: ``ci`` (default, 20 examples per property, derandomised) and ``thorough``
(``TOWCABLE_HYPOTHESIS=thorough``, 400 examples).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import towcable as tc
from towcable.case.config import case_to_toml, parse_case
from towcable.case.constants import CableConstants
from towcable.kernels import multi_link as ml
from towcable.kernels import single_link as sl
from towcable.simulation.simulate import SimulationOptions
from towcable.statics.equilibria import multi_link_equilibrium, single_link_equilibrium

RUN = SimulationOptions(rtol=1e-6, atol=1e-6, output_interval=2.0)
DURATION = 120.0


def _between(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def schedules(draw: Any, scale: float) -> list[list[float]]:
    """Up to three non-overlapping segments inside the run."""
    count = draw(st.integers(0, 3))
    edges = sorted(draw(st.lists(_between(0.0, DURATION), min_size=2 * count,
                                 max_size=2 * count, unique=True)))
    return [[edges[2 * i], edges[2 * i + 1], draw(_between(-scale, scale))]
            for i in range(count) if edges[2 * i + 1] - edges[2 * i] > 1e-3]


@st.composite
def case_data(draw: Any) -> dict[str, Any]:
    return {
        "payload": {"mass": draw(_between(20.0, 2000.0)),
                    "drag_area": draw(_between(0.05, 3.0)),
                    "drag_coefficient": draw(_between(0.0, 1.5))},
        "cable": {"length": draw(_between(200.0, 3000.0)),
                  "diameter": draw(_between(0.001, 0.006)),
                  "density": draw(_between(500.0, 8000.0)),
                  "youngs_modulus": draw(_between(1e9, 3e11)),
                  "damping": draw(_between(0.0, 1000.0)),
                  "normal_drag_coefficient": draw(_between(0.0, 2.0)),
                  "tangential_drag_coefficient": draw(_between(0.0, 0.1)),
                  "elements": draw(st.integers(1, 12))},
        "environment": {"air_density": draw(_between(0.0, 1.5)),
                        "gravity": draw(_between(1.0, 20.0))},
        "tow": {"speed": draw(_between(5.0, 100.0))},
        "singlelink": {"cable_mass": draw(st.sampled_from(["half", "whole"]))},
        "multilink": {"drag_evaluation": draw(st.sampled_from(["midpoint", "nodes"])),
                      "tangential_area": draw(st.sampled_from(["diameter", "perimeter"])),
                      "drag_magnitude": draw(st.sampled_from(["normal", "full"]))},
        "maneuver": {"duration": DURATION,
                     "aircraft_acceleration": draw(schedules(1.0)),
                     "reel_acceleration": draw(schedules(0.3))},
    }


def valid_case(data: dict[str, Any]) -> tc.Case:
    try:
        return tc.builtin_case().updated(data)
    except tc.CaseFileError:
        assume(False)  # e.g. a maneuver that stops the aircraft: rejected, as it should be
        raise


#: The smallest share of the draws a model is defined for (not refused as having no
#: operating point: improved and exact need payload drag to match) that must run
#: through.  Which draws come depends on hypothesis's version (6.155 and 6.173 tried):
#: 17-20 of 20 were defined for each model, and every one of those ran through.  (These
#: draws found schedule ends one ulp before the run's end, which DOPRI5 could not step
#: to; such breakpoints are now one instant with the end: test_maneuver.)
MIN_SUCCESS = 0.9


@pytest.mark.parametrize("model", ["single", "improved", "multi", "exact"])
def test_every_model_succeeds_or_says_why(model):
    """Each model gets its own draws; each draw succeeds with finite outputs or fails
    with a one-line message, and the draws the model is defined for nearly all succeed
    (a model that fails everything would otherwise pass)."""
    outcomes: list[tuple[bool, tc.Status]] = []

    @given(case_data())
    def check(data: dict[str, Any]) -> None:
        case = valid_case(data)
        result = tc.run(case, model, options=RUN)
        if result.success:
            assert result.t[-1] == pytest.approx(DURATION)
            for name, values in result.outputs.items():
                assert np.all(np.isfinite(values)), name
        else:
            assert result.status != tc.Status.SUCCESS
            assert result.message and "\n" not in result.message
        outcomes.append((result.success, result.status))
        if not result.success:
            print(f"  {model}: {result.status.name}: {result.message}")

    check()
    defined = [ok for ok, status in outcomes if status != tc.Status.NO_OPERATING_POINT]
    print(f"{model}: {sum(defined)} of {len(defined)} defined draws ran through "
          f"({len(outcomes)} drawn)")
    assert len(outcomes) >= 10 and len(defined) >= 5
    assert sum(defined) >= MIN_SUCCESS * len(defined)


@given(case_data())
def test_multi_link_statics_zero_the_dynamic_rhs(data):
    """The exact statics are a rest point of the dynamics: below 1e-8 m/s^2, or the
    round-off floor of the strain, eps |r| EA / (L_k m_node), where that is larger."""
    case = valid_case(data)
    eq = multi_link_equilibrium(case)
    shape = eq.shape
    assert shape is not None
    constants = CableConstants.from_params(case)
    accel = ml.rhs(shape.state(), shape.unstrained, 0.0, eq.speed, 0.0,
                   *constants.kernel_args())
    n = case.cable.elements
    element = case.cable.length / n
    node_mass = min(case.cable.mass_per_length * element, case.payload.mass)
    span = float(np.max(np.abs(np.concatenate([shape.node_x, shape.node_z]))))
    floor = 64 * np.finfo(float).eps * span * case.cable.axial_stiffness / (element * node_mass)
    assert np.max(np.abs(accel)) < max(1e-8, floor)


@given(case_data())
def test_single_link_equilibrium_is_a_rest_point_of_eq4(data):
    case = valid_case(data)
    eq = single_link_equilibrium(case)
    drag = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient
    mass = case.payload.mass + case.lumped_mass_per_length * case.cable.length
    accel = sl.theta_acceleration(eq.speed, eq.theta, 0.0, case.cable.length, 0.0, 0.0,
                                  case.environment.gravity, drag, mass)
    assert abs(accel) < 1e-13 * case.environment.gravity / case.cable.length * 100
    assert math.tan(eq.theta) == pytest.approx(
        drag * eq.speed**2 / (mass * case.environment.gravity), rel=1e-12, abs=1e-300)


@given(case_data())
def test_case_file_round_trips(data):
    case = valid_case(data)
    assert parse_case(case_to_toml(case)) == case


BAD_VALUES = [float("nan"), float("inf"), -float("inf"), -1.0, "12", True, [1.0], None]
NUMERIC_KEYS = [("payload", "mass"), ("payload", "drag_area"), ("cable", "length"),
                ("cable", "diameter"), ("cable", "youngs_modulus"), ("cable", "elements"),
                ("tow", "speed"), ("maneuver", "duration")]


@given(st.sampled_from(NUMERIC_KEYS), st.sampled_from(BAD_VALUES))
def test_invalid_values_name_the_key(key, value):
    section, name = key
    if value == -1.0 and key in {("cable", "density")}:
        return
    changes = {section: {name: value}}
    with pytest.raises(tc.CaseFileError) as info:
        tc.builtin_case().updated(changes)
    message = str(info.value)
    assert f"{section}.{name}" in message and "\n" not in message
    if value is None or isinstance(value, list) or (
            isinstance(value, float) and not math.isfinite(value)):
        return  # TOML cannot write these (None, lists in place of numbers, nan via text)
    text = f"[{section}]\n{name} = {value!r}\n".replace("True", "true").replace("'", '"')
    with pytest.raises(tc.CaseFileError) as info:
        parse_case(text)
    assert f"{section}.{name}" in str(info.value) and "\n" not in str(info.value)


@given(st.sampled_from(["payload", "cable", "tow", "maneuver", "multilink"]),
       st.text("abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=12))
def test_unknown_keys_name_the_key(section, name):
    assume(name not in tc.Case.model_fields[section].annotation.model_fields)  # type: ignore
    with pytest.raises(tc.CaseFileError, match=f"unknown key '{section}.{name}'"):
        tc.builtin_case().updated({section: {name: 1.0}})
    with pytest.raises(tc.CaseFileError, match=f"unknown key '{section}.{name}'"):
        parse_case(f"[{section}]\n{name} = 1.0\n")


@given(_between(0.0, 200.0), _between(0.0, 200.0), _between(0.0, 100.0))
def test_reversed_or_overlapping_segments_are_refused(a, b, width):
    start, end = sorted((a, b))
    segments = [[end, start, 0.1]] if end > start else [[start, start, 0.1]]
    if width > 0:
        segments = [[start, start + width + 1.0, 0.1], [start + width / 2, start + width + 2.0,
                                                        0.1]]
    for attempt in (lambda: tc.builtin_case().updated(
                        {"maneuver": {"aircraft_acceleration": segments}}),
                    lambda: parse_case(f"[maneuver]\naircraft_acceleration = {segments!r}\n")):
        with pytest.raises(tc.CaseFileError, match=r"maneuver\.aircraft_acceleration"):
            attempt()
