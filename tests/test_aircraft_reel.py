"""The matched pull against the cable's statics off its grid, and the heavy-payload
reel-out of docs/aircraft.md: under a fixed thrust the cable slows the aircraft, and every
simple model with the aircraft predicts the cable's largest speed loss within 5 %."""

from __future__ import annotations

import numpy as np
import pytest

from towcable.kernels import single_link as sl
from towcable.matching import calibration as cb
from towcable.matching import plane as matching
from towcable.matching.pull import pull_correction
from towcable.registry import run
from towcable.statics.equilibria import multi_link_equilibrium
from towcable.statics.trim import cable_pull, payload_pull

from .conftest import case_with

#: docs/aircraft.md's heavy-payload reel-out: 500 kg at 60 m/s (the front side of the
#: drag curve), the thrust held at the trim, 1500 -> 2000 m paid out at 5 m/s.
HEAVY = {"tow": {"speed": 60.0}, "payload": {"mass": 500.0},
         "aircraft": {"autopilot": "none"},
         "maneuver": {"duration": 300.0, "aircraft_acceleration": [],
                      "reel_acceleration": [[10.0, 20.0, 0.5], [110.0, 120.0, -0.5]]}}
#: its largest speed losses [m/s], as docs/aircraft.md prints them
LOSSES = {"multi": 4.69, "single": 4.55, "improved": 4.69, "calibrated": 4.73}


@pytest.mark.parametrize("model", ["single", "improved"])
def test_the_matched_pull_is_the_cables_static_pull_between_its_grid_points(model):
    """Between the fit's grid points (speeds and lengths halfway), the payload's tension
    at the model's own steady angle plus the matched pull equals the cable's pull from
    the multi-link statics within 5 N (measured 1.3 N single, 2.7 N improved, on pulls
    of 900-5000 N); on the grid the fit is within 3 N (measured 0.9-1.7 N)."""
    case = case_with(aircraft={})
    matched = pull_correction(case, model)
    p1e = p2 = 0.0
    if model == "improved":  # its p1E and p2 stay those matched at the case's own tow
        point = matching.match_equilibrium(case)
        p1e, p2 = point.p1e, point.p2
    drag = 0.5 * case.environment.air_density * case.payload.drag_area \
        * case.payload.drag_coefficient
    speeds = np.linspace(*matched.speeds, 10)
    lengths = np.linspace(*matched.lengths, 9)
    worst = 0.0
    for v in 0.5 * (speeds[1::3] + speeds[:-1:3]):
        for big_l in 0.5 * (lengths[1::3] + lengths[:-1:3]):
            at = case.updated({"cable": {"length": float(big_l)}})
            cable = cable_pull(at, multi_link_equilibrium(at, float(v)))
            length = big_l * (1 + p2)
            theta = sl.equilibrium_angle(v, length, case.environment.gravity,
                                         drag * (1 + p1e), case.payload.mass,
                                         case.lumped_mass_per_length)
            link = payload_pull(case, float(v), theta, length)
            extra = matched(float(v), float(big_l))
            worst = max(worst, abs(link[0] + extra[0] - cable[0]),
                        abs(link[1] + extra[1] - cable[1]))
    assert worst < 5.0
    assert max(matched.fit_error) < 3.0


def test_every_simple_model_predicts_the_heavy_reel_outs_speed_loss():
    """docs/aircraft.md: under the trimmed thrust, paying out 500 m slows the aircraft
    by 4.69 m/s on the cable over 300 s (its pull grows with the cable's drag); single,
    improved and calibrated, each with its matched pull, predict the largest loss within
    5 % (measured -2.9 %, +0.04 %, +0.9 %), the figures to 0.01 m/s."""
    case = case_with(**HEAVY)
    calibration = cb.calibrate(case)
    losses = {}
    for name, model, cal in (("multi", "multi", None), ("single", "single", None),
                             ("improved", "improved", None),
                             ("calibrated", "improved", calibration)):
        flight = run(case, model, calibration=cal, aircraft=True)
        assert flight.success, (name, flight.message)
        assert flight["cable_length"][-1] == pytest.approx(2000.0, abs=0.01)
        losses[name] = float(flight["speed"][0] - flight["speed"].min())
        if name == "multi":  # the cable's pull behind grows with its drag
            assert flight["cable_pull_behind"][0] == pytest.approx(4342.0, abs=5.0)
            assert flight["cable_pull_behind"][-1] == pytest.approx(4479.0, abs=5.0)
    for name, loss in losses.items():
        assert loss == pytest.approx(LOSSES[name], abs=0.01), (name, losses)
        assert abs(loss / losses["multi"] - 1.0) < 0.05, (name, losses)
