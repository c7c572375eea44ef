"""Block-tridiagonal linear algebra for the lumped-mass cable (numba kernels).

The cable's Jacobian couples each node only to its neighbours, so with the state stored
node after node it is block-tridiagonal with ``b x b`` blocks (``b = 4`` in the plane, 6 in
3-D; the coloured finite-difference Jacobian is in
:mod:`towcable.kernels.multi_link_solver`).  Here:

* :func:`factor` / :func:`solve` — block LU (block Thomas algorithm) of ``I - c J``; the
  Schur complement of each diagonal block is stored *inverted* (Gauss-Jordan with partial
  pivoting), so that a solve is matrix-vector products only.  The block size is made a
  compile-time constant (``numba.literally``): the fixed-size loops are unrolled, which
  halves the cost of a solve, the integrators' most frequent operation.

Storage: ``lower[i]`` couples block row ``i`` to column ``i - 1``, ``diag[i]`` to ``i``,
``upper[i]`` to ``i + 1`` (``lower[0]`` and ``upper[-1]`` unused).  With
``A = I - c J``: ``S_0 = A_00``, ``G_i = S_i^-1 A_(i,i+1)``,
``S_i = A_ii - A_(i,i-1) G_(i-1)``; ``inv[i] = S_i^-1`` and ``gain[i] = G_i``.
"""

from __future__ import annotations

import numpy as np
from numba import literally, njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@njit(cache=True)
def invert_small(a: FloatArray, out: FloatArray, work: FloatArray, m: int) -> bool:
    """``out = a^-1`` for an ``m x m`` matrix by Gauss-Jordan with partial pivoting;
    ``work`` is scratch of the same shape.  False if ``a`` is singular."""
    for r in range(m):
        for c in range(m):
            work[r, c] = a[r, c]
            out[r, c] = 1.0 if r == c else 0.0
    for k in range(m):
        p = k
        big = abs(work[k, k])
        for r in range(k + 1, m):
            if abs(work[r, k]) > big:
                big = abs(work[r, k])
                p = r
        if big == 0.0:
            return False
        if p != k:
            for c in range(m):
                tmp = work[k, c]
                work[k, c] = work[p, c]
                work[p, c] = tmp
                tmp = out[k, c]
                out[k, c] = out[p, c]
                out[p, c] = tmp
        inv = 1.0 / work[k, k]
        for c in range(m):
            work[k, c] *= inv
            out[k, c] *= inv
        for r in range(m):
            if r != k:
                f = work[r, k]
                for c in range(m):
                    work[r, c] -= f * work[k, c]
                    out[r, c] -= f * out[k, c]
    return True


@njit(cache=True)
def factor_blocks(lower: FloatArray, diag: FloatArray, upper: FloatArray, scale: float,
            inv: FloatArray, gain: FloatArray, b: int) -> bool:
    """Block LU of ``I - scale J`` for any block size ``b`` (see :func:`factor`)."""
    literally(b)
    nb = diag.shape[0]
    s = np.empty((b, b))
    work = np.empty((b, b))
    for i in range(nb):
        for r in range(b):
            for c in range(b):
                s[r, c] = -scale * diag[i, r, c]
            s[r, r] += 1.0
        if i > 0:
            # S_i = A_ii - A_(i,i-1) G_(i-1), with A_(i,i-1) = -scale * lower[i]
            for r in range(b):
                for k in range(b):
                    w = scale * lower[i, r, k]
                    for c in range(b):
                        s[r, c] += w * gain[i - 1, k, c]
        if not invert_small(s, inv[i], work, b):
            return False
        if i < nb - 1:
            for r in range(b):
                for c in range(b):
                    acc = 0.0
                    for k in range(b):
                        acc += inv[i, r, k] * upper[i, k, c]
                    gain[i, r, c] = -scale * acc
    return True


@njit(cache=True)
def solve_blocks(lower: FloatArray, scale: float, inv: FloatArray, gain: FloatArray,
           rhs: FloatArray, b: int) -> None:
    """Solve with :func:`factor_blocks`' factor, in place (any block size)."""
    literally(b)
    nb = inv.shape[0]
    z = np.empty(b)
    for i in range(nb):
        o = i * b
        for r in range(b):
            z[r] = rhs[o + r]
        if i > 0:
            for r in range(b):
                acc = 0.0
                for k in range(b):
                    acc += lower[i, r, k] * rhs[o - b + k]
                z[r] += scale * acc
        for r in range(b):
            acc = 0.0
            for k in range(b):
                acc += inv[i, r, k] * z[k]
            rhs[o + r] = acc
    for i in range(nb - 2, -1, -1):
        o = i * b
        for r in range(b):
            acc = 0.0
            for k in range(b):
                acc += gain[i, r, k] * rhs[o + b + k]
            rhs[o + r] -= acc


@njit(cache=True)
def factor(lower: FloatArray, diag: FloatArray, upper: FloatArray, scale: float,
           inv: FloatArray, gain: FloatArray) -> bool:
    """Block LU of ``I - scale * J`` for ``J`` given by its three block diagonals.

    Fills ``inv`` (the inverse of each Schur complement) and ``gain`` (that inverse times
    the block above).  Returns False if a pivot block is singular.  Block sizes 4 and 6
    (the plane and the 3-D cable) are compiled.
    """
    if diag.shape[1] == 4:
        return factor_blocks(lower, diag, upper, scale, inv, gain, 4)
    if diag.shape[1] == 6:
        return factor_blocks(lower, diag, upper, scale, inv, gain, 6)
    raise ValueError("block size must be 4 (plane cable) or 6 (3-D cable)")


@njit(cache=True)
def solve(lower: FloatArray, scale: float, inv: FloatArray, gain: FloatArray,
          rhs: FloatArray) -> None:
    """Solve ``(I - scale J) x = rhs`` in place with the factor from :func:`factor`."""
    if inv.shape[1] == 4:
        solve_blocks(lower, scale, inv, gain, rhs, 4)
    elif inv.shape[1] == 6:
        solve_blocks(lower, scale, inv, gain, rhs, 6)
    else:
        raise ValueError("block size must be 4 (plane cable) or 6 (3-D cable)")


@njit(cache=True)
def matvec(lower: FloatArray, diag: FloatArray, upper: FloatArray, x: FloatArray
           ) -> FloatArray:
    """``J x`` for a block-tridiagonal ``J`` (for tests and residuals)."""
    nb, b = diag.shape[0], diag.shape[1]
    out = np.zeros(nb * b)
    for i in range(nb):
        for r in range(b):
            acc = 0.0
            for c in range(b):
                acc += diag[i, r, c] * x[i * b + c]
                if i > 0:
                    acc += lower[i, r, c] * x[(i - 1) * b + c]
                if i < nb - 1:
                    acc += upper[i, r, c] * x[(i + 1) * b + c]
            out[i * b + r] = acc
    return out
