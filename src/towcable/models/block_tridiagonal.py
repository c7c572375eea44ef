"""Block-tridiagonal linear algebra for the lumped-mass cable (numba kernels).

The cable's Jacobian couples each node only to its neighbours, so with the state stored
node after node it is block-tridiagonal with ``b x b`` blocks (``b = 4``; the coloured
finite-difference Jacobian is in :mod:`towcable.models.multi_link_solver`).  Here:

* :func:`factor` / :func:`solve` — block LU (block Thomas algorithm) of ``I - c J``, with
  partial pivoting inside each diagonal block; cost linear in the number of nodes.

Storage: ``lower[i]`` couples block row ``i`` to column ``i - 1``, ``diag[i]`` to ``i``,
``upper[i]`` to ``i + 1`` (``lower[0]`` and ``upper[-1]`` unused).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def lu_small(a: FloatArray, piv: IntArray) -> bool:
    """In-place LU with partial pivoting of a small dense matrix; False if singular."""
    m = a.shape[0]
    for k in range(m):
        p = k
        big = abs(a[k, k])
        for r in range(k + 1, m):
            if abs(a[r, k]) > big:
                big = abs(a[r, k])
                p = r
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for c in range(m):
                tmp = a[k, c]
                a[k, c] = a[p, c]
                a[p, c] = tmp
        inv = 1.0 / a[k, k]
        for r in range(k + 1, m):
            a[r, k] *= inv
            f = a[r, k]
            if f != 0.0:
                for c in range(k + 1, m):
                    a[r, c] -= f * a[k, c]
    return True


@njit(cache=True)
def lu_solve_small(lu: FloatArray, piv: IntArray, b: FloatArray) -> None:
    """Solve in place with a factor from :func:`lu_small`."""
    m = lu.shape[0]
    for k in range(m):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for r in range(1, m):
        s = b[r]
        for c in range(r):
            s -= lu[r, c] * b[c]
        b[r] = s
    for r in range(m - 1, -1, -1):
        s = b[r]
        for c in range(r + 1, m):
            s -= lu[r, c] * b[c]
        b[r] = s / lu[r, r]


@njit(cache=True)
def factor(lower: FloatArray, diag: FloatArray, upper: FloatArray, scale: float,
           lu: FloatArray, piv: IntArray, gain: FloatArray) -> bool:
    """Block LU of ``I - scale * J`` for ``J`` given by its three block diagonals.

    Fills ``lu``/``piv`` (the LU of each Schur complement) and ``gain`` (its inverse
    times the block above).  Returns False if a pivot block is singular.
    """
    nb = diag.shape[0]
    b = diag.shape[1]
    col = np.empty(b)
    for i in range(nb):
        s = lu[i]
        for r in range(b):
            for c in range(b):
                s[r, c] = -scale * diag[i, r, c]
            s[r, r] += 1.0
        if i > 0:
            # S_i = D_i - L_i G_{i-1}, with L_i = -scale * lower[i]
            for r in range(b):
                for c in range(b):
                    acc = 0.0
                    for k in range(b):
                        acc += lower[i, r, k] * gain[i - 1, k, c]
                    s[r, c] += scale * acc
        if not lu_small(s, piv[i]):
            return False
        if i < nb - 1:
            for c in range(b):
                for r in range(b):
                    col[r] = -scale * upper[i, r, c]
                lu_solve_small(s, piv[i], col)
                for r in range(b):
                    gain[i, r, c] = col[r]
    return True


@njit(cache=True)
def solve(lower: FloatArray, scale: float, lu: FloatArray, piv: IntArray, gain: FloatArray,
          rhs: FloatArray) -> None:
    """Solve ``(I - scale J) x = rhs`` in place with the factor from :func:`factor`."""
    nb = lu.shape[0]
    b = lu.shape[1]
    z = np.empty(b)
    for i in range(nb):
        for r in range(b):
            acc = rhs[i * b + r]
            if i > 0:
                for k in range(b):
                    acc += scale * lower[i, r, k] * rhs[(i - 1) * b + k]
            z[r] = acc
        lu_solve_small(lu[i], piv[i], z)
        for r in range(b):
            rhs[i * b + r] = z[r]
    for i in range(nb - 2, -1, -1):
        for r in range(b):
            acc = 0.0
            for k in range(b):
                acc += gain[i, r, k] * rhs[(i + 1) * b + k]
            rhs[i * b + r] -= acc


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
