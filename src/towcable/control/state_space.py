"""A model given by its nonlinear vector field ``dx/dt = f(x, u)``, flown in closed loop.

The speed-scheduled simple model prescribes its cable length from the whole maneuver, so
it cannot be driven sample by sample as a scheduled :class:`SingleLinkSystem`; the
reduced cable (:mod:`towcable.control.reduction`) is linear, its field ``A (x - x0) +
B u``.  Its
state-space form from :func:`~towcable.control.linearize.linearize` (speed, theta,
theta_rate, deployed length and rate, lagged speed) is an ordinary ODE in the inputs,
and :class:`VectorFieldSystem` integrates it over each held sample with scipy's DOP853.
It offers what :func:`~towcable.control.closed_loop.simulate_closed_loop` uses.

In turbulence (a straight tow) the gusts enter through the linearisation's gust entry:
``dx/dt = f(x, u) + sum_p B_p g(t, p)``, with ``g(t, p)`` the case's frozen field sampled
where each point of the steady state is (its forward and up offsets from the aircraft,
which has flown the profile's distance through the air mass), the field the case's
nonlinear models fly.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError
from towcable.case.profile import InputProfile
from towcable.case.turbulence import GustField, case_field
from towcable.control.linear_model import LinearModel
from towcable.systems import CompiledSolution, SystemBase

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class VectorFieldSystem(SystemBase):
    """The nonlinear model behind a :class:`LinearModel`, started at its operating point."""

    linear: LinearModel
    profile: InputProfile
    name: str = "calibrated"
    #: the field its gusts come from (``None``: still air); the linearisation's gust
    #: entry carries them (module docstring)
    gust_field: GustField | None = None
    default_method: str = "DOP853"
    #: its own DOP853 piece (with the closed loop's first step), not scipy's default
    compiled_methods: ClassVar[tuple[str, ...]] = ("DOP853",)
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {s: i for i, s in enumerate(self.linear.states)})
        if self.gust_field is not None and (self.linear.disturbance is None
                                            or self.linear.frame != "plane"):
            raise InputError("a state-space model meets gusts through its linearisation's "
                             "gust entry, on a straight tow")

    def driven(self, profile: InputProfile) -> VectorFieldSystem:
        """The same model under other inputs (and in the same air)."""
        return VectorFieldSystem(self.linear, profile, self.name, gust_field=self.gust_field)

    @functools.cached_property
    def _sampling(self) -> tuple[Any, ...]:
        # what every sample of the field shares: its kernel tuple, the points, the columns
        d = self.linear.disturbance
        assert self.gust_field is not None and d is not None
        zero = np.zeros(d.forward.size)
        return (self.gust_field.kernel(), zero, np.ascontiguousarray(d.forward, dtype=float),
                np.ascontiguousarray(d.lateral, dtype=float),
                np.ascontiguousarray(d.up, dtype=float),
                [GUST_COLUMNS[name] for name in d.inputs])

    def gusts(self, t: float) -> FloatArray:
        """The gusts at the linearisation's points at ``t`` [m/s]: ``(inputs, points)``."""
        from towcable.kernels.gust_field import heading_gusts_at

        kernel, zero, forward, lateral, up, columns = self._sampling
        east = zero + float(self.profile.distance(t))
        sampled = heading_gusts_at(kernel, east, zero, zero, forward, lateral, up)
        return np.asarray(sampled[:, columns].T, dtype=float)

    def initial_state(self) -> FloatArray:
        """The operating point's state."""
        return self.linear.operating_point.state.copy()

    def max_step(self) -> float:
        """No step limit: the model is not stiff."""
        return math.inf

    def maneuver_duration(self) -> float:
        """None: a closed loop gives its own duration."""
        raise InputError("the calibrated state-space model flies a closed loop's duration; "
                         "pass duration=")

    def _inputs(self, t: float) -> FloatArray:
        return np.array([float(self.profile.aircraft_acceleration(t)),
                         float(self.profile.reel_acceleration(t))])

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dx/dt = f(x, u)`` with the inputs at ``t`` (and the gusts' entry)."""
        rate = np.real(np.asarray(self.linear.nonlinear(y.astype(complex),
                                                        self._inputs(t).astype(complex))))
        if self.gust_field is None:
            return rate
        d = self.linear.disturbance
        assert d is not None
        return np.asarray(rate + np.einsum("isp,ip->s", d.B, self.gusts(t)), dtype=float)

    def integrate_compiled(self, t0: float, t1: float, y0: FloatArray, t_eval: FloatArray,
                           rtol: float, atol: float, max_step: float, h0: float,
                           method: str | None = None, monitor: FloatArray | None = None
                           ) -> CompiledSolution:
        """One held interval with DOP853 (the name matches the compiled systems'; a
        linear model has no slack to watch)."""
        from scipy.integrate import solve_ivp

        sol = solve_ivp(self.rhs, (t0, t1), y0, method="DOP853", t_eval=t_eval, rtol=rtol,
                        atol=atol, first_step=min(h0, t1 - t0))
        status = 0 if sol.success else -1
        y_end = sol.y[:, -1] if sol.y.size else y0
        return CompiledSolution(sol.t, sol.y, y_end, status, str(sol.message), int(sol.nfev),
                                0, 0, h0, float(sol.t[-1]) if sol.t.size else t0)

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """Tip position and rates (complex step along the motion), angle, lengths and inputs."""
        out: dict[str, list[float]] = {k: [] for k in (
            "tip_behind", "tip_below", "tip_behind_rate", "tip_below_rate", "theta",
            "chord_length", "cable_length", "speed", "aircraft_acceleration",
            "reel_acceleration")}
        h = 1e-30
        for k in range(t.size):
            x = y[:, k]
            tip = np.real(self.linear.output_map(x.astype(complex)))
            rates = self.rhs(float(t[k]), x)
            # Tip rates by complex step along the trajectory: d tip / dt = (d tip / dx) x'.
            rate = np.imag(self.linear.output_map(x + 1j * h * rates)) / h
            out["tip_behind"].append(tip[0])
            out["tip_below"].append(tip[1])
            out["tip_behind_rate"].append(rate[0])
            out["tip_below_rate"].append(rate[1])
            # the reduced cable has no angle state: its chord's angle (eqs. 14, 16)
            out["theta"].append(x[self._index["theta"]] if "theta" in self._index
                                else math.atan2(tip[0], tip[1]))
            out["chord_length"].append(math.hypot(tip[0], tip[1]))
            out["cable_length"].append(tip[2])
            out["speed"].append(x[self._index["speed"]])
            u = self._inputs(float(t[k]))
            out["aircraft_acceleration"].append(u[0])
            out["reel_acceleration"].append(u[1])
        return {k: np.asarray(v, dtype=float) for k, v in out.items()}


#: The gust inputs' columns in the field's heading frame (forward, right, up).
GUST_COLUMNS = {"gust_u": 0, "gust_v": 1, "gust_w": 2}


def scheduled_state_space(case: Any, calibration: Any) -> VectorFieldSystem:
    """The calibrated, speed-scheduled improved model of ``case`` as a closed-loop system;
    in turbulence with its breathing states (when it has gust terms) and the case's field."""
    from towcable.control.linearize import linearize

    field_ = case_field(case, case.profile())
    linear = linearize(case, "improved", calibration=calibration,
                       gust_states=field_ is not None)
    return VectorFieldSystem(linear, case.profile(), gust_field=field_)


def in_the_air(case: Any, linear: LinearModel, name: str) -> VectorFieldSystem:
    """``linear``'s model (the reduced cable, say) flown in ``case``'s air."""
    return VectorFieldSystem(linear, case.profile(), name, gust_field=case_field(
        case, case.profile()))
