"""Frequency responses, the nu-gap and reduced models, each held to something outside
the code that computes it: python-control's own evaluation of the state space, the
nonlinear cable driven by a sine, closed-form gaps (and MATLAB's documented example),
and the gramians solved separately."""

from __future__ import annotations

import math

import numpy as np
import pytest

import towcable as tc
from towcable.api import linearize
from towcable.control.frequency import channel, frequency_response
from towcable.control.gap import StateSpacePlant, chordal_distance, nu_gap
from towcable.control.reduction import reduce

from .conftest import case_with


def first_order(pole: float, gain: float = 1.0) -> StateSpacePlant:
    return StateSpacePlant(np.array([[pole]]), np.array([[1.0]]), np.array([[gain]]),
                           np.zeros((1, 1)))


def test_the_gap_of_matlabs_example_and_closed_forms():
    # MATLAB's gapmetric documentation: 1/(s - 0.001) and 1/(s + 0.001), nu-gap 0.0020
    gap = nu_gap(first_order(0.001), first_order(-0.001))
    assert gap.winding_condition and gap.value == pytest.approx(0.0020, abs=5e-5)
    # 1/s and 1/(s + a): kappa = a / sqrt((w^2 + 1)(w^2 + a^2 + 1)), largest at 0
    for a in (0.1, 0.5, 2.0):
        for pair in ((first_order(0.0), first_order(-a)), (first_order(-a), first_order(0.0))):
            gap = nu_gap(*pair)
            assert gap.winding_condition
            assert gap.value == pytest.approx(a / math.sqrt(1 + a * a), rel=1e-4)
    # k/(s + 1) and k/(s - 1): kappa(0) = 2k / (1 + k^2); the winding holds for k > 1
    # (one zero of 1 - k^2 / (s + 1)^2 in the right half-plane) and fails for k < 1
    big = nu_gap(first_order(-1.0, 2.0), first_order(1.0, 2.0))
    assert big.winding_condition and big.value == pytest.approx(0.8, rel=1e-4)
    small = nu_gap(first_order(-1.0, 0.5), first_order(1.0, 0.5))
    assert not small.winding_condition and small.value == 1.0
    assert small.chordal_max == pytest.approx(0.8, rel=1e-4)
    # 1/s and -1/s: det(1 + P2~ P1) = 1 - 1/w^2 vanishes at w = 1
    flipped = StateSpacePlant(np.zeros((1, 1)), np.ones((1, 1)), -np.ones((1, 1)),
                              np.zeros((1, 1)))
    assert nu_gap(first_order(0.0), flipped).value == 1.0


def test_the_mimo_gap_of_diagonal_plants_is_the_larger_one():
    def diag(p: float, q: float) -> StateSpacePlant:
        return StateSpacePlant(np.diag([p, q]), np.eye(2), np.eye(2), np.zeros((2, 2)))

    gap = nu_gap(diag(0.0, -1.0), diag(-0.5, -3.0))
    expected = max(nu_gap(first_order(0.0), first_order(-0.5)).value,
                   nu_gap(first_order(-1.0), first_order(-3.0)).value)
    assert gap.winding_condition and gap.value == pytest.approx(expected, rel=1e-4)
    p = np.array([[[1.0 + 2j, 0.3], [0.1j, -2.0]]])
    assert chordal_distance(p, p)[0] == pytest.approx(0.0, abs=1e-12)


@pytest.fixture(scope="module")
def plane_models():
    case = tc.builtin_case()
    return {m: linearize(case, m) for m in ("single", "improved", "multi")}


@pytest.fixture(scope="module")
def circle_models():
    case = case_with(tow={"path": "circle", "turn_radius": 2000.0},
                     cable={"elements": 8})
    return {m: linearize(case, m) for m in ("single", "improved", "multi")}


def _control_reference(lm, omega, inputs, outputs):
    """python-control's evaluation of the same matrices; a gust is the sum over the
    points of each point's state space times its delay's phase."""
    import control

    rows = [lm.outputs.index(o) for o in outputs]
    out = np.zeros((omega.size, len(outputs), len(inputs)), dtype=complex)
    for k, name in enumerate(inputs):
        if name in lm.inputs:
            j = lm.inputs.index(name)
            sys = control.ss(lm.A, lm.B[:, [j]], lm.C[rows], lm.D[rows][:, [j]])
            out[:, :, k] = sys(1j * omega)[:, 0, :].T
            continue
        dist = lm.disturbance
        j = dist.inputs.index(name)
        for p in range(dist.forward.size):
            sys = control.ss(lm.A, dist.B[j][:, [p]], lm.C[rows], dist.D[j][rows][:, [p]])
            out[:, :, k] += (sys(1j * omega)[:, 0, :] * np.exp(1j * omega * dist.delay[p])).T
    return out


