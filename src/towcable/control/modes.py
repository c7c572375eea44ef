"""Modes of the multi-link cable at a steady tow, and the matching diagnostic.

The eigenvalues of the cable block of the linear model (:func:`linearize`, nodes only: the
speed, deployed length and reel rate held) are the cable's modes.  Each is reported with

* ``frequency_hz`` — the damped frequency ``|Im lambda| / 2 pi`` (0 for a real mode),
  ``period_s`` its inverse (None for a real mode);
* ``damping_ratio`` — ``-Re lambda / |lambda|`` (1 for a real, overdamped mode);
* ``kind`` — ``axial`` when most of the mode's displacement lies along the static cable,
  else ``transverse``; the transverse mode of lowest ``|lambda|`` is the ``swing``;
* ``shape`` — node displacements ``[behind, below]`` (aircraft first, a zero), scaled to
  a largest displacement of 1, phase-aligned so the largest component is real.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.control.linear_model import LinearModel
from towcable.control.linearize import linearize

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Mode:
    """One eigenmode of the cable (see the module docstring)."""

    eigenvalue: complex  # [1/s]
    frequency_hz: float
    damping_ratio: float
    kind: str  # "swing", "transverse" or "axial"
    shape: FloatArray  # (n + 1, 2) behind, below per node, aircraft first; 3-D (n + 1, 3)
    axial_fraction: float

    @property
    def period_s(self) -> float | None:
        """The period [s] of an oscillatory mode (None if real)."""
        return 1.0 / self.frequency_hz if self.frequency_hz > 0 else None

    @property
    def time_constant_s(self) -> float | None:
        """``-1 / Re lambda`` [s]: the decay time of the mode's envelope."""
        return time_constant(self.eigenvalue)

    def label(self) -> str:
        """A figure's legend entry: kind, frequency and damping, or the time constant of
        a real (overdamped) mode."""
        return f"{self.kind} {describe_text(self.eigenvalue)}"

    def to_dict(self) -> dict[str, Any]:
        """The mode's kind, eigenvalue, damping and shape as JSON keys."""
        return {**eigen_dict(self.eigenvalue), "kind": self.kind,
                "axial_fraction": self.axial_fraction,
                "shape": [[float(a) for a in row] for row in self.shape]}


def time_constant(eigenvalue: complex) -> float | None:
    """``-1 / Re lambda`` [s] (None for an undamped or unstable eigenvalue)."""
    return -1.0 / eigenvalue.real if eigenvalue.real < 0 else None


def describe_text(eigenvalue: complex) -> str:
    """``0.0163 Hz, zeta 0.30, tau 32.4 s``; a real eigenvalue as ``real, tau 20.6 s``."""
    frequency, ratio = describe(eigenvalue)
    tau = time_constant(eigenvalue)
    tau_text = f"tau {tau:.3g} s" if tau is not None else "undamped"
    if frequency == 0.0:
        return f"real, {tau_text}"
    return f"{frequency:.3g} Hz, zeta {ratio:.2f}, {tau_text}"


def eigen_dict(eigenvalue: complex) -> dict[str, Any]:
    """The JSON keys of one eigenvalue, the same for every mode and model:
    ``eigenvalue`` (re, im) [1/s], ``frequency_hz``, ``period_s``, ``damping_ratio``,
    ``time_constant_s``."""
    frequency, ratio = describe(eigenvalue)
    return {"eigenvalue": [eigenvalue.real, eigenvalue.imag], "frequency_hz": frequency,
            "period_s": 1.0 / frequency if frequency > 0 else None,
            "damping_ratio": ratio, "time_constant_s": time_constant(eigenvalue)}


def describe(eigenvalue: complex) -> tuple[float, float]:
    """``(frequency_hz, damping_ratio)`` of an eigenvalue [Hz, -]."""
    magnitude = abs(eigenvalue)
    frequency = abs(eigenvalue.imag) / (2 * math.pi)
    ratio = -eigenvalue.real / magnitude if magnitude > 0 else 0.0
    return frequency, ratio


