"""Reduced models of the cable by balanced truncation, with the a-priori error bound.

:func:`reduce` truncates a :class:`~towcable.control.linear_model.LinearModel` (the
cable's, ``multi``) to ``order`` states with SLICOT's square-root balance and truncate
(``AB09AD`` through slycot, the routine python-control's ``balred`` calls for a stable
system; called directly here for its Hankel singular values).  The input integrators
(speed, deployed length, reel rate: poles at 0) are not balanced: the stable part is
decoupled from them by a Sylvester equation (``x_s = z_s + X x_i``, so the integrators
keep their states and names), and the stable part ``G_s`` alone is balanced and
truncated, so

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
    """``lm`` truncated to ``order`` states (module docstring), named ``reduced``: the
    input integrators whole, under their own names (speed, deployed length, reel rate),
    and ``order - integrators`` balanced states of the stable part (deviations, zero at
    the operating point)."""
    try:
        from slycot import ab09ad
    except ImportError as exc:  # pragma: no cover - the test extra installs it
        raise InputError("balanced truncation needs slycot: pip install "
                         "'towcable[reduce]'") from exc
    from scipy.linalg import solve_sylvester

    n = lm.A.shape[0]
    integ = integrator_states(lm.A)
    count = int(integ.sum())
    if not isinstance(order, int) or isinstance(order, bool) or not count <= order < n:
        raise InputError(f"reduce = {order!r}: must be an integer from {count} (the input "
                         f"integrators kept) to {n - 1} (below the {lm.model} model's {n} "
                         f"states)")
    scale = dict(scale or {})
    u_scale = np.array([scale.get(name, 1.0) for name in lm.inputs])
    y_scale = np.array([scale.get(name, 1.0) for name in lm.outputs])
    dist = lm.disturbance
    columns = [lm.B * u_scale]
    if dist is not None:
        g_scale = np.array([scale.get(name, 1.0) for name in dist.inputs])
        columns += [dist.B[j] * g_scale[j] for j in range(len(dist.inputs))]
    big_b = np.hstack(columns)
    s_, i_ = np.flatnonzero(~integ), np.flatnonzero(integ)
    a_ss, a_si, a_ii = (lm.A[np.ix_(s_, s_)], lm.A[np.ix_(s_, i_)], lm.A[np.ix_(i_, i_)])
    # decouple the stable part: x_s = z_s + X x_i with A_ss X - X A_ii + A_si = 0
    x = solve_sylvester(a_ss, -a_ii, -a_si)
    b_s = big_b[s_] - x @ big_b[i_]
    c_s = lm.C[:, s_] / y_scale[:, None]
    kept = order - count
    nr, ar, br, cr, hsv = ab09ad("C", "B", "N", s_.size, big_b.shape[1], c_s.shape[0],
                                 a_ss.copy(), b_s.copy(), c_s.copy(), nr=kept)
    ar, br, cr = ar[:nr, :nr], br[:nr], cr[:, :nr] * y_scale[:, None]
    hsv = np.asarray(hsv[:s_.size], dtype=float)
    bound = float(2.0 * np.sum(hsv[nr:]))
    m = lm.B.shape[1]
    size = nr + count
    a = np.zeros((size, size))
    a[:nr, :nr], a[nr:, nr:] = ar, a_ii
    b_control = np.vstack([br[:, :m] / u_scale, lm.B[i_]])
    c = np.hstack([cr, lm.C[:, s_] @ x + lm.C[:, i_]])
    disturbance = None
    if dist is not None:
        points = dist.forward.size
        g_scale = np.array([scale.get(name, 1.0) for name in dist.inputs])
        bg = np.stack([np.vstack([br[:, m + j * points: m + (j + 1) * points] / g_scale[j],
                                  dist.B[j][i_]]) for j in range(len(dist.inputs))])
        disturbance = Disturbance(dist.inputs, bg, dist.D.copy(), dist.forward, dist.up,
                                  dist.lateral, dist.speed)
    x0 = np.concatenate([np.zeros(nr), lm.operating_point.state[i_]])
    y0 = np.real(np.asarray(lm.output_map(lm.operating_point.state)))
    positions = c[:y0.size]

    def field_(state: Any, v: Any) -> Any:
        return a @ (state - x0) + b_control @ v

    def output(state: Any) -> Any:
        return y0 + positions @ (state - x0)

    reduction = Reduction(n, size, count, hsv, bound, scale)
    point = replace(lm.operating_point, state=x0)
    names = (*(f"balanced_{k + 1}" for k in range(nr)), *(lm.states[k] for k in i_))
    return replace(lm, model="reduced", A=a, B=b_control, C=c, D=lm.D.copy(), states=names,
                   operating_point=point, nonlinear=field_, output_map=output,
                   disturbance=disturbance, reduction=reduction, turn_shift=None)
