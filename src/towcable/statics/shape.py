"""Exact static shape of the discrete multi-link cable at constant tow speed.

No time-stepping: the shape is marched from the payload up to the aircraft.  At node
``j`` every force except the tension of the element above is known once the elements
below are solved, so that element's direction ``beta`` (from the downward vertical,
positive behind; sought below the aircraft's altitude first, then on the whole circle)
is the 1-D root of ``beta = atan2(-G_x(beta), -G_z(beta))``, where
``G`` is the sum of those forces and the drag the element itself adds to node ``j``; its
tension is ``|G|`` and its stretched length ``L_k (1 + T / EA)``.  The drag depends on the
stretched length, so the root is repeated with the updated length until that length is
fixed to round-off.  The result satisfies the same discrete equations as
:func:`towcable.kernels.multi_link.rhs` with zero velocities, to round-off.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from towcable.case.constants import CableConstants
from towcable.case.errors import OperatingPointError
from towcable.kernels.drag import body_drag, crossflow_drag
from towcable.kernels.multi_link import MIDPOINT
from towcable.statics.roots import brent

FloatArray = NDArray[np.float64]


class StaticsError(OperatingPointError):
    """No static shape: the forces below an element do not hang it from the aircraft."""


@dataclass(frozen=True)
class StaticShape:
    """A static cable shape, aircraft-relative (x forward, z up) [m, N, rad]."""

    speed: float
    node_x: FloatArray  # (n + 1,) including the aircraft at index 0
    node_z: FloatArray
    tensions: FloatArray  # (n,) element 0 at the aircraft
    unstrained: FloatArray  # (n,)

    @property
    def tip_behind(self) -> float:
        """The payload behind the aircraft [m]."""
        return float(-self.node_x[-1])

    @property
    def tip_below(self) -> float:
        """The payload below the aircraft [m]."""
        return float(-self.node_z[-1])

    @property
    def chord_length(self) -> float:
        """l_E of eq. 15: aircraft-to-tip distance [m]."""
        return math.hypot(self.tip_behind, self.tip_below)

    @property
    def theta(self) -> float:
        """theta_E of eq. 14: chord angle from the downward vertical [rad]."""
        return math.atan2(self.tip_behind, self.tip_below)

    @property
    def top_tension(self) -> float:
        """The tension at the aircraft [N]."""
        return float(self.tensions[0])

    def state(self) -> FloatArray:
        """The multi-link state vector (zero velocities) of this shape."""
        n = self.unstrained.shape[0]
        y = np.zeros(4 * n)
        y[0::4] = self.node_x[1:]
        y[1::4] = self.node_z[1:]
        return y


def static_shape(constants: CableConstants, unstrained: FloatArray, speed: float) -> StaticShape:
    """March the static shape from the payload up (see the module docstring).

    Memoised on its (immutable) inputs: matching, scheduling and repeated runs of one
    case ask for the same shape again; the arrays returned are read-only.

    Parameters
    ----------
    constants : CableConstants
        The cable, payload and air as kernel constants.
    unstrained : (n,) array
        Unstrained element lengths from the aircraft down [m].
    speed : float
        Constant tow speed [m/s].
    """
    return _static_shape(constants, tuple(float(v) for v in np.asarray(unstrained).ravel()),
                         float(speed))


@functools.lru_cache(maxsize=128)
def _static_shape(constants: CableConstants, unstrained: tuple[float, ...], speed: float
                  ) -> StaticShape:
    c = constants
    lengths = np.asarray(unstrained, dtype=float)
    n = lengths.shape[0]
    w = c.mass_per_length
    beta = np.zeros(n)
    stretched = lengths.copy()
    tens = np.zeros(n)

    def tangent(b: float) -> tuple[float, float]:
        return -math.sin(b), -math.cos(b)  # down the cable: behind and below

    # Forces at node j (1..n) known before its upper element is solved.
    for j in range(n, 0, -1):
        k = j - 1  # the element above node j
        mass = 0.5 * w * lengths[k] + (0.5 * w * lengths[j] if j < n else c.payload_mass)
        kx, kz = 0.0, -mass * c.gravity
        if j < n:  # tension of the element below pulls node j down along it
            tx, tz = tangent(beta[j])
            kx += tens[j] * tx
            kz += tens[j] * tz
            if c.evaluation == MIDPOINT:
                dx, dz = crossflow_drag(speed, 0.0, tx, tz, stretched[j], c.air_density,
                                        c.diameter, c.cn, c.ct, c.magnitude)
                kx += 0.5 * dx
                kz += 0.5 * dz
        else:
            px, pz = body_drag(speed, 0.0, c.payload_drag)
            kx += px
            kz += pz

        def own_drag(b: float, length: float, j: int = j) -> tuple[float, float]:
            tx, tz = tangent(b)
            if c.evaluation == MIDPOINT:
                dx, dz = crossflow_drag(speed, 0.0, tx, tz, length, c.air_density,
                                        c.diameter, c.cn, c.ct, c.magnitude)
                return 0.5 * dx, 0.5 * dz
            # Node tangent through both neighbours; half of each unstrained length.
            if j < n:
                bx, bz = tangent(beta[j])
                sx, sz = length * tx + stretched[j] * bx, length * tz + stretched[j] * bz
                norm = math.hypot(sx, sz)
                return crossflow_drag(speed, 0.0, sx / norm, sz / norm,
                                      0.5 * (lengths[j - 1] + lengths[j]), c.air_density,
                                      c.diameter, c.cn, c.ct, c.magnitude)
            return crossflow_drag(speed, 0.0, tx, tz, 0.5 * lengths[n - 1], c.air_density,
                                  c.diameter, c.cn, c.ct, c.magnitude)

        length = lengths[k]
        for _ in range(50):
            def residual(b: float, length: float = length, kx: float = kx,
                         kz: float = kz) -> float:
                dx, dz = own_drag(b, length)
                return b - math.atan2(-(kx + dx), -(kz + dz))

            b = _element_angle(residual)
            if b is None:
                raise StaticsError(
                    f"no static shape for element {k} at {speed} m/s: the load below it "
                    "does not hang from the aircraft"
                )
            dx, dz = own_drag(b, length)
            t = math.hypot(kx + dx, kz + dz)
            new_length = lengths[k] * (1.0 + t / c.axial_stiffness)
            converged = abs(new_length - length) <= 1e-15 * new_length
            length = new_length
            if converged:
                break
        beta[k], tens[k], stretched[k] = b, t, length

    node_x = np.zeros(n + 1)
    node_z = np.zeros(n + 1)
    for k in range(n):
        tx, tz = tangent(beta[k])
        node_x[k + 1] = node_x[k] + stretched[k] * tx
        node_z[k + 1] = node_z[k] + stretched[k] * tz
    arrays = (node_x, node_z, tens, lengths.copy())
    for array in arrays:
        array.setflags(write=False)
    return StaticShape(speed, *arrays)


def _element_angle(residual: Callable[[float], float]) -> float | None:
    """The root of ``b - atan2(load)``: first below the aircraft's altitude, (-90, 90) deg;
    failing that on the whole circle, where ``b - atan2`` always changes sign (a light,
    drag-dominated cable whose load points upward).  ``None`` if no true root exists
    (brent converging onto a jump of atan2 or of the node tangent)."""
    eps = 4 * np.finfo(float).eps
    for half_width in (0.5 * math.pi, math.pi):
        lo, hi = -half_width + 1e-12, half_width - 1e-12
        if residual(lo) * residual(hi) > 0:
            continue
        b = brent(residual, lo, hi, xtol=1e-15, rtol=eps)
        if abs(residual(b)) < 1e-9:
            return b
    return None
