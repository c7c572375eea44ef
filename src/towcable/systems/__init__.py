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

from collections.abc import Mapping
from typing import TYPE_CHECKING, Protocol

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


class System(Protocol):
    """What the simulator needs from a model."""

    @property
    def name(self) -> str: ...

    @property
    def default_method(self) -> str: ...

    def initial_state(self) -> FloatArray: ...

    def max_step(self) -> float:
        """The largest step that keeps the integrator inside its stability region [s]."""
        ...

    def rhs(self, t: float, y: FloatArray) -> FloatArray: ...

    def jacobian_sparsity(self) -> csr_matrix | None: ...

    def banded(self) -> tuple[int, int] | None: ...

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """Named outputs of states ``y`` (shape ``(n_state, n_t)``) at times ``t``."""
        ...

    def next_rebuild(self, t: float) -> float:
        """The first time after ``t`` at which :meth:`rebuild` must be called (or inf)."""
        ...

    def rebuild(self, t: float, y: FloatArray) -> tuple[System, FloatArray]: ...

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """A failure found in a batch of outputs (e.g. a slack element), or ``""``."""
        ...
