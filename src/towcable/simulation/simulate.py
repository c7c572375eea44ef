"""The one place that integrates: any :class:`~towcable.systems.System` through its case.

The run is cut at every time an input is not smooth (segment ends, table points) and at
every time the system must be rebuilt (multi-link re-meshing), and the integrator is
restarted there, so no step straddles a discontinuity.  Samples are taken on a uniform
grid (``output_interval``) plus the final time; outputs are computed from the state and
the right-hand side at each sample (tip velocities and accelerations are exact, not
finite differences).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from towcable.case.errors import InputError
from towcable.kernels.step_control import SLACK_STOP
from towcable.simulation.result import NodeHistory, Result, SlackEvents, Status
from towcable.systems import CompiledSolution, System

FloatArray = NDArray[np.float64]
Method = Literal["ESDIRK43", "TRBDF2", "DOPRI5", "RK45", "DOP853", "Radau", "BDF", "LSODA"]
#: towcable's own compiled integrators, and the model each serves.
COMPILED_METHODS = {"ESDIRK43": "multi-link", "TRBDF2": "multi-link",
                    "DOPRI5": "single-link"}

ProgressCallback = Callable[[float], None]

#: The status a one-call run (``integrate_whole``) reports on success.
WHOLE_RUN_SUCCESS = 0

#: Samples integrated and reduced per piece of a long run (bounds memory).
PIECE_SAMPLES = 2000


class SimulationOptions(BaseModel):
    """How to integrate; ``None`` means the model's own default."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    method: Method | None = Field(
        None, description="ESDIRK43 or TRBDF2 (compiled, multi-link), DOPRI5 (compiled, "
        "single-link) or a solve_ivp method; None: the model's default (ESDIRK43, DOPRI5)")
    rtol: float = Field(1e-8, gt=0, lt=1, description="relative tolerance")
    atol: float = Field(1e-8, gt=0, description="absolute tolerance [SI of each state]")
    output_interval: float = Field(0.5, gt=0, description="sample spacing [s]")
    max_step: float | None = Field(None, gt=0, description="largest step [s] (None: model's)")
    store_nodes: bool = Field(False, description="keep every node's position, velocity and "
                              "element tension (multi-link)")


def simulate(
    system: System,
    duration: float | None = None,
    options: SimulationOptions | None = None,
    progress: ProgressCallback | None = None,
) -> Result:
    """Integrate ``system`` from its initial state.

    Parameters
    ----------
    system : System
        A single-link or multi-link system (see :mod:`towcable.systems`).
    duration : float, optional
        Simulated time [s]; default: the case's maneuver duration.
    options : SimulationOptions, optional
        Method and tolerances.
    progress : callable, optional
        Called with the simulated time reached after each piece of the run.

    Returns
    -------
    Result
        With ``success`` False (and the samples so far) when the integrator gives up, the
        state turns non-finite, or a cable element goes slack with ``multilink.slack =
        "fail"`` (the run stops at the instant it does).
    """
    opts = options or SimulationOptions()
    end = duration if duration is not None else system.maneuver_duration()
    if not end > 0:
        raise InputError(f"duration = {end}: must be > 0")
    method = opts.method or system.default_method
    compiled = system.compiled_methods
    if method in COMPILED_METHODS and method not in compiled:
        raise InputError(f"method {method} is towcable's compiled integrator for the "
                         f"{COMPILED_METHODS[method]} model, not for {system.name}")
    max_step = opts.max_step if opts.max_step is not None else system.max_step()
    check_output_size(end, opts.output_interval, opts.store_nodes)
    grid = sample_grid(end, opts.output_interval)
    cuts = run_cuts(system.breakpoints(), end)

    started = time.perf_counter()
    if (method in compiled and grid.size <= PIECE_SAMPLES
            and not opts.store_nodes
            and math.isinf(system.next_rebuild(0.0))):
        whole = _simulate_whole(system, method, grid, cuts, opts, max_step, started)
        if whole is not None:
            if progress is not None:
                progress(end)
            return whole
    y = system.initial_state()
    monitor = system.slack_monitor()
    times: list[FloatArray] = []
    chunks: list[dict[str, FloatArray]] = []
    nodes: list[dict[str, FloatArray]] = []
    counters = {"nfev": 0}
    h_next = 1e-2
    # A kernel that estimates its first step (h0 <= 0) gets one at each breakpoint.
    estimates_restart = system.estimates_restart_step
    kinks = run_cuts(system.kinks(), end)

    def record(sys: System, t: FloatArray, states: FloatArray) -> str:
        outputs = sys.outputs(t, states)
        times.append(t)
        chunks.append(outputs)
        block = sys.node_states(t, states) if opts.store_nodes else None
        if block is not None:
            nodes.append(block)
        return sys.check(t, outputs)

    def finish(status: Status, message: str) -> Result:
        wall = time.perf_counter() - started
        return assemble_result(system.name, times, chunks, nodes, status, message,
                               counters["nfev"], wall, y, slack_events(monitor))

    problem = record(system, np.array([0.0]), y[:, None])
    if problem:
        return finish(Status[system.check_status], problem)
    t0 = 0.0
    while t0 < end:
        if (estimates_restart and t0 > 0.0
                and np.any(np.abs(kinks - t0) <= 1e-12 * max(1.0, t0))):
            h_next = -1.0  # the inputs' derivatives jump here: the kernel estimates h
        rebuild_at = system.next_rebuild(t0)
        t_cut = min(end, rebuild_at, _next_cut(cuts, t0))
        # Long stretches go in pieces of at most PIECE_SAMPLES samples, so that memory
        # stays bounded whatever the duration (outputs are reduced piece by piece).
        inside = grid[(grid > t0) & (grid <= t_cut)]
        pieces = [inside[i:i + PIECE_SAMPLES] for i in range(0, inside.size, PIECE_SAMPLES)]
        for k, samples in enumerate(pieces or [inside]):
            t1 = float(samples[-1]) if k < len(pieces) - 1 else t_cut
            piece = integrate_piece(system, t0, t1, y, samples, opts.rtol, opts.atol,
                                    max_step, h_next, method, monitor)
            counters["nfev"] += piece.nfev
            h_next = piece.h_next
            if piece.status == SLACK_STOP:  # multilink.slack = "fail": stop at the instant
                y = piece.y_end
                record(system, np.append(piece.t, piece.t_reached),
                       np.column_stack([piece.y, y]) if piece.t.size else y[:, None])
                return finish(Status.SLACK, slack_message(piece.t_reached))
            if not piece.success:
                return finish(Status.INTEGRATOR_FAILED,
                              f"integrator {method} failed at t = {piece.t_reached:.6g} s: "
                              f"{piece.message}")
            sol_t, sol_y, y = piece.t, piece.y, piece.y_end
            if not (np.all(np.isfinite(sol_y)) and np.all(np.isfinite(y))):
                return finish(Status.NON_FINITE,
                              f"the state became non-finite before t = {t1:.6g} s")
            if samples.size:
                problem = record(system, sol_t, sol_y)
                if problem:
                    return finish(Status[system.check_status], problem)
            t0 = t1
        if t0 < end and t_cut == rebuild_at:
            system, y = system.rebuild(t0, y)
        if progress is not None:
            progress(t0)
    return finish(Status.SUCCESS, "The run reached the end of the maneuver.")


