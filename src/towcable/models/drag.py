"""Aerodynamic drag formulas shared by the models: one place for each formula.

All functions are numba kernels on floats.  Velocities are those of the body relative to
the (still) air, so the force opposes them.

Cable elements use the cross-flow (independence) principle: the velocity is split into
its components along the element tangent ``t`` and normal to it, each with its own
quadratic drag (Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3; the usual lumped-mass cable
practice, e.g. Williams, Sgarioto and Trivailo 2005; Hall's MoorDyn).

* normal: ``-0.5 rho d l C_n |v_n| v_n`` on the projected area ``d l``;
* tangential: ``-0.5 rho a l C_t |v_t| v_t`` with ``a = d`` (projected, the default, as in
  NOTES.md) or ``a = pi d`` (wetted perimeter, as MoorDyn and most marine codes use).

The tangential reference is folded into the coefficient passed as ``ct`` (``C_t`` or
``pi C_t``) by the caller, so the kernel is the same for both.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def crossflow_drag(
    vx: float, vz: float, tx: float, tz: float, length: float,
    rho: float, diameter: float, cn: float, ct: float,
) -> tuple[float, float]:
    """Cross-flow drag on a straight piece of cable [N].

    Parameters
    ----------
    vx, vz : float
        Velocity of the cable piece relative to the air [m/s].
    tx, tz : float
        Unit tangent of the piece (either sense: the formula is even in ``t``).
    length : float
        Length of the piece [m].
    rho, diameter : float
        Air density [kg/m^3] and cable diameter [m].
    cn, ct : float
        Normal coefficient and tangential coefficient times its reference ratio
        (1 for the diameter, pi for the wetted perimeter).
    """
    vt = vx * tx + vz * tz
    vtx = vt * tx
    vtz = vt * tz
    vnx = vx - vtx
    vnz = vz - vtz
    vn = math.sqrt(vnx * vnx + vnz * vnz)
    q = 0.5 * rho * diameter * length
    return (
        -q * (cn * vn * vnx + ct * abs(vt) * vtx),
        -q * (cn * vn * vnz + ct * abs(vt) * vtz),
    )


@njit(cache=True)
def body_drag(vx: float, vz: float, drag_factor: float) -> tuple[float, float]:
    """Quadratic drag ``-0.5 rho A C_d |V| V`` on a bluff body [N].

    ``drag_factor`` is ``0.5 rho A C_d`` [kg/m].
    """
    speed = math.sqrt(vx * vx + vz * vz)
    return -drag_factor * speed * vx, -drag_factor * speed * vz
