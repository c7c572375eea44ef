"""Aerodynamic drag formulas shared by the models: one place for each formula.

All functions are numba kernels on floats.  Velocities are those of the body relative to
the (still) air, so the force opposes them.

Cable elements split the velocity ``v`` into its components along the element tangent
``t`` (``v_t``) and normal to it (``v_n``), each with its own quadratic drag.  Two laws for
the magnitude (``magnitude``):

* ``CROSSFLOW`` (default): the cross-flow (independence) principle, each component's
  drag quadratic in that component alone (Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3; the
  usual lumped-mass cable practice; Hall's MoorDyn):
  normal ``-0.5 rho d l C_n |v_n| v_n``, tangential ``-0.5 rho a l C_t |v_t| v_t``;
* ``FULL_SPEED``: both components scaled by the full relative speed,
  ``-0.5 rho d l C_n |v| v_n`` and ``-0.5 rho a l C_t |v| v_t``, a form found in
  lumped-mass towed-cable codes of the paper's period.  On an element inclined at
  ``phi`` to the flow it multiplies the normal drag by ``1 / sin(phi)`` against the
  cross-flow principle, i.e. it over-predicts the drag of an inclined cable; towcable
  offers it because it reproduces the paper's p2 = -0.0451 (p2 = -0.0441 at n = 9), not
  as better physics.

The tangential area is ``a = d`` (projected, the default) or ``a = pi d`` (wetted
perimeter, as MoorDyn and most marine codes use); the ratio is folded into the
coefficient passed as ``ct`` (``C_t`` or ``pi C_t``) by the caller.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numba.extending import register_jitable

CROSSFLOW = 0
FULL_SPEED = 1


@njit(cache=True)
def cable_drag(
    vx: float, vy: float, vz: float, tx: float, ty: float, tz: float, length: float,
    rho: float, diameter: float, cn: float, ct: float, magnitude: int,
) -> tuple[float, float, float]:
    """Drag on a straight piece of cable in three dimensions [N] (module docstring).

    Parameters
    ----------
    vx, vy, vz : float
        Velocity of the cable piece relative to the air [m/s].
    tx, ty, tz : float
        Unit tangent of the piece (either sense: the formula is even in ``t``).
    length : float
        Length of the piece [m].
    rho, diameter : float
        Air density [kg/m^3] and cable diameter [m].
    cn, ct : float
        Normal coefficient and tangential coefficient times its reference ratio
        (1 for the diameter, pi for the wetted perimeter).
    magnitude : int
        ``CROSSFLOW`` (``|v_n| v_n``, ``|v_t| v_t``) or ``FULL_SPEED`` (``|v| v_n``,
        ``|v| v_t``).
    """
    vt = vx * tx + vy * ty + vz * tz
    vtx = vt * tx
    vty = vt * ty
    vtz = vt * tz
    vnx = vx - vtx
    vny = vy - vty
    vnz = vz - vtz
    if magnitude == FULL_SPEED:
        vn = math.sqrt(vx * vx + vy * vy + vz * vz)
        at = vn
    else:
        vn = math.sqrt(vnx * vnx + vny * vny + vnz * vnz)
        at = abs(vt)
    q = 0.5 * rho * diameter * length
    return (
        -q * (cn * vn * vnx + ct * at * vtx),
        -q * (cn * vn * vny + ct * at * vty),
        -q * (cn * vn * vnz + ct * at * vtz),
    )


@njit(cache=True)
def crossflow_drag(
    vx: float, vz: float, tx: float, tz: float, length: float,
    rho: float, diameter: float, cn: float, ct: float, magnitude: int,
) -> tuple[float, float]:
    """:func:`cable_drag` in the vertical plane (``vy = ty = 0``) [N]: ``(f_x, f_z)``.

    Adding the zero lateral terms is exact in floating point, so the plane and the 3-D
    models compute the same numbers on a plane state.
    """
    fx, _, fz = cable_drag(vx, 0.0, vz, tx, 0.0, tz, length, rho, diameter, cn, ct, magnitude)
    return fx, fz


@register_jitable
def body_drag_3d_any(vx: Any, vy: Any, vz: Any, drag_factor: Any) -> tuple[Any, Any, Any]:
    """Quadratic drag ``-0.5 rho A C_d |V| V`` on a bluff body in 3-D [N].

    ``drag_factor`` is ``0.5 rho A C_d`` [kg/m].  Compiled inside the kernels that call
    it, plain Python (on floats or CasADi symbols) outside them.
    """
    speed = np.sqrt(vx * vx + vy * vy + vz * vz)
    return -drag_factor * speed * vx, -drag_factor * speed * vy, -drag_factor * speed * vz


#: :func:`body_drag_3d_any` compiled, for callers from Python on floats.
body_drag_3d = njit(cache=True)(body_drag_3d_any)


@njit(cache=True)
def body_drag(vx: float, vz: float, drag_factor: float) -> tuple[float, float]:
    """:func:`body_drag_3d` in the vertical plane [N]: ``(f_x, f_z)``."""
    fx, _, fz = body_drag_3d(vx, 0.0, vz, drag_factor)
    return fx, fz