@pytest.mark.parametrize("frame", ["plane", "circle"])
def test_each_response_is_its_state_space_at_the_frequency(frame, plane_models,
                                                           circle_models):
    models = plane_models if frame == "plane" else circle_models
    omega = np.geomspace(1e-3, 30.0, 37)
    for lm in models.values():
        inputs = (*lm.inputs, *lm.disturbance.inputs)
        outputs = tuple(o for o in lm.outputs if o != "cable_length")
        ours = frequency_response(lm, omega, inputs, outputs)
        ref = _control_reference(lm, omega, inputs, outputs)
        scale = np.maximum(np.abs(ref), 1e-12)
        # two solvers' round-off on the stiff cable (measured 1.2e-9 on the circle's cable
        # with scipy 1.17, under 1e-9 before)
        assert np.max(np.abs(ours - ref) / scale) < 1e-8, lm.model


def _sine_response(case, omega, amplitude):
    """The multi-link cable flown with ``u1 = a cos(omega t)`` (speed ``V + a/omega
    sin``), its steady oscillation's complex amplitude per output, fitted over the last
    two periods (piecewise-linear u1, 64 pieces a period: amplitude 0.08 % low)."""
    from towcable.case.piecewise import constant, linear_through
    from towcable.case.profile import InputProfile, integral
    from towcable.registry import make_system
    from towcable.simulation.simulate import SimulationOptions, simulate

    period = 2 * math.pi / omega
    end = 250.0 + 2 * period if omega < 0.1 else 150.0 + 4 * period
    t = np.arange(0.0, end + period / 64, period / 64)
    u1 = linear_through(t, amplitude * np.cos(omega * t))
    duration = float(t[-1])
    profile = InputProfile(duration, u1, integral(u1, case.tow.speed),
                           constant(0.0, 0.0, duration), constant(0.0, 0.0, duration),
                           constant(case.cable.length, 0.0, duration))
    system = make_system(case, "multi").driven(profile)
    result = simulate(system, duration, SimulationOptions(output_interval=period / 64,
                                                          rtol=1e-9, atol=1e-9))
    assert result.success
    keep = result.t >= result.t[-1] - 2 * period
    tt = result.t[keep]
    basis = np.column_stack([np.cos(omega * tt), np.sin(omega * tt), np.ones_like(tt)])
    out = {}
    for name in ("tip_behind", "tip_below", "top_tension"):
        coef = np.linalg.lstsq(basis, result.outputs[name][keep], rcond=None)[0]
        out[name] = coef[0] - 1j * coef[1]
    return out


def test_the_cable_response_equals_the_nonlinear_cable_driven_by_a_sine(plane_models):
    case = tc.builtin_case()
    lm = plane_models["multi"]
    # below the swing, at the second mode, and near the third (band 1e-3..32 rad/s)
    for omega in (0.05, 0.9, 3.0):
        amplitude = 0.02 * omega  # a speed swing of 0.02 m/s
        measured = _sine_response(case, omega, amplitude)
        for name, value in measured.items():
            g = frequency_response(lm, np.array([omega]), ("aircraft_acceleration",),
                                   (name,))[0, 0, 0]
            ratio = value / (amplitude * g)
            # measured: amplitude within 0.07-0.09 %, phase within 3e-5 rad
            assert abs(abs(ratio) - 1.0) < 2.5e-3, (omega, name, ratio)
            assert abs(np.angle(ratio)) < 1e-3, (omega, name, ratio)


def _stable_part(lm):
    """The stable part of the cable's model, decoupled from its integrators by a
    Sylvester equation (independent of SLICOT's own separation)."""
    from scipy.linalg import solve_sylvester

    from towcable.control.frequency import integrator_states

    integ = integrator_states(lm.A)
    s, i = np.flatnonzero(~integ), np.flatnonzero(integ)
    a_ss, a_si, a_ii = lm.A[np.ix_(s, s)], lm.A[np.ix_(s, i)], lm.A[np.ix_(i, i)]
    x = solve_sylvester(a_ss, -a_ii, -a_si)  # A_ss X - X A_ii + A_si = 0
    inputs = [lm.B]
    for j in range(len(lm.disturbance.inputs)):
        inputs.append(lm.disturbance.B[j])
    b = np.hstack(inputs)
    return a_ss, b[s] - x @ b[i], lm.C[:, s]


