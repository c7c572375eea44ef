"""A model given by its nonlinear vector field ``dx/dt = f(x, u)``, flown in closed loop.

The speed-scheduled simple model prescribes its cable length from the whole maneuver, so
it cannot be driven sample by sample as a scheduled :class:`SingleLinkSystem`; the
reduced cable (:mod:`towcable.control.reduction`) is linear, its field ``A (x - x0) +
B u``.  Its
state-space form from :func:`~towcable.control.linearize.linearize` (speed, theta,
theta_rate, deployed length and rate, lagged speed) is an ordinary ODE in the inputs,
and :class:`VectorFieldSystem` integrates it over each held sample with scipy's DOP853.
It offers what :func:`~towcable.control.closed_loop.simulate_closed_loop` uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError
from towcable.case.profile import InputProfile
from towcable.control.linear_model import LinearModel
from towcable.systems import CompiledSolution, SystemBase

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class VectorFieldSystem(SystemBase):
    """The nonlinear model behind a :class:`LinearModel`, started at its operating point."""

    linear: LinearModel
    profile: InputProfile
    name: str = "calibrated"
    default_method: str = "DOP853"
    #: its own DOP853 piece (with the closed loop's first step), not scipy's default
    compiled_methods: ClassVar[tuple[str, ...]] = ("DOP853",)
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {s: i for i, s in enumerate(self.linear.states)})

    def driven(self, profile: InputProfile) -> VectorFieldSystem:
        """The same model under other inputs."""
        return VectorFieldSystem(self.linear, profile, self.name)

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
        """``dx/dt = f(x, u)`` with the inputs at ``t``."""
        return np.real(np.asarray(self.linear.nonlinear(y.astype(complex),
                                                        self._inputs(t).astype(complex))))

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


def scheduled_state_space(case: Any, calibration: Any) -> VectorFieldSystem:
    """The calibrated, speed-scheduled improved model of ``case`` as a closed-loop system."""
    from towcable.control.linearize import linearize

    linear = linearize(case, "improved", calibration=calibration)
    return VectorFieldSystem(linear, case.profile())