def integrate_piece(system: System, t0: float, t1: float, y: FloatArray,
                    samples: FloatArray, rtol: float, atol: float, max_step: float,
                    h_next: float, method: str, monitor: FloatArray | None = None
                    ) -> CompiledSolution:
    """One piece ``[t0, t1]`` of a run (no breakpoint or re-mesh inside), sampled at
    ``samples``: the system's own compiled integrator when ``method`` is one of its
    ``compiled_methods``, scipy's ``solve_ivp`` otherwise.  The one place a piece is
    integrated: :func:`simulate` and the closed loop both call it.  ``monitor`` (the
    run's :meth:`~towcable.systems.System.slack_monitor`) locates slack in time; scipy's
    methods do not (their runs report slack from the output samples)."""
    if method in system.compiled_methods:
        return system.integrate_compiled(t0, t1, y, samples, rtol, atol, max_step, h_next,
                                         method, monitor)
    from scipy.integrate import solve_ivp  # only for the scipy methods

    # Inputs from inside this segment, also at its ends (one-sided limits).  The end is
    # evaluated too, whether or not it is a sample: the next piece starts from there.
    ends = samples.size and samples[-1] >= t1
    evaluate = samples if ends else np.append(samples, t1)
    sol = solve_ivp(system.chunk_rhs(t0, t1), (t0, t1), y, method=method, t_eval=evaluate,
                    rtol=rtol, atol=atol, max_step=max_step,
                    **_jacobian_options(system, method, y.size))
    kept = samples.size
    reached = float(sol.t[-1]) if len(sol.t) else t0
    y_end = sol.y[:, -1] if sol.y.size else y
    return CompiledSolution(sol.t[:kept], sol.y[:, :kept], y_end, 0 if sol.success else -1,
                            str(sol.message), int(sol.nfev), 0, 0, h_next, reached)