def test_the_reduced_model_holds_its_bound_and_its_singular_values(plane_models):
    from scipy.linalg import solve_continuous_lyapunov, svdvals

    lm = plane_models["multi"]
    a, b, c = _stable_part(lm)
    p = solve_continuous_lyapunov(a, -b @ b.T)
    q = solve_continuous_lyapunov(a.T, -c.T @ c)
    hsv = np.sqrt(np.sort(np.abs(np.linalg.eigvals(p @ q)))[::-1])
    # square roots of the gramians by their eigen-decompositions: the stiff cable's
    # smallest eigenvalues sit at round-off, of either sign (Cholesky fails on them)
    def root(g):
        w, v = np.linalg.eigh((g + g.T) / 2)
        return v * np.sqrt(np.maximum(w, 0.0))

    lp, lq = root(p), root(q)
    hsv_svd = svdvals(lq.T @ lp)  # square-root form, the more accurate
    omega = np.geomspace(1e-3, 40.0, 300)
    for order in (6, 12, 20):
        red = reduce(lm, order)
        got = red.reduction.hankel_singular_values
        np.testing.assert_allclose(got, hsv_svd[:got.size], rtol=1e-6, atol=1e-9 * got[0])
        np.testing.assert_allclose(got[:8], hsv[:8], rtol=1e-6)
        # every control input and output together: the bound is for the whole system
        full = channel(lm, lm.inputs, lm.outputs).at(1j * omega)
        cut = channel(red, lm.inputs, lm.outputs).at(1j * omega)
        worst = np.linalg.norm(full - cut, ord=2, axis=(1, 2)).max()
        assert worst < red.reduction.error_bound, order
        assert red.A.shape == (order, order)
        # the gust at each point is one of the reduced system's inputs too
        def per_point(model):
            d = model.disturbance
            bp = np.concatenate([d.B[j] for j in range(len(d.inputs))], axis=1)
            x = np.linalg.solve(1j * omega[:, None, None] * np.eye(model.A.shape[0])
                                - model.A, bp)
            return model.C @ x

        worst = np.linalg.norm(per_point(lm) - per_point(red), ord=2, axis=(1, 2)).max()
        assert worst < red.reduction.error_bound, order


def test_bad_reduced_orders_are_one_line(plane_models):
    from towcable.case.errors import InputError

    lm = plane_models["multi"]
    for order in (2, lm.A.shape[0], 1.5):
        with pytest.raises(InputError, match=r"reduce = .*must be an integer from 3"):
            reduce(lm, order)


def test_a_circles_speed_step_follows_its_linearisation_with_the_radius_held():
    """A circle case holds its radius: a 0.1 m/s speed step on the 2000 m orbit ends
    where the linearisation says (hold="radius", the default), and 0.64 m away sideways
    with the turn rate held (what a controller commanding the turn rate flies)."""
    from scipy.signal import lsim

    from towcable.control.turning import linearize_orbit

    case = case_with(tow={"path": "circle", "turn_radius": 2000.0}, cable={"elements": 8},
                     maneuver={"duration": 400.0, "reel_acceleration": [],
                               "aircraft_acceleration": [[10.0, 12.0, 0.05]]})
    result = tc.run(case, "multi")
    assert result.success
    t = np.linspace(0.0, 400.0, 40001)
    u = np.zeros((t.size, 3))
    u[:, 0] = np.where((t >= 10.0) & (t < 12.0), 0.05, 0.0)
    for hold, tolerance in (("radius", 5e-3), ("turn_rate", None)):
        lm = linearize_orbit(case, "multi", hold=hold)
        _, y, _ = lsim((lm.A, lm.B, lm.C, lm.D), u, t)
        for k, name in enumerate(lm.outputs):
            if name == "cable_length":
                continue
            flown = result.outputs[name][-1] - result.outputs[name][0]
            if tolerance is not None:  # measured: within 0.3 % (1.6 mm of 1.22 m)
                assert y[-1, k] == pytest.approx(flown, rel=tolerance), name
            elif name == "tip_lateral":  # measured: 0.64 m off
                assert abs(y[-1, k] - flown) > 0.5