def cable_modes(case: Case, speed: float | None = None,
                linear: LinearModel | None = None) -> tuple[list[Mode], LinearModel]:
    """Every mode of the multi-link cable at the steady tow (one per conjugate pair),
    sorted by ``|lambda|``; also returns the linear model they come from.

    On a circle case, ``linear`` is the orbit's turning-frame model
    (:func:`towcable.control.turning.linearize_orbit`, or :func:`towcable.api.linearize`),
    and the modes are the orbit's: shapes are ``[behind, lateral, below]`` per node;
    a transverse mode is ``lateral`` when more than three quarters of its motion is
    across the flight path (heading-frame y), ``whirl`` when more than a quarter is
    (the frame's rotation couples the two), else ``transverse``; the slowest
    non-axial, non-lateral mode is the ``swing``, the slowest lateral one the
    ``lateral_swing``."""
    if linear is None or linear.frame != "turning":
        case.require_plane("the modal analysis (a circle case: pass its orbit's model)")
    lm = linear if linear is not None else linearize(case, "multi", speed=speed)
    n = case.cable.elements
    dims = 3 if lm.frame == "turning" else 2
    size = 2 * dims * n
    values, vectors = np.linalg.eig(lm.A[:size, :size])
    x0 = lm.operating_point.state[:size]
    nodes = np.vstack([np.zeros(dims), x0.reshape(n, 2 * dims)[:, :dims]])
    seg = np.diff(nodes, axis=0)
    tangent = seg / np.linalg.norm(seg, axis=1)[:, None]
    # Node tangents: mean of the adjacent elements' (the payload: its element's).
    node_t = np.vstack([tangent[:-1] + tangent[1:], tangent[-1:]])
    node_t /= np.linalg.norm(node_t, axis=1)[:, None]
    modes: list[Mode] = []
    for k in np.argsort(np.abs(values), kind="stable"):
        lam = complex(values[k])
        if lam.imag < -1e-12 * max(abs(lam), 1.0):
            continue  # the conjugate of one kept
        disp = vectors[:, k].reshape(n, 2 * dims)[:, :dims]
        big = np.argmax(np.abs(disp))
        disp = disp * np.exp(-1j * np.angle(disp.flat[big]))
        shape = np.real(disp)
        along = np.sum(np.abs(np.sum(disp * node_t, axis=1)) ** 2)
        total = np.sum(np.abs(disp) ** 2)
        fraction = float(along / total) if total > 0 else 0.0
        kind = "axial" if fraction > 0.5 else "transverse"
        if dims == 3 and kind == "transverse":  # across the flight path: heading y
            lateral = float(np.sum(np.abs(disp[:, 1]) ** 2) / total)
            kind = "lateral" if lateral > 0.75 else "whirl" if lateral > 0.25 else kind
        scale = float(np.max(np.abs(shape))) or 1.0
        frequency, ratio = describe(lam)
        # aircraft-relative x forward, (y left,) z up -> behind, (lateral right,) below
        shape_out = np.vstack([np.zeros(dims), -shape / scale])
        modes.append(Mode(lam, frequency, ratio, kind, shape_out, fraction))
    renamed: dict[int, str] = {}
    for kinds, label in ((("transverse", "whirl"), "swing"), (("lateral",), "lateral_swing")):
        candidates = [m for m in modes if m.kind in kinds]
        if candidates:
            renamed[id(min(candidates, key=lambda m: abs(m.eigenvalue)))] = label
    modes = [Mode(m.eigenvalue, m.frequency_hz, m.damping_ratio, renamed[id(m)], m.shape,
                  m.axial_fraction) if id(m) in renamed else m for m in modes]
    return modes, lm


def simple_swing(linear: LinearModel) -> dict[str, Any]:
    """The swing mode of a single-link linear model: the keys of :func:`eigen_dict` for
    its slowest eigenvalue with theta in it, and ``theta_eigenvalues``, all of them."""
    values, vectors = np.linalg.eig(linear.A)
    theta = linear.states.index("theta")
    weight = np.abs(vectors[theta]) / np.maximum(np.linalg.norm(vectors, axis=0), 1e-300)
    candidates = [k for k in range(values.size) if abs(values[k]) > 1e-9 and weight[k] > 0.05]
    if not candidates:
        return {"eigenvalue": None, "frequency_hz": 0.0, "period_s": None,
                "damping_ratio": 1.0, "time_constant_s": None, "theta_eigenvalues": []}
    chosen = sorted(candidates, key=lambda k: abs(values[k]))
    return {**eigen_dict(complex(values[chosen[0]])),
            "theta_eigenvalues": [[float(values[k].real), float(values[k].imag)]
                                  for k in chosen]}
