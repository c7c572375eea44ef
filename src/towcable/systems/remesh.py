"""Re-meshing the reeled cable without ringing it: after the top element splits or merges
(:meth:`towcable.systems.multi.MultiLinkSystem.rebuild`), the nodes are settled so that
their accelerations, and the top nodes' jerks, are the cable's before the re-mesh."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from towcable.systems.multi import MultiLinkSystem

FloatArray = NDArray[np.float64]


#: Nodes at the top whose velocities are adjusted after a re-mesh so that their jerks
#: are the cable's before it (the new node and the one below; the kick is there).
RATE_MATCHED_NODES = 2


def jerk(system: MultiLinkSystem, t: float, y: FloatArray, eps: float = 1e-5,
          f: FloatArray | None = None) -> FloatArray:
    """Time derivative of the right-hand side along the motion, ``d f(t, y(t)) / dt``, by
    central differences (second order; an error of ~1e-7 of the accelerations' rates);
    ``f`` is the right-hand side at ``(t, y)`` if already known."""
    if f is None:
        f = system.rhs(t, y)
    return (system.rhs(t + eps, y + eps * f) - system.rhs(t - eps, y - eps * f)) / (2 * eps)


def settle_with_rates(system: MultiLinkSystem, t: float, y: FloatArray,
                       targets: FloatArray, jerk_targets: FloatArray) -> FloatArray:
    """A re-mesh that rings the cable as little as it can: positions settled to the
    accelerations ``targets`` (:func:`settle`), then the velocities of the top
    :data:`RATE_MATCHED_NODES` nodes set so that their jerks are ``jerk_targets`` (a
    small Newton solve), then the positions settled again.

    Matching accelerations alone leaves the re-lumped top element's tension rate wrong,
    and the jerks of the top nodes off by 10^2-10^4 times their size.  Resolving the
    ring that starts to rtol 1e-8 made a payout at n = 500 cost 3.3 times the same
    maneuver without the reel.  The correction is local: it pushes part of the mismatch
    to the next node down (the final position settle undoes some of it), but what is left
    rings far less.  Payout alone at n = 500 went from 259 000 to 93 000 right-hand
    sides (68 000 with no re-meshing at all); benchmarks/reel.py has the table.
    """
    d = system.dims
    state = settle(system, t, y, targets)
    if RATE_MATCHED_NODES == 0:
        return state
    rows = slice(0, RATE_MATCHED_NODES)
    speeds = np.concatenate([[2 * d * j + d + c for c in range(d)]
                             for j in range(RATE_MATCHED_NODES)])
    goal = jerk_targets[rows].ravel()

    def residual(z: FloatArray) -> FloatArray:
        return jerk(system, t, z).reshape(-1, 2 * d)[rows, d:].ravel() - goal

    r = residual(state)
    start = float(np.max(np.abs(r)))
    h = 1e-6
    for _ in range(4):
        jac = np.empty((speeds.size, speeds.size))
        for col, k in enumerate(speeds):
            perturbed = state.copy()
            perturbed[k] += h
            jac[:, col] = (residual(perturbed) - r) / h
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            break
        trial = state.copy()
        trial[speeds] += step
        r_trial = residual(trial)
        if not np.all(np.isfinite(r_trial)) or np.max(np.abs(r_trial)) >= np.max(np.abs(r)):
            break
        state, r = trial, r_trial
    if float(np.max(np.abs(r))) >= start:
        return state
    # The velocity change moved the accelerations a little (damping, drag): settle again.
    return settle(system, t, state, targets)


def settle(system: MultiLinkSystem, t: float, y: FloatArray, targets: FloatArray,
            iterations: int = 8) -> FloatArray:
    """Move every node so that its acceleration is ``targets[j]`` [m/s^2], velocities kept.

    Newton on the positions: the accelerations depend on the positions of a node and its
    two neighbours only, so the Jacobian (d x d blocks, block-tridiagonal, d = 2 or 3
    positions per node) takes 3 d coloured finite-difference right-hand sides and a
    banded solve, O(n) per iteration.
    The moves are the sags the re-distributed weight and drag call for (millimetres to
    centimetres for Table 1).  Returns the iterate with the smallest residual (the state
    as given if none improves on it).
    """
    from scipy.linalg import solve_banded  # only when the reel re-meshes

    d = system.dims
    nodes = y.size // (2 * d)
    pos = np.concatenate([[2 * d * j + c for c in range(d)] for j in range(nodes)])
    goal = targets.ravel()
    h = 1e-8 * max(1.0, float(np.max(np.abs(y[pos]))))
    state = y.copy()
    width = 2 * d - 1  # sub- and super-diagonals of d x d block-tridiagonal

    def residual(z: FloatArray) -> FloatArray:
        return system.rhs(t, z)[pos + d] - goal

    r = residual(state)
    best, best_norm = y.copy(), float(np.max(np.abs(r)))
    for _ in range(iterations):
        band = np.zeros((2 * width + 1, d * nodes))  # solve_banded layout
        for colour in range(3):
            for comp in range(d):
                perturbed = state.copy()
                columns = [d * j + comp for j in range(colour, nodes, 3)]
                perturbed[pos[columns]] += h
                dr = (residual(perturbed) - r) / h
                for col in columns:
                    j = col // d
                    for row in range(max(0, d * j - d), min(d * nodes, d * j + 2 * d)):
                        band[width + row - col, col] = dr[row]
        try:
            step = solve_banded((width, width), band, -r)
        except (np.linalg.LinAlgError, ValueError):
            break
        if not np.all(np.isfinite(step)):
            break
        state[pos] += step
        r = residual(state)
        norm = float(np.max(np.abs(r)))
        if not np.isfinite(norm) or norm >= best_norm:
            break  # no longer improving: round-off or finite-difference floor
        best, best_norm = state.copy(), norm
        if norm <= 1e-9 * (1.0 + float(np.max(np.abs(goal)))):
            break
    return best