def test_fidelity_cli_writes_its_files_and_bad_input_is_one_line(tmp_path):
    import json

    from typer.testing import CliRunner

    from towcable.cli import app

    runner = CliRunner()
    out = tmp_path / "fid"
    done = runner.invoke(app, ["fidelity", "--out", str(out), "--reduce", "12",
                               "--scale", "top_tension=1000"])
    assert done.exit_code == 0, done.output
    data = json.loads((out / "fidelity.json").read_text())
    assert data["models"] == ["single", "improved", "reduced", "multi"]
    assert data["scale"] == {"top_tension": 1000.0}
    w = np.array(data["frequency_rad_s"])
    assert w[0] == pytest.approx(1e-3) and w[-1] == pytest.approx(10 * data["cable_modes_rad_s"][2])
    assert data["bandwidth_rad_s"] == pytest.approx(data["cable_modes_rad_s"][0])
    g = data["response"]["multi"]["gust_u"]["tip_below"]
    assert len(g["re"]) == len(g["im"]) == w.size
    gap = data["nu_gap"]["single"]["aircraft_acceleration"]["tip_behind"]
    assert gap["winding_condition"] and 0.0 <= gap["nu_gap"] <= 1.0
    assert set(data["nu_gap_mimo"]) == {"single", "improved", "reduced"}
    assert len(data["relative_error"]["improved"]["reel_acceleration"]["tip_below"]) == w.size
    assert "multi" not in data["relative_error"]
    for name in ("bode.png", "error.png"):
        assert (out / name).stat().st_size > 10_000
    for args, words in (
            (["--reduce", "39"], "reduce = 39: must be an integer from 3"),
            (["--reduce", "2"], "reduce = 2"),
            (["--bandwidth", "1e-4"], "bandwidth = 0.0001"),
            (["--bandwidth", "1000"], "at most its end"),
            (["--scale", "tip=3"], "scale: 'tip' is not a signal"),
            (["--scale", "tip_below"], "is not name=number"),
            (["--speeds", "40,50"], "add --envelope"),
            (["--envelope", "--speeds", "50,40"], "strictly increasing"),
            (["--band", "1,0.5"], "empty or reversed"), (["--band", "1,1"], "empty or reversed"),
            (["--band", "0.01,10", "--bandwidth", "20"], "at most its end")):
        bad = runner.invoke(app, ["fidelity", "--out", str(tmp_path / "bad"), *args])
        assert bad.exit_code == 2 and words in bad.output, (args, bad.output)
        assert len(bad.output.strip().splitlines()) == 1, bad.output
        assert not (tmp_path / "bad").exists()
    exact = runner.invoke(app, ["linearize", "--model", "exact", "--json"])
    assert exact.exit_code == 2 and "has no linearisation" in exact.output
    reduced = runner.invoke(app, ["linearize", "--model", "multi", "--reduce", "10", "--json"])
    assert reduced.exit_code == 0, reduced.output
    red = json.loads(reduced.stdout)
    assert red["model"] == "reduced" and len(red["states"]) == 10
    assert red["error_bound"] == pytest.approx(
        2 * sum(red["hankel_singular_values"][10 - 3:]), rel=1e-12)
    single = runner.invoke(app, ["linearize", "--model", "single", "--reduce", "3"])
    assert single.exit_code == 2 and "--model multi" in single.output


def test_the_envelope_maps_every_point(tmp_path):
    import json

    from typer.testing import CliRunner

    from towcable.cli import app

    out = tmp_path / "env"
    done = CliRunner().invoke(app, ["fidelity", "--out", str(out), "--envelope",
                                    "--speeds", "45", "--lengths", "1000,2000"])
    assert done.exit_code == 0, done.output
    rows = (out / "envelope.csv").read_text().splitlines()
    assert rows[0].startswith("speed_m_s,cable_length_m,model,nu_gap_mimo")
    assert len(rows) == 1 + 1 * 2 * 2
    data = json.loads((out / "fidelity.json").read_text())["envelope"]
    assert np.array(data["nu_gap_mimo"]["single"]).shape == (1, 2)
    # each point is the analysis of the case at that point
    from towcable.analysis.fidelity import fidelity as analyse

    alone = analyse(case_with(cable={"length": 1000.0}))
    assert data["nu_gap_mimo"]["improved"][0][0] == pytest.approx(
        alone.models["improved"].nu_gap_mimo.value, rel=1e-12)
    assert (out / "envelope.png").stat().st_size > 10_000



