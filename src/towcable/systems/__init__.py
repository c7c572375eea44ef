"""ODE systems built from a case: what :func:`towcable.simulation.simulate.simulate` integrates.

A system is immutable.  It knows its initial state, its right-hand side, how the
integrator should treat it (default method, Jacobian sparsity), the named outputs of a
batch of states, and the times at which it must be rebuilt (the multi-link cable
re-meshes when the reel moves).  Every output is in SI units, named from the physics:
``tip_behind`` and ``tip_below`` are metres behind and below the aircraft.

Plane and 3-D side by side: ``single`` (the single-link model, plane) and
``pendulum_3d`` (the spherical pendulum, 3-D); ``multi`` (the lumped-mass cable, plane;
``remesh`` settles it after the reel splits or merges an element) and ``multi_3d`` (the
3-D cable along the case's path).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from scipy.sparse import csr_matrix

FloatArray = NDArray[np.float64]

#: Output names every system provides (per sample), with units.
COMMON_OUTPUTS: Mapping[str, str] = {
    "tip_behind": "m",
    "tip_below": "m",
    "tip_behind_rate": "m/s",
    "tip_below_rate": "m/s",
    "tip_behind_acceleration": "m/s^2",
    "tip_below_acceleration": "m/s^2",
    "theta": "rad",
    "chord_length": "m",
    "cable_length": "m",
    "speed": "m/s",
    "aircraft_acceleration": "m/s^2",
    "reel_acceleration": "m/s^2",
}


@dataclass(frozen=True)
class CompiledSolution:
    """One piece of a run (compiled or scipy): samples, final state, counters."""

    t: FloatArray
    y: FloatArray  # (n_state, n_samples)
    y_end: FloatArray
    status: int  # 0 on success (the kernels' step_control.SUCCESS)
    message: str
    nfev: int
    steps: int
    rejected: int
    h_next: float
    t_reached: float

    @property
    def success(self) -> bool:
        """Whether the piece reached its end."""
        return self.status == 0


class System(Protocol):
    """Everything the simulator and the closed loop use of a model; nothing is probed.

    :class:`SystemBase` gives the defaults a model need not restate."""

    #: towcable's compiled integrators that :meth:`integrate_compiled` runs (empty: none)
    compiled_methods: ClassVar[tuple[str, ...]]
    #: whether the compiled kernel estimates its first step after a breakpoint
    estimates_restart_step: ClassVar[bool]
    #: whether the system turns (3-D): then it is also a :class:`TurningSystem`
    turns: ClassVar[bool]
    #: the :class:`~towcable.simulation.result.Status` name a failure :meth:`check` finds
    #: ends the run with (``"SLACK"``, or ``"OUT_OF_DOMAIN"``)
    check_status: ClassVar[str]

    @property
    def name(self) -> str:
        """The model's name in results, files and figures."""
        ...

    @property
    def default_method(self) -> str:
        """The integrator a run uses unless told otherwise."""
        ...

    def initial_state(self) -> FloatArray:
        """The state at t = 0 (the steady tow or orbit)."""
        ...

    def max_step(self) -> float:
        """The largest step that keeps the integrator inside its stability region [s]."""
        ...

    def maneuver_duration(self) -> float:
        """The run's default duration [s] (the case's maneuver)."""
        ...

    def breakpoints(self) -> FloatArray:
        """The times [s] where an input is not smooth: every run is cut there."""
        ...

    def kinks(self) -> FloatArray:
        """The breakpoints where an input's derivatives jump, where a kernel that
        estimates its restart step does so (a knot of a smooth input is not one)."""
        ...

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` at ``t``."""
        ...

    def chunk_rhs(self, t0: float, t1: float) -> Callable[[float, FloatArray], FloatArray]:
        """The right-hand side with the inputs of the segment ``[t0, t1]`` (one-sided at
        its ends), for scipy's integrators."""
        ...

    def jacobian_sparsity(self) -> csr_matrix | None:
        """The Jacobian's sparsity for scipy's implicit methods, or None."""
        ...

    def banded(self) -> tuple[int, int] | None:
        """The Jacobian's lower and upper bandwidths for LSODA, or None."""
        ...

    def integrate_compiled(self, t0: float, t1: float, y0: FloatArray, t_eval: FloatArray,
                           rtol: float, atol: float, max_step: float, h0: float,
                           method: str | None = None, monitor: FloatArray | None = None
                           ) -> CompiledSolution:
        """One piece ``[t0, t1]`` (no breakpoint inside) with the model's own integrator;
        ``monitor`` is :meth:`slack_monitor`'s, carried through the run."""
        ...

    def integrate_whole(self, edges: FloatArray, grid: FloatArray, rtol: float,
                        atol: float, max_step: float, h0: float, method: str | None = None,
                        monitor: FloatArray | None = None
                        ) -> tuple[FloatArray, FloatArray, int, int] | None:
        """The whole run in one call (states, kernel outputs, status, n_rhs), or None if
        the model has none for this case."""
        ...

    def slack_monitor(self) -> FloatArray | None:
        """A new run's slack monitor (:mod:`towcable.kernels.slack_events`), or None for a
        model without elastic elements."""
        ...

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """Named outputs of states ``y`` (shape ``(n_state, n_t)``) at times ``t``."""
        ...

    def node_states(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray] | None:
        """Every node's position, velocity and tension (a cable), or None."""
        ...

    def driven(self, profile: Any) -> System:
        """The same model under other inputs (a closed loop's hold)."""
        ...

    def next_rebuild(self, t: float) -> float:
        """The first time after ``t`` at which :meth:`rebuild` must be called (or inf)."""
        ...

    def rebuild(self, t: float, y: FloatArray) -> tuple[System, FloatArray]:
        """The re-meshed system and its state at ``t`` (the reel's split or merge)."""
        ...

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """A failure found in a batch of outputs (e.g. a slack element), or ``""``."""
        ...


class TurningSystem(System, Protocol):
    """A 3-D system (``turns``): what a closed loop also needs to turn it."""

    def hold(self, t0: float, t1: float, speed: float, length: float, reel_rate: float,
             u1: float, u2: float, turn_rate: float, heading: float, distance: float,
             east: float, north: float) -> Any:
        """The inputs over a hold at the given commands."""
        ...

    def path_turn_rate(self, t: float, speed: float) -> float:
        """The turn rate [rad/s] of the case's path at ``t``."""
        ...

    def turn_jump(self, y: FloatArray, jump: float) -> FloatArray:
        """The state after the turn rate steps by ``jump`` [rad/s]."""
        ...


class SystemBase:
    """The defaults of :class:`System` for the models that do not say otherwise: no
    compiled integrator or one-call run, no node histories, no turning, inputs from
    ``profile`` and the duration from ``case``."""

    compiled_methods: ClassVar[tuple[str, ...]] = ()
    estimates_restart_step: ClassVar[bool] = False
    turns: ClassVar[bool] = False
    check_status: ClassVar[str] = "SLACK"
    case: Any
    profile: Any

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` at ``t`` (each model defines it)."""
        raise NotImplementedError

    def maneuver_duration(self) -> float:
        """The case's maneuver duration [s]."""
        return float(self.case.maneuver.duration)

    def breakpoints(self) -> FloatArray:
        """The input profile's breakpoints [s]."""
        return np.asarray(self.profile.breakpoints(), dtype=float)

    def kinks(self) -> FloatArray:
        """The input profile's kinks [s]."""
        return np.asarray(self.profile.kinks(), dtype=float)

    def chunk_rhs(self, t0: float, t1: float) -> Callable[[float, FloatArray], FloatArray]:
        """The right-hand side itself (its inputs are smooth inside a segment)."""
        return self.rhs

    def integrate_compiled(self, t0: float, t1: float, y0: FloatArray, t_eval: FloatArray,
                           rtol: float, atol: float, max_step: float, h0: float,
                           method: str | None = None, monitor: FloatArray | None = None
                           ) -> CompiledSolution:
        """No compiled integrator: its pieces are scipy's (``compiled_methods`` is empty)."""
        raise NotImplementedError(f"{type(self).__name__} has no compiled integrator")

    def integrate_whole(self, edges: FloatArray, grid: FloatArray, rtol: float,
                        atol: float, max_step: float, h0: float, method: str | None = None,
                        monitor: FloatArray | None = None
                        ) -> tuple[FloatArray, FloatArray, int, int] | None:
        """No one-call run."""
        return None

    def slack_monitor(self) -> FloatArray | None:
        """Nothing can go slack."""
        return None

    def node_states(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray] | None:
        """No nodes."""
        return None

    def jacobian_sparsity(self) -> csr_matrix | None:
        """No sparsity pattern (a small dense Jacobian)."""
        return None

    def banded(self) -> tuple[int, int] | None:
        """No band."""
        return None

    def next_rebuild(self, t: float) -> float:
        """Never rebuilt."""
        return math.inf

    def rebuild(self, t: float, y: FloatArray) -> tuple[Any, FloatArray]:
        """Unchanged."""
        return self, y

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """No failure to find in the outputs."""
        return ""
