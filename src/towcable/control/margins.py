"""Vinnicombe's generalised stability margin ``b(P, K)`` of a feedback loop, and plants
sampled in discrete time seen on the continuous frequency axis.

For a plant ``P`` and a controller ``K`` in positive feedback (``u = K y``: a negative
feedback gain is a negative ``K``),

``b(P, K) = 1 / || [P; I] (I - K P)^-1 [-K, I] ||_inf``

when the loop is internally stable, else 0 (Vinnicombe, *Uncertainty and Feedback*,
2001).  ``K`` stabilises every plant within a nu-gap of ``P`` smaller than ``b(P, K)``
(:mod:`towcable.control.gap`): the certificate a designer reads before flying.

A sampled-data loop (a controller at ``dt`` on a zero-order-held plant) is a discrete
loop.  :class:`SampledPlant` shows a discrete system on the continuous axis through the
bilinear map ``z = (1 + s dt / 2) / (1 - s dt / 2)``, which takes the unit circle to the
imaginary axis and the outside of the unit disc to the right half-plane, so the gap and
the margin of the discrete systems are those of the mapped ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.control.gap import state_space_at

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class SampledPlant:
    """``C (z I - A)^-1 B + D`` sampled every ``dt`` [s], on the continuous axis."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    dt: float

    def at(self, s: Any) -> ComplexArray:
        """``P(z(s))`` ``(..., outputs, inputs)`` with the bilinear map of ``s``."""
        s = np.asarray(s, dtype=complex)
        z = (1.0 + 0.5 * self.dt * s) / (1.0 - 0.5 * self.dt * s)
        return state_space_at(self.A, self.B, self.C, self.D, z)

    def poles(self) -> ComplexArray:
        """The poles mapped to ``s`` [1/s] (those at ``z = 1`` exactly at 0)."""
        z = np.linalg.eigvals(self.A).astype(complex)
        s = 2.0 / self.dt * (z - 1.0) / (z + 1.0)
        return np.where(np.abs(z - 1.0) < 1e-12, 0.0, s)

    def pole_counts(self) -> tuple[int, int]:
        """``(eta, eta0)``: poles outside the unit circle and on it."""
        z = np.linalg.eigvals(self.A)
        on = np.abs(np.abs(z) - 1.0) <= 1e-9
        return int(np.sum((np.abs(z) > 1.0) & ~on)), int(np.sum(on))


def sampled_axis(dt: float, points: int = 2000) -> FloatArray:
    """Frequencies [rad/s] on the mapped axis that cover a sampled system's unit circle:
    ``omega = (2 / dt) tan(theta / 2)`` for ``theta`` log-spaced from 1e-6 to just below
    ``pi`` (the Nyquist frequency at infinity)."""
    theta = np.concatenate([np.geomspace(1e-6, 1.0, points // 2),
                            np.linspace(1.0, np.pi * (1.0 - 1e-6), points // 2)[1:]])
    return np.asarray(2.0 / dt * np.tan(theta / 2.0), dtype=float)


def closed_loop_matrix(plant: Any, controller: Any) -> FloatArray:
    """The state matrix of the loop ``u = K y`` (positive feedback) on the states of
    plant and controller (both ``A, B, C, D`` systems of one kind)."""
    ap, bp, cp, dp = plant.A, plant.B, plant.C, plant.D
    ak, bk, ck, dk = controller.A, controller.B, controller.C, controller.D
    # u = Ck xk + Dk y, y = Cp x + Dp u  =>  u = (I - Dk Dp)^-1 (Ck xk + Dk Cp x)
    m = np.linalg.inv(np.eye(dk.shape[0]) - dk @ dp)
    u_x, u_k = m @ dk @ cp, m @ ck
    y_x, y_k = cp + dp @ u_x, dp @ u_k
    return np.block([[ap + bp @ u_x, bp @ u_k], [bk @ y_x, ak + bk @ y_k]])


def stability_margin(plant: Any, controller: Any, omega: FloatArray,
                     discrete: bool = False) -> float:
    """``b(P, K)`` (module docstring) on the frequencies ``omega`` [rad/s] (sampled
    systems: on the mapped axis, :func:`sampled_axis`): 0 when the loop is not
    internally stable (its poles checked in the right half-plane, or outside the unit
    circle when ``discrete``)."""
    poles = np.linalg.eigvals(closed_loop_matrix(plant, controller))
    stable = np.all(np.abs(poles) < 1.0 - 1e-12) if discrete else np.all(poles.real < 0)
    if not stable:
        return 0.0
    s = 1j * np.asarray(omega, dtype=float)
    p, k = plant.at(s), controller.at(s)
    nu = p.shape[-1]
    inner = np.linalg.inv(np.eye(nu) - k @ p)  # (I - K P)^-1
    top = np.concatenate([p, np.broadcast_to(np.eye(nu), (*p.shape[:-2], nu, nu))], axis=-2)
    right = np.concatenate([-k, np.broadcast_to(np.eye(nu), (*k.shape[:-2], nu, nu))],
                           axis=-1)
    h = top @ inner @ right
    worst = float(np.max(np.linalg.svd(h, compute_uv=False)[..., 0]))
    return 1.0 / worst