def _simulate_whole(system: System, method: str, grid: FloatArray, cuts: FloatArray,
                    opts: SimulationOptions, max_step: float, started: float
                    ) -> Result | None:
    """A short run of a system that integrates all its segments in one compiled call
    (the simple models, the plane cable without re-meshing): no Python between segments
    or samples.  Step for step the segment-by-segment run; ``None`` (run that way
    instead, for its failure report) if the integrator fails or the state turns
    non-finite, or if the system has no one-call run for this case."""
    edges = np.concatenate([[0.0], cuts])
    monitor = system.slack_monitor()
    whole = system.integrate_whole(
        edges, grid, opts.rtol, opts.atol, max_step, 1e-2, method, monitor)
    if whole is None:
        return None
    states, extra, status, nfev = whole
    if status != WHOLE_RUN_SUCCESS or not np.all(np.isfinite(states)):
        return None
    outputs = system.outputs(grid, states, extra)  # type: ignore[call-arg]
    problem = system.check(grid, outputs)
    if problem:
        return None
    return Result(model=system.name, t=grid, outputs=outputs, success=True,
                  status=Status.SUCCESS, message="The run reached the end of the maneuver.",
                  nfev=nfev, wall_time=time.perf_counter() - started, nodes=None,
                  final_state=states[:, -1].copy(), slack=slack_events(monitor))


#: Bytes a sample of the outputs takes, per column, as a run holds them (the float, and
#: the copies made while pieces are joined).
BYTES_PER_VALUE = 24
#: Columns a run's outputs hold at most (the 3-D cable with its gusts; node histories
#: add 7 per node).
OUTPUT_COLUMNS = 48


def available_memory() -> float:
    """The memory this machine has free [bytes] (``MemAvailable``; 8 GiB if unknown)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return 8.0 * 2**30


def check_output_size(end: float, interval: float, store_nodes: bool) -> None:
    """Refuse, before anything runs, outputs that would not fit in memory: the samples
    times the columns against the memory there is."""
    samples = end / interval + 2.0
    columns = OUTPUT_COLUMNS * (8 if store_nodes else 1)
    need = samples * columns * BYTES_PER_VALUE
    have = available_memory()
    if need > 0.5 * have:
        raise InputError(
            f"duration = {end:g} s sampled every output_interval = {interval:g} s: "
            f"{samples:.3g} samples x {columns} columns need {need / 2**30:.3g} GiB, more "
            f"than half the {have / 2**30:.3g} GiB free; raise --output-interval (or "
            "shorten maneuver.duration)")


def slack_message(instant: float) -> str:
    """What a run stopped at its first slack instant says."""
    return (f"an element went slack at t = {instant:.6g} s; multilink.slack = \"fail\" "
            "stops here (\"continue\" flies through)")


def slack_events(monitor: FloatArray | None) -> SlackEvents | None:
    """The run's slack figures from its monitor (None for a model without one)."""
    return None if monitor is None else SlackEvents.from_monitor(monitor)


def sample_grid(end: float, interval: float) -> FloatArray:
    """The output samples of a run: every ``interval`` [s] from 0, and ``end``."""
    return np.append(np.arange(0.0, end, interval), end)


def run_cuts(breakpoints: FloatArray, end: float) -> FloatArray:
    """Where a run of ``end`` seconds is cut: the inputs' breakpoints before it, and
    ``end`` (a one-call run's segment edges are these after 0)."""
    return np.append(breakpoints[breakpoints < end], end)


def _next_cut(cuts: FloatArray, t: float) -> float:
    later = cuts[cuts > t + 1e-12]
    return float(later[0]) if later.size else math.inf


def _jacobian_options(system: System, method: str, size: int) -> dict[str, object]:
    if method == "LSODA":
        band = system.banded()
        if band is None:
            return {}
        return {"lband": min(band[0], size - 1), "uband": min(band[1], size - 1)}
    if method in ("BDF", "Radau"):
        sparsity = system.jacobian_sparsity()
        return {"jac_sparsity": sparsity} if sparsity is not None else {}
    return {}


def assemble_result(
    model: str,
    times: list[FloatArray],
    chunks: list[dict[str, FloatArray]],
    nodes: list[dict[str, FloatArray]],
    status: Status,
    message: str,
    nfev: int,
    wall: float,
    final_state: FloatArray,
    slack: SlackEvents | None = None,
) -> Result:
    """A :class:`Result` from the recorded pieces (outputs every piece has)."""
    t = np.concatenate(times)
    keys = [k for k in chunks[0] if all(k in c for c in chunks)]
    outputs = {k: np.concatenate([np.atleast_1d(c[k]) for c in chunks]) for k in keys}
    history = None
    if nodes:
        width = max(block["behind"].shape[0] for block in nodes)
        history = NodeHistory(**{
            key: np.concatenate([_pad(block[key], width - (key == "tension")) for block in nodes])
            for key in nodes[0]})
    return Result(
        model=model, t=t, outputs=outputs, success=status == Status.SUCCESS, status=status,
        message=message, nfev=nfev, wall_time=wall, nodes=history,
        final_state=final_state, slack=slack,
    )


def _pad(block: FloatArray, width: int) -> FloatArray:
    """(n_nodes, n_t) -> (n_t, width), NaN beyond the nodes this block has."""
    out = np.full((block.shape[1], width), np.nan)
    out[:, : block.shape[0]] = block.T
    return out
