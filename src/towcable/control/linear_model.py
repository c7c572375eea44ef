"""The linear model of a towed-cable model about a steady state, and its gust entry.

:class:`LinearModel` holds ``dx/dt = A dx + B du + sum_p B_p g(t + tau_p)``,
``dy = C dx + D du + sum_p D_p g(t + tau_p)``: the control inputs ``du``, and the gusts
(:class:`Disturbance`): a gust wave frozen in the air mass, uniform in height, named by
its value ``g`` at the payload, which the point ``p`` (a cable node, the aircraft or the
payload) meets ``tau_p = (x_p - x_payload) / V`` seconds earlier, ``x_p`` its forward
position at the steady state and ``V`` the airspeed.  So a gust input's response is
``C (s I - A)^-1 B(s) + D(s)`` with ``B(s) = sum_p B_p exp(s tau_p)``: not rational in
``s`` for the cable (one delay per node), rational for the simple models (one point).

Built by :mod:`towcable.control.linearize` (plane) and :mod:`towcable.control.turning`
(orbits); derivatives by :func:`complex_step_jacobian`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
STEP = 1e-30
VectorField = Callable[[Any, Any], Any]


@dataclass(frozen=True)
class Disturbance:
    """How the gusts enter a linear model (module docstring): for each gust input
    (``inputs``: ``gust_u`` forward, ``gust_v`` to the right on orbits, ``gust_w`` up
    [m/s]), the state and output sensitivities to the gust at each point."""

    inputs: tuple[str, ...]
    B: FloatArray  # (inputs, states, points) [state units / s per m/s]
    D: FloatArray  # (inputs, outputs, points)
    forward: FloatArray  # (points,) forward position at the steady state [m], payload last
    up: FloatArray  # (points,) height relative to the aircraft [m]
    lateral: FloatArray  # (points,) position to the left of the track [m]
    speed: float  # airspeed [m/s]

    @property
    def delay(self) -> FloatArray:
        """``tau_p`` [s]: how much earlier each point meets the gust than the payload."""
        return np.asarray((self.forward - self.forward[-1]) / self.speed, dtype=float)

    def at(self, s: complex | NDArray[np.complex128]) -> tuple[Any, Any]:
        """``B(s)`` (``(..., states, inputs)``) and ``D(s)`` (``(..., outputs, inputs)``)
        at the complex frequencies ``s`` [1/s] (module docstring)."""
        phase = np.exp(np.multiply.outer(np.asarray(s), self.delay))  # (..., points)
        b = np.einsum("isp,...p->...si", self.B, phase)
        d = np.einsum("iop,...p->...oi", self.D, phase)
        return b, d


@dataclass(frozen=True)
class OperatingPoint:
    """The steady tow a model is linearised about [SI]."""

    speed: float
    cable_length: float  # deployed
    state: FloatArray
    theta: float  # chord angle from the downward vertical [rad]
    tip_behind: float
    tip_below: float
    top_tension: float | None = None  # multi-link only [N]


@dataclass(frozen=True)
class LinearModel:
    """``dx' = A dx + B du``, ``dy = C dx + D du`` about :attr:`operating_point`."""

    model: str
    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    operating_point: OperatingPoint
    nonlinear: VectorField = field(repr=False, compare=False)
    output_map: Callable[[Any], Any] = field(repr=False, compare=False)
    #: "plane" (about the straight tow) or "turning" (about a steady orbit, in the
    #: heading frame: :mod:`towcable.control.turning`)
    frame: str = "plane"
    turn_radius: float | None = None  # [m], signed (positive left); turning frame only
    orbit: Any = field(default=None, repr=False, compare=False)  # its OrbitEquilibrium
    #: turning frame: ``E = df/d(omegadot)``, the states' shift ``z = x - E domega``
    turn_shift: Any = field(default=None, repr=False, compare=False)
    #: the gusts' entry (module docstring); None where a model has none
    disturbance: Disturbance | None = field(default=None, repr=False, compare=False)
    #: a reduced model's Hankel singular values and error bound
    #: (:class:`towcable.control.reduction.Reduction`); None for a full model
    reduction: Any = field(default=None, repr=False, compare=False)

    def eigenvalues(self) -> NDArray[np.complex128]:
        """Eigenvalues of A [1/s], sorted by magnitude."""
        ev = np.linalg.eigvals(self.A).astype(np.complex128)
        return ev[np.argsort(np.abs(ev), kind="stable")]

    def sparse(self) -> Any:
        """A as a ``scipy.sparse`` CSR matrix (the multi-link A is banded)."""
        from scipy.sparse import csr_matrix

        return csr_matrix(self.A)

    def to_control(self) -> Any:
        """A python-control ``StateSpace`` with the states, inputs and outputs named."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, states=list(self.states),
                          inputs=list(self.inputs), outputs=list(self.outputs),
                          name=self.model)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``towcable linearize --json``."""
        ev = self.eigenvalues()
        return {
            "model": self.model,
            "speed_m_s": self.operating_point.speed,
            "cable_length_m": self.operating_point.cable_length,
            "states": list(self.states), "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
            "D": self.D.tolist(),
            "eigenvalues": [[float(e.real), float(e.imag)] for e in ev],
            "frame": self.frame,
            **({"turn_radius_m": self.turn_radius} if self.turn_radius is not None else {}),
            **(self.reduction.to_dict() if self.reduction is not None else {}),
        }

    def mat_dict(self) -> dict[str, Any]:
        """The variables of the MATLAB file (``scipy.io.savemat``)."""
        return {"A": self.A, "B": self.B, "C": self.C, "D": self.D,
                "states": np.array(self.states, dtype=object),
                "inputs": np.array(self.inputs, dtype=object),
                "outputs": np.array(self.outputs, dtype=object),
                "speed": self.operating_point.speed,
                "cable_length": self.operating_point.cable_length,
                "x0": self.operating_point.state}


