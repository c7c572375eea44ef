"""Many runs of a simple model without per-run Python overhead (optimisation loops).

``run_batch(case, model, parameters={...})`` runs the single-link or improved model of
``case`` once per parameter set, all in one compiled loop (the same Dormand-Prince
kernel, step for step, as :func:`towcable.api.run`); ``run_batch(case, model,
maneuvers=[...])`` runs it once per input history, one compiled call each.

Parameters (arrays of one length, or scalars): ``p1e`` (the constant part of p1, eq. 21),
``p2``, ``k1``, ``k2`` (eq. 21), ``payload.mass``, ``payload.drag_area``,
``payload.drag_coefficient``, ``environment.air_density``, ``environment.gravity``.  For
the improved model a changed payload or air re-matches it to the multi-link statics
(eqs. 11, 19) per run unless ``p1e`` and ``p2`` are given.  Each run starts at its own
equilibrium (eq. 7).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.case.maneuver import Maneuver
from towcable.kernels import single_link_solver as solver
from towcable.matching import plane as matching
from towcable.simulation.simulate import SimulationOptions, run_cuts, sample_grid
from towcable.systems.single import SingleLinkSystem

FloatArray = NDArray[np.float64]
PHYSICAL = ("payload.mass", "payload.drag_area", "payload.drag_coefficient",
            "environment.air_density", "environment.gravity")
MATCHING = ("p1e", "p2", "k1", "k2")


@dataclass(frozen=True)
class BatchResult:
    """Tip histories of every run, shape ``(runs, n_t)`` [m, rad]."""

    t: FloatArray
    tip_behind: FloatArray
    tip_below: FloatArray
    theta: FloatArray
    length: FloatArray  # the model's own length l = L (1 + p2)
    status: NDArray[np.int64]
    nfev: NDArray[np.int64]

    @property
    def success(self) -> NDArray[np.bool_]:
        """Whether every run reached its end."""
        return self.status == solver.SUCCESS


def _grid(case: Case, opts: SimulationOptions) -> tuple[FloatArray, FloatArray]:
    end = case.maneuver.duration
    edges = np.concatenate([[0.0], run_cuts(case.profile().breakpoints(), end)])
    return sample_grid(end, opts.output_interval), edges


def _result(grid: FloatArray, samples: FloatArray, status: Any, nfev: Any) -> BatchResult:
    theta, length = samples[..., 2], samples[..., 4]
    return BatchResult(grid, length * np.sin(theta), length * np.cos(theta), theta, length,
                       np.asarray(status, dtype=np.int64), np.asarray(nfev, dtype=np.int64))


def run_batch(case: Case, model: Literal["single", "improved"] = "single",
              parameters: Mapping[str, ArrayLike] | None = None,
              maneuvers: Sequence[Maneuver | Mapping[str, Any]] | None = None,
              options: SimulationOptions | None = None) -> BatchResult:
    """Run ``model`` over parameter sets or over maneuvers (see the module docstring)."""
    if model not in ("single", "improved"):
        raise InputError(f"model = {model!r}: run_batch takes single or improved")
    if (parameters is None) == (maneuvers is None):
        raise InputError("give either parameters or maneuvers")
    opts = options or SimulationOptions()
    if maneuvers is not None:
        return _maneuvers(case, model, maneuvers, opts)
    assert parameters is not None
    unknown = sorted(set(parameters) - set(PHYSICAL) - set(MATCHING))
    if unknown:
        raise InputError(f"unknown parameter {unknown[0]!r}; allowed: "
                         f"{', '.join(PHYSICAL + MATCHING)}")
    values = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in parameters.items()}
    runs = max(v.size for v in values.values())
    for key, v in values.items():
        if v.size not in (1, runs) or not np.all(np.isfinite(v)):
            raise InputError(f"{key}: {v.size} finite values needed (or one), got {v.size}")
    column = {k: np.broadcast_to(v, runs) for k, v in values.items()}
    base = SingleLinkSystem(case) if model == "single" else matching.improved_system(case)
    polys, _ = base.compiled_inputs()
    p = case.payload
    env = case.environment

    def get(key: str, default: float) -> FloatArray:
        return np.array(column[key], dtype=float) if key in column else np.full(runs, default)

    mass = get("payload.mass", p.mass)
    area = get("payload.drag_area", p.drag_area)
    cd = get("payload.drag_coefficient", p.drag_coefficient)
    rho = get("environment.air_density", env.air_density)
    g = get("environment.gravity", env.gravity)
    mu = np.full(runs, case.lumped_mass_per_length)
    gain_on = model == "improved"
    if model == "improved":
        point = matching.match_equilibrium(case)
        p1e, p2 = get("p1e", point.p1e), get("p2", point.p2)
        physical = any(k in column for k in PHYSICAL)
        if physical and not ("p1e" in column and "p2" in column):
            for r in range(runs):  # re-match each run to its own multi-link statics
                changed = case.updated({"payload": {"mass": mass[r], "drag_area": area[r],
                                                    "drag_coefficient": cd[r]},
                                        "environment": {"air_density": rho[r],
                                                        "gravity": g[r]}})
                m = matching.match_equilibrium(changed)
                p1e[r] = column["p1e"][r] if "p1e" in column else m.p1e
                p2[r] = column["p2"][r] if "p2" in column else m.p2
        k1, k2 = get("k1", case.matching.k1), get("k2", case.matching.k2)
    else:
        p1e, p2 = get("p1e", 0.0), get("p2", 0.0)
        k1, k2 = get("k1", 1.0), get("k2", 0.0)
    drag = 0.5 * rho * area * cd
    scale = 1.0 + p2
    length0 = case.cable.length * scale
    theta0 = np.arctan2(drag * (1.0 + p1e) * case.tow.speed**2, (mass + mu * length0) * g)
    y0 = np.zeros((runs, 6))
    y0[:, 1], y0[:, 2], y0[:, 4] = case.tow.speed, theta0, length0
    # Each run's largest step as SingleLinkSystem.max_step gives it: 1/20 of its own
    # pendulum period (so that a batch run is step for step the single run).
    max_step = (np.full(runs, opts.max_step) if opts.max_step is not None
                else 2 * np.pi * np.sqrt(length0 / np.maximum(g, 1e-9)) / 20.0)
    params = np.column_stack([g, drag, mass, mu, k1, k2, scale, max_step])
    grid, edges = _grid(case, opts)
    u1x, u1c, u2x, u2c, p1x, _, lx, lc, gx, gc, field = polys
    samples, status, nfev = solver.integrate_parameter_sets(
        y0, params, p1e, gain_on, edges, grid, 1e-2, opts.rtol, opts.atol,
        u1x, u1c, u2x, u2c, p1x, lx, lc, gx, gc, field)
    return _result(grid, samples, status, nfev)


def _maneuvers(case: Case, model: str, maneuvers: Sequence[Maneuver | Mapping[str, Any]],
               opts: SimulationOptions) -> BatchResult:
    """One compiled call per input history; only the input polynomials change per run
    (the start, the constants and p1 are the base case's)."""
    base = SingleLinkSystem(case) if model == "single" else matching.improved_system(case)
    polys, consts = base.compiled_inputs()
    y0, speed, length = base.initial_state(), case.tow.speed, case.cable.length
    floor = 0.01 * length
    chosen = [m if isinstance(m, Maneuver) else Maneuver.model_validate(m) for m in maneuvers]
    if len({m.duration for m in chosen}) != 1:
        raise InputError("maneuvers: every input history needs the same duration")
    duration = chosen[0].duration
    grid = sample_grid(duration, opts.output_interval)
    max_step = opts.max_step if opts.max_step is not None else base.max_step()
    rows, statuses, counts = [], [], []
    for k, maneuver in enumerate(chosen):
        profile = maneuver.profile(speed, length)
        for name, low in (("speed", 0.0), ("length", floor)):  # as Case validates
            value, when = profile.minimum(name)  # type: ignore[arg-type]
            if value <= low:
                raise InputError(f"maneuvers[{k}] drives the {name} to {value:.4g} at "
                                 f"t = {when:.4g} s; it must stay > {low:.4g}")
        edges = np.concatenate([[0.0], run_cuts(profile.breakpoints(), duration)])
        run_polys = (profile.aircraft_acceleration.x, profile.aircraft_acceleration.c,
                     profile.reel_acceleration.x, profile.reel_acceleration.c, *polys[4:])
        samples, status, nfev = solver.integrate_grid(y0, edges, grid, 1e-2, opts.rtol,
                                                      opts.atol, max_step, run_polys, consts)
        rows.append(samples)
        statuses.append(status)
        counts.append(nfev)
    return _result(grid, np.stack(rows), statuses, counts)
