"""Frequency responses of a linear model, channel by channel.

A :class:`Channel` is one model's transfer from some of its inputs (control inputs and
gusts) to some of its outputs, ``G(s) = C (s I - A)^-1 B(s) + D(s)``
(:mod:`towcable.control.linear_model`; ``B`` and ``D`` depend on ``s`` only through the
gusts' delays).  It keeps the states the inputs reach and the outputs see (by the
structure of ``A``, ``B`` and ``C``: a reel-acceleration channel drops the speed), so
that its poles are those of the transfer itself: the cable's modes, and the input
integrators (speed, deployed length, reel rate) that it keeps, counted as poles at
``s = 0`` exactly rather than from round-off eigenvalues of a Jordan block.

``scale`` divides each signal by a scale of its own (outputs) or multiplies (inputs):
``G_scaled = diag(1 / y_scale) G diag(u_scale)``, so that a gap is measured in units
chosen for the task (SI by default).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError
from towcable.control.linear_model import LinearModel

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: A real part this small relative to the pole's size is on the imaginary axis.
AXIS_TOLERANCE = 1e-9
#: The largest condition number of the eigenvectors for the modal evaluation.
MODAL_CONDITION = 1e8


def integrator_states(a: FloatArray) -> NDArray[np.bool_]:
    """The states that only integrate inputs and one another: rows of ``A`` zero outside
    the set (built up from the zero rows), so ``A`` is block-triangular with a nilpotent
    block on them (their poles are exactly at 0)."""
    n = a.shape[0]
    chosen = np.zeros(n, dtype=bool)
    nonzero = a != 0.0
    changed = True
    while changed:
        changed = False
        for i in np.flatnonzero(~chosen):
            # a state that feeds itself (a lag) is never one: its own column counts
            if not nonzero[i][~chosen].any():
                chosen[i] = True
                changed = True
    return chosen


def minimal_states(a: FloatArray, b: FloatArray, c: FloatArray) -> NDArray[np.intp]:
    """The states that the inputs (columns of ``b``) reach and the outputs (rows of
    ``c``) see, by the structure of ``a``, ``b`` and ``c``."""
    adjacency = a != 0.0
    fed = (np.asarray(b) != 0.0).any(axis=1)
    seen = (np.asarray(c) != 0.0).any(axis=0)
    return np.flatnonzero(_reach(adjacency, fed) & _reach(adjacency.T, seen))


def _reach(adjacency: NDArray[np.bool_], start: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """The states reachable from ``start`` along ``adjacency[i, j]`` (j feeds i)."""
    seen = start.copy()
    frontier = start.copy()
    while frontier.any():
        nxt = adjacency[:, frontier].any(axis=1) & ~seen
        seen |= nxt
        frontier = nxt
    return seen


@dataclass(frozen=True)
class Channel:
    """``G(s)`` from :attr:`inputs` to :attr:`outputs` of one model (module docstring)."""

    model: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    linear: LinearModel
    keep: NDArray[np.intp]  # the states kept
    input_scale: FloatArray
    output_scale: FloatArray

    def at(self, s: complex | ComplexArray) -> ComplexArray:
        """``G(s)`` ``(..., outputs, inputs)`` at complex frequencies ``s`` [1/s].

        The kept states split into the input integrators (a nilpotent block ``N``:
        ``(s I - N)^-1 = sum_k N^k / s^(k+1)``, exact) and the rest, diagonalised once
        (``A_nn = V Lambda V^-1``), so each frequency costs a few products; when ``V``
        is ill-conditioned (beyond :data:`MODAL_CONDITION`) the kept block is solved
        at each frequency instead.
        """
        s = np.asarray(s, dtype=complex)
        b, d = self._input_matrices(s)  # (..., n, m), (..., p, m)
        g = self.transfer(s, b, d)
        return np.asarray(g / self.output_scale[:, None] * self.input_scale[None, :])

    def transfer(self, s: ComplexArray, b: Any, d: Any) -> ComplexArray:
        """``C (s I - A)^-1 b + d`` over the kept states for input columns ``b``
        (``(..., kept states, m)``) and feedthrough ``d``, unscaled (as :meth:`at`)."""
        c = self.linear.C[np.ix_(np.array(self._rows(), dtype=np.intp), self.keep)]
        if self.keep.size == 0:
            g = d
        elif self._modal is None:
            a = self.linear.A[np.ix_(self.keep, self.keep)]
            eye = np.eye(self.keep.size)
            g = c @ np.linalg.solve(s[..., None, None] * eye - a, b) + d
        else:
            integ, lam, v, w, a_ni, a_ii = self._modal
            b_n, b_i = b[..., ~integ, :], b[..., integ, :]
            modal = w @ b_n  # once when b does not depend on s
            g = (c[:, ~integ] @ v) @ (modal / (s[..., None] - lam)[..., :, None]) + d
            if np.any(b_i != 0.0):  # the integrators: (s I - N)^-1 = sum N^k / s^(k+1)
                r_i = np.zeros(np.broadcast_shapes(b_i.shape, (*s.shape, 1, 1)),
                               dtype=complex)
                term = b_i
                for k in range(int(integ.sum())):
                    r_i = r_i + term / s[..., None, None] ** (k + 1)
                    term = a_ii @ term
                g = g + (c[:, ~integ] @ v) @ ((w @ (a_ni @ r_i)) / (s[..., None] - lam)[
                    ..., :, None]) + c[:, integ] @ r_i
        return np.asarray(g)

    @functools.cached_property
    def _modal(self) -> tuple[Any, ...] | None:
        a = self.linear.A[np.ix_(self.keep, self.keep)]
        integ = integrator_states(a)
        lam, v = np.linalg.eig(a[np.ix_(~integ, ~integ)])
        if lam.size and np.linalg.cond(v) > MODAL_CONDITION:
            return None
        w = np.linalg.inv(v) if lam.size else v
        return (integ, lam, v, w, a[np.ix_(~integ, integ)], a[np.ix_(integ, integ)])

    def _rows(self) -> list[int]:
        return [self.linear.outputs.index(o) for o in self.outputs]

    def _input_matrices(self, s: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
        lm = self.linear
        rows = self._rows()
        b = np.zeros((*s.shape, self.keep.size, len(self.inputs)), dtype=complex)
        d = np.zeros((*s.shape, len(rows), len(self.inputs)), dtype=complex)
        gusts = [k for k, name in enumerate(self.inputs) if name not in lm.inputs]
        for k, name in enumerate(self.inputs):
            if name in lm.inputs:
                j = lm.inputs.index(name)
                b[..., k] = lm.B[self.keep, j]
                d[..., k] = lm.D[rows, j]
        if gusts:
            assert lm.disturbance is not None
            bg, dg = lm.disturbance.at(s)
            for k in gusts:
                j = lm.disturbance.inputs.index(self.inputs[k])
                b[..., k] = bg[..., self.keep, j]
                d[..., k] = dg[..., rows, j]
        return b, d

    def poles(self) -> ComplexArray:
        """The transfer's poles [1/s]: the kept block's eigenvalues, the kept input
        integrators exactly at 0."""
        a = self.linear.A[np.ix_(self.keep, self.keep)]
        integ = integrator_states(a)
        ev = np.linalg.eigvals(a[np.ix_(~integ, ~integ)]).astype(complex)
        return np.concatenate([ev, np.zeros(int(integ.sum()), dtype=complex)])

    def pole_counts(self) -> tuple[int, int]:
        """``(eta, eta0)``: poles in the open right half-plane and on the imaginary axis."""
        p = self.poles()
        axis = np.abs(p.real) <= AXIS_TOLERANCE * np.maximum(np.abs(p), 1.0)
        return int(np.sum((p.real > 0) & ~axis)), int(np.sum(axis))


def channel(lm: LinearModel, inputs: tuple[str, ...], outputs: tuple[str, ...],
            scale: Mapping[str, float] | None = None) -> Channel:
    """The channel of ``lm`` from ``inputs`` (control or gust) to ``outputs``, its
    states those the inputs reach and the outputs see."""
    gust_names = lm.disturbance.inputs if lm.disturbance is not None else ()
    for name in inputs:
        if name not in lm.inputs and name not in gust_names:
            raise InputError(f"input {name!r}: {lm.model} has "
                             f"{', '.join((*lm.inputs, *gust_names))}")
    for name in outputs:
        if name not in lm.outputs:
            raise InputError(f"output {name!r}: {lm.model} has {', '.join(lm.outputs)}")
    columns = []  # each input's entry into the states (a gust's at any of its points)
    for name in inputs:
        if name in lm.inputs:
            columns.append(lm.B[:, lm.inputs.index(name)])
        else:
            assert lm.disturbance is not None
            j = lm.disturbance.inputs.index(name)
            columns.append(np.abs(lm.disturbance.B[j]).sum(axis=1))
    rows = lm.C[[lm.outputs.index(name) for name in outputs]]
    keep = minimal_states(lm.A, np.column_stack(columns), rows)
    scale = dict(scale or {})
    return Channel(lm.model, tuple(inputs), tuple(outputs), lm, keep,
                   np.array([scale.get(n, 1.0) for n in inputs], dtype=float),
                   np.array([scale.get(n, 1.0) for n in outputs], dtype=float))


def whole(lm: LinearModel, outputs: tuple[str, ...]) -> Channel:
    """A channel keeping every state of ``lm`` (no inputs of its own), for
    :meth:`Channel.transfer` with input columns of the caller's."""
    for name in outputs:
        if name not in lm.outputs:
            raise InputError(f"output {name!r}: {lm.model} has {', '.join(lm.outputs)}")
    return Channel(lm.model, (), tuple(outputs), lm, np.arange(lm.A.shape[0]),
                   np.ones(0), np.ones(len(outputs)))


def frequency_response(lm: LinearModel, omega: FloatArray, inputs: tuple[str, ...],
                       outputs: tuple[str, ...], scale: Mapping[str, float] | None = None
                       ) -> ComplexArray:
    """``G(i omega)`` ``(len(omega), outputs, inputs)`` of ``lm`` [output unit per input
    unit] at the angular frequencies ``omega`` [rad/s]."""
    return channel(lm, inputs, outputs, scale).at(1j * np.asarray(omega, dtype=float))