def complex_step_jacobian(f: Callable[[Any], Any], x0: FloatArray) -> FloatArray:
    """``df/dx`` at ``x0`` by complex step, one column per component [exact to round-off]:
    ``f'(x) = Im f(x + i h) / h`` with ``h = 1e-30`` has no subtractive cancellation
    (Squire and Trapp 1998)."""
    x0 = np.asarray(x0, dtype=float)
    f0 = np.asarray(f(x0.astype(complex)))
    jac = np.empty((f0.size, x0.size))
    for j in range(x0.size):
        x = x0.astype(complex)
        x[j] += 1j * STEP
        jac[:, j] = np.imag(np.asarray(f(x))).ravel() / STEP
    return jac


def central_jacobian(f: Callable[[Any], Any], x0: FloatArray, step: float = 1e-6
                     ) -> FloatArray:
    """``df/dx`` by central differences, steps ``step`` times each component's scale
    (for the kernels that take floats only; relative error about 1e-10)."""
    x0 = np.asarray(x0, dtype=float)
    f0 = np.asarray(f(x0))
    jac = np.empty((f0.size, x0.size))
    for j in range(x0.size):
        h = step * max(1.0, abs(float(x0[j])))
        up, down = x0.copy(), x0.copy()
        up[j] += h
        down[j] -= h
        jac[:, j] = ((np.asarray(f(up)) - np.asarray(f(down))) / (2.0 * h)).ravel()
    return jac


def gust_entry(gusts: Callable[[Any, Any], Any], output: Callable[[Any, Any], Any],
               x0: FloatArray, points: int, components: tuple[int, ...],
               jacobian: Callable[[Callable[[Any], Any], FloatArray], FloatArray]
               ) -> tuple[FloatArray, FloatArray]:
    """``(B, D)`` of :class:`Disturbance` from the rates ``gusts(x, g)`` and the outputs
    ``output(x, g)`` with gusts ``g`` (points, 3) (forward, right, up) [m/s] at the
    state ``x0``; ``components`` are the columns of ``g`` the inputs name."""
    def spread(flat: Any) -> Any:
        g = np.zeros((points, 3), dtype=flat.dtype)
        g[:, list(components)] = flat.reshape(len(components), points).T
        return g

    zero = np.zeros(len(components) * points)
    b = jacobian(lambda v: gusts(x0.astype(v.dtype), spread(v)), zero)
    d = jacobian(lambda v: output(x0.astype(v.dtype), spread(v)), zero)
    shape = (len(components), points)
    return (np.moveaxis(b.reshape(b.shape[0], *shape), 0, 1),
            np.moveaxis(d.reshape(d.shape[0], *shape), 0, 1))
