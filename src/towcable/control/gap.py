"""Vinnicombe's nu-gap between two plants, from their frequency responses.

For plants ``P1``, ``P2`` (``p`` outputs, ``m`` inputs), the pointwise chordal distance is

``kappa(omega) = sigma_max((I + P2 P2^H)^-1/2 (P2 - P1) (I + P1^H P1)^-1/2)``

(``|P1 - P2| / sqrt((1 + |P1|^2)(1 + |P2|^2))`` for one input and output), and

``delta_nu(P1, P2) = sup_omega kappa`` if ``det(I + P2~ P1) != 0`` on the imaginary axis
and ``wno det(I + P2~ P1) + eta(P1) - eta(P2) - eta0(P2) = 0``, else 1

(Vinnicombe, *Uncertainty and Feedback*, 2001, def. 3.1), where ``P2~(s) = P2(-s)^T``,
``eta`` counts poles in the open right half-plane, ``eta0`` poles on the imaginary axis,
and ``wno`` is the winding number about the origin (counted positive clockwise, the
sense of the Nyquist contour) as ``s`` runs up the imaginary axis, indented to the right
of poles on it.  The winding is tracked numerically: the phase of
``g(s) = det(I + P2(-s)^T P1(s))`` on a grid refined until no step turns it by more
than :data:`MAX_TURN`, from ``0`` (or a quarter circle of radius ``epsilon`` around a pole
at 0) to far beyond the fastest pole, doubled for the mirror half (``g`` is real on
the real axis); the contour closes at infinity where ``g`` tends to ``det(I + D^T D)``
for the plants here (strictly proper in the gusts' delays too: ``|P| -> 0``).
Poles on the imaginary axis other than at 0 are not handled (the towed-cable models
have none: drag damps every mode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: The largest phase step of ``g`` along the contour before the grid is refined [rad].
MAX_TURN = 0.3
#: The contour runs to this many times the fastest pole's magnitude.
FAR_FACTOR = 1e4
#: The indentation's radius as a fraction of the slowest nonzero pole's magnitude.
INDENT_FRACTION = 1e-3
#: Refinement passes at most (each halves the steps where the phase turns too fast).
MAX_PASSES = 24
#: Points along the contour at most: a phase that turns faster than this can follow
#: (delays far beyond the plant's bandwidth) leaves the winding undetermined, so the
#: condition is not met and the gap is 1.
MAX_POINTS = 20000


class Plant(Protocol):
    """What the gap needs of a plant: its response anywhere and its poles."""

    def at(self, s: Any) -> ComplexArray:
        """``P(s)`` ``(..., outputs, inputs)``."""
        ...

    def poles(self) -> ComplexArray:
        """Its poles [1/s] (integrators exactly at 0)."""
        ...

    def pole_counts(self) -> tuple[int, int]:
        """``(eta, eta0)``: right half-plane and imaginary-axis poles."""
        ...


def state_space_at(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray,
                   z: Any) -> ComplexArray:
    """``C (z I - A)^-1 B + D`` ``(..., outputs, inputs)`` at the points ``z``."""
    z = np.asarray(z, dtype=complex)
    if a.shape[0] == 0:
        return np.broadcast_to(d.astype(complex), (*z.shape, *d.shape))
    x = np.linalg.solve(z[..., None, None] * np.eye(a.shape[0]) - a,
                        np.broadcast_to(b, (*z.shape, *b.shape)))
    return np.asarray(c @ x + d)


@dataclass(frozen=True)
class StateSpacePlant:
    """A rational plant ``C (s I - A)^-1 B + D`` (a reduced model, or a test's)."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray

    def at(self, s: Any) -> ComplexArray:
        """``P(s)`` ``(..., outputs, inputs)``."""
        return state_space_at(self.A, self.B, self.C, self.D, s)

    def poles(self) -> ComplexArray:
        """The eigenvalues of ``A`` [1/s]."""
        return np.linalg.eigvals(self.A).astype(complex)

    def pole_counts(self) -> tuple[int, int]:
        """``(eta, eta0)`` of the eigenvalues (imaginary axis to 1e-9 relative)."""
        p = self.poles()
        axis = np.abs(p.real) <= 1e-9 * np.maximum(np.abs(p), 1.0)
        return int(np.sum((p.real > 0) & ~axis)), int(np.sum(axis))


@dataclass(frozen=True)
class NuGap:
    """The nu-gap between two plants and how it was decided (module docstring)."""

    value: float  # delta_nu: the largest chordal distance, or 1 if the winding fails
    chordal_max: float  # sup kappa over the frequency axis
    frequency: float  # where kappa is largest [rad/s]
    winding_number: int  # wno det(I + P2~ P1)
    rhp_poles: tuple[int, int]  # eta(P1), eta(P2)
    axis_poles: int  # eta0(P2)
    determinant_min: float  # the smallest |det(I + P2~ P1)| met on the axis

    @property
    def winding_condition(self) -> bool:
        """``wno + eta(P1) - eta(P2) - eta0(P2) == 0`` and ``det != 0`` on the axis."""
        return self.determinant_min > 0.0 and self.winding_number + self.rhp_poles[0] \
            - self.rhp_poles[1] - self.axis_poles == 0

    def to_dict(self) -> dict[str, Any]:
        """The JSON of one gap."""
        return {"nu_gap": self.value, "chordal_max": self.chordal_max,
                "chordal_max_frequency_rad_s": self.frequency,
                "winding_number": self.winding_number,
                "rhp_poles": list(self.rhp_poles), "axis_poles_reference": self.axis_poles,
                "winding_condition": self.winding_condition}


def chordal_distance(p1: ComplexArray, p2: ComplexArray) -> FloatArray:
    """``kappa`` (module docstring) of responses ``(..., outputs, inputs)``."""
    p1 = np.asarray(p1, dtype=complex)
    p2 = np.asarray(p2, dtype=complex)
    if p1.shape[-2:] == (1, 1):
        a, b = p1[..., 0, 0], p2[..., 0, 0]
        return np.asarray(np.abs(a - b) / np.sqrt((1 + np.abs(a) ** 2)
                                                  * (1 + np.abs(b) ** 2)))
    left = _inverse_sqrt_gram(p2)
    right = np.conj(np.swapaxes(_inverse_sqrt_gram(np.conj(np.swapaxes(p1, -1, -2))),
                                -1, -2))
    return np.asarray(np.linalg.svd(left @ (p2 - p1) @ right, compute_uv=False)[..., 0])


def _inverse_sqrt_gram(p: ComplexArray) -> ComplexArray:
    """``(I + P P^H)^-1/2`` from the SVD of ``P`` (well conditioned however large ``P``
    is: an integrator's response near 0 is)."""
    u, sigma, _ = np.linalg.svd(p, full_matrices=True)
    rows = p.shape[-2]
    scale = np.ones((*p.shape[:-2], rows))
    scale[..., :sigma.shape[-1]] = 1.0 / np.sqrt(1.0 + sigma**2)
    return np.asarray((u * scale[..., None, :]) @ np.conj(np.swapaxes(u, -1, -2)))


def _g(p1: Plant, p2: Plant, s: ComplexArray) -> ComplexArray:
    """``det(I + P2(-s)^T P1(s))``."""
    a = p1.at(s)
    b = np.swapaxes(p2.at(-s), -1, -2)
    return np.asarray(np.linalg.det(np.eye(a.shape[-1]) + b @ a))


def _track(p1: Plant, p2: Plant, path: Any, t: FloatArray
           ) -> tuple[float, float, FloatArray, ComplexArray]:
    """The phase change of ``g`` along ``s = path(t)``, refined (module docstring); also
    the smallest ``|g|`` and the parameters and values visited."""
    values = _g(p1, p2, path(t))
    for _ in range(MAX_PASSES):
        if np.any(values == 0.0):  # det(I + P2~ P1) vanishes on the contour
            return math.nan, 0.0, t, values
        turn = np.abs(np.angle(values[1:] / values[:-1]))
        bad = np.flatnonzero(turn > MAX_TURN)
        if bad.size == 0:
            break
        if t.size + bad.size > MAX_POINTS:
            return math.nan, float(np.min(np.abs(values))), t, values
        mid = 0.5 * (t[bad] + t[bad + 1])
        t = np.insert(t, bad + 1, mid)
        values = np.insert(values, bad + 1, _g(p1, p2, path(mid)))
    total = float(np.sum(np.angle(values[1:] / values[:-1])))
    return total, float(np.min(np.abs(values))), t, values


def nu_gap(p1: Plant, p2: Plant, omega: FloatArray | None = None) -> NuGap:
    """``delta_nu(P1, P2)`` (module docstring); ``kappa``'s supremum over the contour's
    axis points and ``omega`` [rad/s] (a grid of the caller's)."""
    poles = np.concatenate([p1.poles(), p2.poles()])
    axis = np.abs(poles.real) <= 1e-9 * np.maximum(np.abs(poles), 1.0)
    if np.any(axis & (np.abs(poles) > 1e-12)):
        raise InputError("nu-gap: a pole on the imaginary axis away from 0 (undamped "
                         "mode); not handled")
    moving = np.abs(poles[~axis]) if np.any(~axis) else np.array([1.0])
    slow, fast = float(moving.min()), float(moving.max())
    # log grid in the parameter: t = log(omega)
    far = math.log(FAR_FACTOR * max(fast, 1.0))
    if np.any(axis):
        eps = INDENT_FRACTION * slow
        theta = np.linspace(0.0, 0.5 * math.pi, 33)
        arc, arc_min, _, _ = _track(p1, p2, lambda th: eps * np.exp(1j * th), theta)
        start = math.log(eps)
    else:
        arc, arc_min = 0.0, math.inf
        zero = _g(p1, p2, np.zeros(1, dtype=complex))
        start = math.log(INDENT_FRACTION * slow)
        arc_min = float(abs(zero[0]))
        # from 0 to the grid's start g is real-analytic and turns by O(start): nothing
    t = np.linspace(start, far, 400)
    line, line_min, t, _ = _track(p1, p2, lambda x: 1j * np.exp(x), t)
    total = 2.0 * (arc + line)
    wno = -total / (2.0 * math.pi) if math.isfinite(total) else math.nan
    winding = round(wno) if math.isfinite(wno) else 0
    w = np.exp(t)
    if omega is not None:
        w = np.union1d(w, np.asarray(omega, dtype=float))
    kappa = chordal_distance(p1.at(1j * w), p2.at(1j * w))
    k = int(np.argmax(kappa))
    eta1, _ = p1.pole_counts()
    eta2, eta0 = p2.pole_counts()
    scale = max(1.0, float(np.max(np.abs(_g(p1, p2, 1j * w[[0, -1]])))))
    det_min = min(arc_min, line_min) / scale
    gap = NuGap(float(kappa[k]), float(kappa[k]), float(w[k]), winding, (eta1, eta2), eta0,
                det_min if math.isfinite(wno) and abs(wno - winding) < 0.05 else 0.0)
    if gap.winding_condition:
        return gap
    return NuGap(1.0, gap.chordal_max, gap.frequency, winding, (eta1, eta2), eta0,
                 gap.determinant_min)