def _doc_table(section: str) -> list[list[str]]:
    """The rows of the first table after ``section`` in docs/fidelity.md."""
    from pathlib import Path

    text = (Path(__file__).parents[1] / "docs" / "fidelity.md").read_text()
    lines = text[text.index(section):].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def _close(text: str, value: float) -> bool:
    """``value`` rounds to ``text``'s digits (within one unit of its last)."""
    digits = len(text.split(".")[1]) if "." in text else 0
    return abs(value - float(text)) <= 0.6 * 10.0 ** -digits


def test_the_documented_gap_table_every_cell():
    from towcable.analysis.fidelity import fidelity

    rows = _doc_table("## The paper's models against the cable")
    assert len(rows) == 8
    channels = [("aircraft_acceleration", "tip_behind"), ("aircraft_acceleration", "tip_below"),
                ("reel_acceleration", "tip_behind"), ("reel_acceleration", "tip_below"),
                ("gust_u", "tip_behind"), ("gust_u", "tip_below"), ("gust_w", "tip_behind"),
                ("gust_w", "tip_below")]
    found = {}
    for row in rows:
        speed, length = float(row[0].split()[0]), float(row[1].split()[0])
        key = (speed, length)
        if key not in found:
            found[key] = fidelity(case_with(tow={"speed": speed}, cable={"length": length}),
                                  scale={"top_tension": 1000.0})
        model = found[key].models[row[2]]
        assert _close(row[3], model.nu_gap_mimo.value), row
        assert model.nu_gap_mimo.winding_condition
        for cell, key_ in zip(row[4:12], channels, strict=True):
            assert _close(cell, model.nu_gap[key_].value), (row, key_)
            assert model.nu_gap[key_].winding_condition
        tension = [c.strip() for c in row[12].split("/")]
        for cell, inp in zip(tension, found[key].inputs, strict=True):
            assert _close(cell, model.nu_gap[(inp, "top_tension")].value), (row, inp)
    # the band within 10 % at 45 m/s, 1500 m: none on the control channels; improved's
    # gust_w -> behind up to 0.011 rad/s
    fid = found[(45.0, 1500.0)]
    for name in ("single", "improved"):
        band = fid.models[name].band_within
        for j, inp in enumerate(fid.inputs):
            for k, out in enumerate(fid.outputs):
                if name == "improved" and (inp, out) == ("gust_w", "tip_behind"):
                    assert band[k, j] == pytest.approx(0.011, abs=0.0006)
                else:
                    assert band[k, j] == 0.0, (name, inp, out)
    # the tip's steady change per m/s: 18.5 (cable), 13.4 (single), 22.4 m (improved)
    for name, metres in (("multi", 18.5), ("single", 13.4), ("improved", 22.4)):
        g = fid.models[name].response[0, fid.outputs.index("tip_behind"),
                                      fid.inputs.index("aircraft_acceleration")]
        assert abs(g) * fid.frequency[0] == pytest.approx(metres, abs=0.06)


def test_the_documented_swing_modes():
    from towcable.control.modes import cable_modes, simple_swing

    case = tc.builtin_case()
    modes, _ = cable_modes(case)
    values = [m.eigenvalue for m in modes]
    assert values[0] == pytest.approx(-0.048, abs=6e-4)
    assert values[1] == pytest.approx(-0.149 + 0.159j, abs=6e-4)
    oscillatory = sorted(abs(v) for v in values if v.imag > 0)
    assert oscillatory[1] == pytest.approx(0.90, abs=0.006)
    assert oscillatory[2] == pytest.approx(3.2, abs=0.06)
    single = complex(*simple_swing(linearize(case, "single"))["eigenvalue"])
    assert single == pytest.approx(-0.046 + 0.068j, abs=6e-4)
    improved = complex(*simple_swing(linearize(case, "improved"))["eigenvalue"])
    assert improved == pytest.approx(-0.036, abs=6e-4)


