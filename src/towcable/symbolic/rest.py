"""The state at rest of a simple model's CasADi vector field: one Newton for the plane
model's steady tow and the turn model's steady orbit."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def rest_state(f: Callable[[Any, Any], Any], x: FloatArray, unknowns: Sequence[int],
               equations: Sequence[int], inputs: FloatArray, iterations: int = 60,
               tolerance: float = 1e-13, h: float = 1e-7) -> FloatArray:
    """``x`` with its ``unknowns`` (the angles) moved until the ``equations`` components
    of ``f(x, inputs)`` (the angular accelerations) vanish.

    Newton with a forward-difference Jacobian (step ``h``), from ``x`` as given; it stops
    after ``iterations``, when the residual is below ``tolerance``, when a step is below
    1e-15 or when the residual turns non-finite.  The caller checks the residual: a model
    with no rest state here returns the last iterate.
    """
    x = np.array(x, dtype=float)
    rows, cols = list(equations), list(unknowns)

    def residual(z: FloatArray) -> FloatArray:
        return np.array(f(z, inputs), dtype=float).ravel()[rows]

    for _ in range(iterations):
        g = residual(x)
        if not np.all(np.isfinite(g)) or np.max(np.abs(g)) < tolerance:
            break
        jac = np.empty((len(rows), len(cols)))
        for j, k in enumerate(cols):
            shifted = x.copy()
            shifted[k] += h
            jac[:, j] = (residual(shifted) - g) / h
        step = np.linalg.solve(jac, -g)
        x[cols] += step
        if np.max(np.abs(step)) < 1e-15:
            break
    return x
