"""Reduced models of the cable by balanced truncation, with the a-priori error bound.

:func:`reduce` truncates a :class:`~towcable.control.linear_model.LinearModel` (the
cable's, ``multi``) to ``order`` states with SLICOT's square-root balance and truncate
(``AB09MD`` through slycot, the routine python-control's ``balred`` calls; called
directly here for its Hankel singular values).  The input integrators (speed, deployed
length, reel rate: poles at 0) are not balanced: they are kept whole, and the rest, the
stable part ``G_s``, is balanced and truncated, so

``||G - G_r||_inf <= 2 (sigma_{k+1} + ... + sigma_n)``

with ``sigma`` the Hankel singular values of ``G_s`` and ``k = order - integrators``
(Enns 1984; Glover 1984).  The system reduced has every output of the model and as
inputs the control inputs and the gust at every point separately (each point's own
column, so the delays stay exact outside the reduced model, and the bound holds for each
point's gust channel); signals are in SI units unless ``scale`` names others.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError
from towcable.control.frequency import integrator_states
from towcable.control.linear_model import Disturbance, LinearModel

FloatArray = NDArray[np.float64]

#: The stability boundary given to AB09MD: eigenvalues with real parts above it (the
#: integrators, exactly 0) are kept whole [1/s].
ALPHA = -1e-9


@dataclass(frozen=True)
class Reduction:
    """How a reduced model was made: its Hankel singular values and error bound."""

    full_order: int
    order: int
    integrators: int  # kept whole
    hankel_singular_values: FloatArray  # of the stable part, descending
    error_bound: float  # 2 sum of the singular values truncated (scaled units)
    scale: dict[str, float]

    def to_dict(self) -> dict[str, Any]:
        """The JSON keys ``towcable linearize --reduce`` adds."""
        return {"full_order": self.full_order, "order": self.order,
                "integrators_kept": self.integrators,
                "hankel_singular_values": [float(v) for v in self.hankel_singular_values],
                "error_bound": self.error_bound, "scale": dict(self.scale)}


def reduce(lm: LinearModel, order: int, scale: Mapping[str, float] | None = None
           ) -> LinearModel:
    """``lm`` truncated to ``order`` balanced states (module docstring), named
    ``reduced``; its states are deviations from the operating point (zero there)."""
    try:
        from slycot import ab09md
    except ImportError as exc:  # pragma: no cover - the test extra installs it
        raise InputError("balanced truncation needs slycot: pip install "
                                      "'towcable[reduce]'") from exc
    n = lm.A.shape[0]
    integ = int(integrator_states(lm.A).sum())
    if not isinstance(order, int) or isinstance(order, bool) or not integ <= order < n:
        raise InputError(f"reduce = {order!r}: must be an integer from {integ} (the input "
                         f"integrators kept) to {n - 1} (below the {lm.model} model's {n} "
                         f"states)")
    scale = dict(scale or {})
    u_scale = np.array([scale.get(name, 1.0) for name in lm.inputs])
    y_scale = np.array([scale.get(name, 1.0) for name in lm.outputs])
    dist = lm.disturbance
    b = [lm.B * u_scale]
    d = [lm.D * u_scale]
    if dist is not None:
        g_scale = np.array([scale.get(name, 1.0) for name in dist.inputs])
        for j in range(len(dist.inputs)):
            b.append(dist.B[j] * g_scale[j])
            d.append(dist.D[j] * g_scale[j])
    big_b = np.hstack(b)
    big_c = lm.C / y_scale[:, None]
    nr, ar, br, cr, _, hsv = ab09md("C", "B", "N", n, big_b.shape[1], big_c.shape[0],
                                    lm.A.copy(), big_b.copy(), big_c.copy(), alpha=ALPHA,
                                    nr=order)
    ar, br, cr = ar[:nr, :nr], br[:nr], cr[:, :nr]
    stable = nr - integ
    hsv = np.asarray(hsv[:n - integ], dtype=float)
    bound = float(2.0 * np.sum(hsv[stable:]))
    m = lm.B.shape[1]
    b_control = br[:, :m] / u_scale
    c_out = cr * y_scale[:, None]
    disturbance = None
    if dist is not None:
        points = dist.forward.size
        g_scale = np.array([scale.get(name, 1.0) for name in dist.inputs])
        bg = np.stack([br[:, m + j * points: m + (j + 1) * points] / g_scale[j]
                       for j in range(len(dist.inputs))])
        disturbance = Disturbance(dist.inputs, bg, dist.D.copy(), dist.forward, dist.up,
                                  dist.lateral, dist.speed)
    y0 = np.real(np.asarray(lm.output_map(lm.operating_point.state)))
    positions = c_out[:y0.size]

    def field_(x: Any, v: Any) -> Any:
        return ar @ x + b_control @ v

    def output(x: Any) -> Any:
        return y0 + positions @ x

    reduction = Reduction(n, nr, integ, hsv, bound, scale)
    point = replace(lm.operating_point, state=np.zeros(nr))
    return replace(lm, model="reduced", A=ar, B=b_control, C=c_out, D=lm.D.copy(),
                   states=tuple(f"balanced_{k + 1}" for k in range(nr)), operating_point=point,
                   nonlinear=field_, output_map=output, disturbance=disturbance,
                   reduction=reduction, orbit=lm.orbit, turn_shift=None)