def test_the_documented_reduction_table(plane_models):
    from towcable.analysis.fidelity import fidelity

    lm = plane_models["multi"]
    case = tc.builtin_case()
    rows = _doc_table("What it costs on Table 1")
    assert [int(r[0]) for r in rows] == [6, 10, 12, 16, 20]
    for row in rows:
        red = reduce(lm, int(row[0]))
        models = {**plane_models, "reduced": red}
        fid = fidelity(case, models={k: models[k] for k in ("single", "improved",
                                                             "reduced", "multi")},
                       unavailable={})
        r = fid.models["reduced"]
        err = r.max_error_in_band
        tips = [fid.outputs.index("tip_behind"), fid.outputs.index("tip_below")]
        control = [fid.inputs.index("aircraft_acceleration"),
                   fid.inputs.index("reel_acceleration")]
        gusts = [fid.inputs.index("gust_u"), fid.inputs.index("gust_w")]
        for cell, value in zip(row[1:], (
                red.reduction.error_bound, r.nu_gap_mimo.value,
                err[np.ix_(tips, control)].max(), err[np.ix_(tips, gusts)].max(),
                err[fid.outputs.index("top_tension")].max()), strict=True):
            assert _close(cell, value), (row, cell, value)  # to the printed digits


def test_a_circles_envelope_adds_the_turn_radius_and_says_what_is_missing():
    """On a circle the envelope's grid has a third axis, the turn radius; each point is
    the circle's own fidelity (turn_rate an input, tip_lateral an output).  A tight orbit
    on a long cable has no turn-matched pendulum: improved is unavailable, with the
    reason, and single and the cable still come."""
    from towcable.analysis.envelope import envelope
    from towcable.analysis.fidelity import fidelity
    from towcable.case.errors import InputError

    case = case_with(tow={"path": "circle", "turn_radius": 600.0},
                     cable={"length": 3000.0, "elements": 8})
    alone = fidelity(case)
    assert "improved" in alone.unavailable and "improved" not in alone.models
    assert set(alone.models) == {"single", "multi"}
    assert "turn_rate" in alone.inputs and "tip_lateral" in alone.outputs
    assert alone.mimo_inputs == ("aircraft_acceleration", "reel_acceleration", "turn_rate")
    env = envelope(case, speeds=[45.0], lengths=[3000.0], radii=[600.0, 900.0])
    assert env.gaps["single"].shape == (1, 1, 2)
    assert {row["turn_radius_m"] for row in env.rows} == {600.0, 900.0}
    assert env.gaps["single"][0, 0, 0] == pytest.approx(
        alone.models["single"].nu_gap_mimo.value, rel=1e-9)
    assert any(key.startswith("improved at") for key in env.unavailable)
    with pytest.raises(InputError, match="a plane case has no turn radius"):
        envelope(tc.builtin_case(), radii=[1000.0])


def test_a_single_links_gust_response_is_bound_to_its_angle():
    """docs/fidelity.md: at a steady tow a single link's tip answers gusts along a circle,
    so its RMS behind over below is cot(theta_E) (to round-off) whatever the field; the
    cable's is 1.015 at 45 m/s and 0.718 at 60 m/s (Table 1, n = 10, 3000 m, Dryden,
    spectral), so the best rescaled single link is -3.1/+3.2 % and -8.7/+9.5 % off."""
    from towcable.analysis.spectral_gusts import spectral_response

    for speed, cot_improved, cable_ratio, best in ((45.0, 0.954, 1.015, (-0.031, 0.032)),
                                                  (60.0, 0.598, 0.718, (-0.087, 0.095))):
        case = case_with(tow={"altitude": 3000.0, "speed": speed}, cable={"elements": 10},
                         maneuver={"duration": 600.0, "aircraft_acceleration": []},
                         environment={"turbulence": {"model": "dryden",
                                                     "intensity": "light"}})
        ratios = {}
        for model in ("single", "improved", "multi"):
            lm = linearize(case, model)
            rms = spectral_response(case, lm).rms
            ratios[model] = rms["tip_behind"] / rms["tip_below"]
            if model != "multi":
                cot = 1.0 / math.tan(lm.operating_point.theta)
                assert ratios[model] == pytest.approx(cot, rel=1e-12), model
        assert ratios["improved"] == pytest.approx(cot_improved, abs=6e-4)
        assert ratios["multi"] == pytest.approx(cable_ratio, abs=6e-4)
        mismatch = math.sqrt(ratios["improved"] / ratios["multi"])
        assert (mismatch - 1.0, 1.0 / mismatch - 1.0) == pytest.approx(best, abs=6e-4)
