"""The tip-height MPC that commands the tow aircraft's thrust (`[control] controller =
"mpc"`, `inputs = ["thrust"]` with [aircraft]): its unconstrained equivalent, which its
certificate reads, and the 100 m raise flown on the cable with the aircraft as a plant
(docs/aircraft.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from towcable.cli import app
from towcable.control.closed_loop import Measurement

from .conftest import case_with

THRUST_MPC = ('[aircraft]\n[control]\ncontroller = "mpc"\ninputs = ["thrust"]\n'
              'sample_time = 1.0\nduration = 80.0\n')


@pytest.mark.parametrize("inputs", [["thrust"], ["thrust", "reel_acceleration"]])
def test_the_thrust_mpcs_unconstrained_equivalent_moves_as_it_does(inputs):
    """The MPC with the aircraft against its unconstrained equivalent (the finite-horizon
    LQ on the linearised shooting map, with the thrust estimate, the engine's lag run on
    its own commands, a controller state): after a small disturbance held for 20
    samples, every command agrees within 1e-3 of its size."""
    from towcable.control.certificate import MEASUREMENTS
    from towcable.control.linearize import linearize
    from towcable.control.lqr import controller_for
    from towcable.control.mpc import design_mpc
    from towcable.control.mpc_linear import mpc_equivalent

    case = case_with(aircraft={}, control={"controller": "mpc", "inputs": inputs})
    cable = linearize(case, "multi", aircraft=True)
    tip = (cable.operating_point.tip_behind, cable.operating_point.tip_below)
    d = design_mpc(case, "improved")
    assert d.flies_aircraft
    k = mpc_equivalent(d, linearize(case, "improved", aircraft=True),
                       case.control.mpc.offset_time or None).state_space(tip)
    assert k.outputs == tuple(inputs) and "thrust_estimate" in k.states
    controller = controller_for(case, d)
    trim = float(d.rest_input[0])
    dy = np.array([0.05, -0.04, 0.01, -0.008, 0.03, 0.01, 0.02])
    x = np.zeros(k.A.shape[0])
    ts = case.control.sample_time
    moved = 0.0
    for j in range(21):
        y = np.zeros(len(MEASUREMENTS)) if j == 0 else dy
        m = Measurement(j * ts, tip[0] + y[0], tip[1] + y[1], y[2], y[3],
                        case.cable.length + y[4], y[5], case.tow.speed + y[6])
        got = np.array(controller(m))[[0, 1][:len(inputs)]] - [trim, 0.0][:len(inputs)]
        ours = k.C @ x + k.D @ y
        x = k.A @ x + k.B @ y
        moved = max(moved, abs(float(got[0])))
        assert got == pytest.approx(ours, rel=1e-3, abs=1e-6 * max(1.0, moved)), j
    assert moved > 10.0  # the thrust moves (20 N) [N]


def test_the_thrust_mpc_raises_the_tip_on_the_cable(tmp_path):
    """docs/aircraft.md: the 100 m raise by thrust alone with the MPC, designed on
    improved with the aircraft in its model and flown with the aircraft as a plant.  It
    runs the thrust to its 9000 N top (the LQR's quadratic cost keeps it milder) and
    settles in 24.0 s predicted, 61.0 s on the cable (1 s samples): there the
    design model's steady tip at the new speed is a few metres off the cable's, which the
    reference's offset integral removes over its 20 s.  The design on single settles on
    the cable (46.0 s, 20.2 m overshoot) though not on itself (15.9 m off).  Its
    certificates, from the MPC's unconstrained equivalent on the cable with the aircraft:
    stable, not certified (b(P, K) < 0.001 with the thrust in N), phase margins 44.1 and
    23.7 deg."""
    case_file = tmp_path / "case.toml"
    case_file.write_text(THRUST_MPC)
    out = tmp_path / "out"
    done = CliRunner().invoke(app, ["control", str(case_file), "--out", str(out)])
    assert done.exit_code == 0, done.output
    s = json.loads((out / "summary.json").read_text())["designs"]
    improved, single = s["improved"], s["single"]
    assert improved["predicted"]["settling_time_s"] == pytest.approx(24.0, abs=0.6)
    assert improved["truth"]["settling_time_s"] == pytest.approx(61.0, abs=1.1)
    assert improved["truth"]["final_error_m"] < 3.0  # measured 1.15 m at 80 s
    assert single["predicted"]["settling_time_s"] is None
    assert single["predicted"]["final_error_m"] == pytest.approx(15.9, abs=0.5)
    assert single["truth"]["settling_time_s"] == pytest.approx(46.0, abs=1.1)
    assert single["truth"]["max_overshoot_m"] == pytest.approx(20.2, abs=1.0)
    for block, margin in ((improved, 44.1), (single, 23.7)):
        certificate = block["certificate"]
        assert certificate["stable_on_cable"] and not certificate["certified"]
        assert certificate["stability_margin"] < 1e-3
        assert certificate["phase_margin_deg"] == pytest.approx(margin, abs=1.0)
        assert block["controller_state_space"]["states"][-1] == "thrust_estimate"
        for kind in ("predicted", "truth"):
            assert block[kind]["failed_solves"] == 0
    import csv

    with open(out / "closed_loop.csv") as f:
        rows = list(csv.DictReader(f))
    for name in ("improved", "single"):
        for kind in ("predicted", "truth"):
            column = f"{name}_design_{kind}_thrust_command_N"
            thrust = np.array([float(r[column]) for r in rows if r[column]])
            assert thrust.min() >= 0.0 and thrust.max() <= 9000.0
            assert thrust.max() == pytest.approx(9000.0)
