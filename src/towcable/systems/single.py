"""The single-link model of a case (eqs. 1-6) with the adjustments of eqs. 9-10.

``p1`` may be a constant or vary with time and state (a :class:`P1Law`); ``p2`` scales
the cable length, ``l = L (1 + p2)``, and with it the reel acceleration, so that eq. 10
holds at all times.  The run starts from the analytic equilibrium (eq. 7) of the adjusted
model at the initial speed.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError

if TYPE_CHECKING:
    pass

from towcable.case.case import Case
from towcable.case.piecewise import Piecewise, concatenate, constant, hermite, linear_through
from towcable.case.profile import InputProfile
from towcable.case.turbulence import GustField, case_field, gust_outputs
from towcable.kernels import single_link as sl
from towcable.kernels import single_link_solver as solver
from towcable.kernels.gust_field import still_air
from towcable.systems import CompiledSolution, SystemBase

FloatArray = NDArray[np.float64]

SOLVER_MESSAGES = {
    solver.SUCCESS: "ok",
    solver.STEP_TOO_SMALL: "the step size fell below round-off",
    solver.NON_FINITE: "the state became non-finite",
}


#: Knot spacing of the time polynomials built for scheduled laws [s].
TIME_POLY_SPACING = 0.25


@dataclass(frozen=True)
class TimeForm:
    """A p1 law for the compiled kernel: ``p1_base(t) + gain_on * s(t) l/(K1 + K2/l)
    thetadot``, with ``s`` the swing-damping schedule (``None``: 1)."""

    base: Piecewise
    gain_on: bool = False
    k1: float = 1.0
    k2: float = 0.0
    gain_scale: Piecewise | None = None


@dataclass(frozen=True)
class GustTerms:
    """How the calibrated link meets a gust (docs/calibration.md, "True to gusts").

    The payload's drag sees its gust times the admittances ``(a_u, a_w)``, and the link
    breathes: ``l = l_s (1 + eta)`` with ``eta'' = w^2 (b_u g_u + b_w g_w - eta) - 2 w
    eta'``, ``(g_u, g_w)`` the gust at the payload (forward, up) [m/s].  In still air
    ``eta`` stays 0 and the model is the step-fitted one.
    """

    admittance_u: float = 1.0
    admittance_w: float = 1.0
    breathing_u: float = 0.0  # b_u [s/m]
    breathing_w: float = 0.0  # b_w [s/m]
    breathing_frequency: float = 1.0  # w [rad/s]

    def constants(self) -> tuple[float, float, float, float, float]:
        """The kernel's constants ``(a_u, a_w, b_u, b_w, w)``."""
        return (self.admittance_u, self.admittance_w, self.breathing_u, self.breathing_w,
                self.breathing_frequency)

    def as_dict(self) -> dict[str, float]:
        """The terms under their JSON names."""
        return {"admittance_u": self.admittance_u, "admittance_w": self.admittance_w,
                "breathing_u_s_m": self.breathing_u, "breathing_w_s_m": self.breathing_w,
                "breathing_frequency_rad_s": self.breathing_frequency}


class P1Law(Protocol):
    """The payload drag adjustment p1 (eq. 9) as a function of time and state."""

    def __call__(self, t: float, q: FloatArray) -> float: ...

    def time_form(self, profile: InputProfile) -> TimeForm:
        """The same law as piecewise polynomials in time (for the compiled kernel)."""
        ...


def hermite_in_time(profile: InputProfile,
                    values: Callable[[dict[str, FloatArray]], tuple[FloatArray, FloatArray]],
                    spacing: float = TIME_POLY_SPACING) -> Piecewise:
    """A C1 piecewise cubic in time, built segment by segment from one-sided inputs.

    ``values(inputs)`` returns ``(f, df/dt)`` at the times ``inputs["t"]``; each segment
    between breakpoints gets its own Hermite spline, so derivative jumps at a breakpoint
    are kept.
    """
    pieces = []
    for a, b in profile.segments():
        grid = np.linspace(a, b, max(2, int(np.ceil((b - a) / spacing)) + 1))
        inputs = {"t": grid, **profile.one_sided(grid, a, b)}
        pieces.append(hermite(grid, *values(inputs)))
    return concatenate(pieces)


@dataclass(frozen=True)
class ConstantP1:
    """p1 held constant (0 for the unadjusted model)."""

    value: float = 0.0

    def __call__(self, t: float, q: FloatArray) -> float:
        return self.value

    def time_form(self, profile: InputProfile) -> TimeForm:
        """The constant p1 in the compiled kernel's form."""
        return TimeForm(constant(self.value, 0.0, profile.duration))


@dataclass(frozen=True)
class EmpiricalP1:
    """Eq. 21: ``p1 = p1E + l / (K1 + K2 / l) * thetadot`` with the model's own state."""

    p1e: float
    k1: float
    k2: float

    def __call__(self, t: float, q: FloatArray) -> float:
        length = q[4]
        return sl.matched_p1(self.p1e, length, q[3], self.k1, self.k2)

    def time_form(self, profile: InputProfile) -> TimeForm:
        """Eq. 21 in the compiled kernel's form (p1E and the gain switched on)."""
        return TimeForm(constant(self.p1e, 0.0, profile.duration), True, self.k1, self.k2)


@dataclass(frozen=True)
class TabulatedP1:
    """p1(t) replayed from samples (linear interpolation), e.g. eq. 12 on a multi-link run."""

    t: FloatArray
    p1: FloatArray

    def __call__(self, t: float, q: FloatArray) -> float:
        return float(np.interp(t, self.t, self.p1))

    def time_form(self, profile: InputProfile) -> TimeForm:
        """The tabulated p1(t) as exact pieces."""
        return TimeForm(linear_through(self.t, self.p1))


class LengthLaw(Protocol):
    """A cable length imposed on the model instead of ``L (1 + p2)`` driven by the reel."""

    def __call__(self, t: Any, speed: Any) -> tuple[Any, Any, Any]:
        """``(l, ldot, lddot)`` at time(s) ``t`` and aircraft speed(s) ``speed``."""
        ...

    def time_form(self, profile: InputProfile) -> Piecewise:
        """``l(t)`` piecewise in time (its derivatives give ldot, lddot), for the kernel."""
        ...


@dataclass(frozen=True)
class PrescribedLength:
    """A cable length imposed over time (the exact replay's ``l_E(t)``), as a C1 cubic
    Hermite spline through samples of ``l`` and ``ldot`` [s, m, m/s]."""

    t: FloatArray
    length: FloatArray
    length_rate: FloatArray
    spline: Piecewise = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "spline", hermite(self.t, self.length, self.length_rate))

    def __call__(self, t: Any, speed: Any = None) -> tuple[Any, Any, Any]:
        """``(l, ldot, lddot)`` at ``t`` (the speed plays no part)."""
        s = self.spline
        return s(t), s(t, 1), s(t, 2)

    def time_form(self, profile: InputProfile) -> Piecewise:
        """The prescribed length as exact pieces."""
        return self.spline


@dataclass(frozen=True)
class SingleLinkSystem(SystemBase):
    """The paper's simple model for one case."""

    case: Case
    p1: P1Law = field(default_factory=ConstantP1)
    p2: float = 0.0
    name: str = "single"
    default_method: str = "DOPRI5"
    compiled_methods: ClassVar[tuple[str, ...]] = ("DOPRI5",)
    length_law: LengthLaw | None = None  # overrides L (1 + p2) and the reel
    #: the calibrated model's gust terms (with a length law: states 4, 5 breathe)
    gust_terms: GustTerms | None = None
    theta0: float | None = None  # start here instead of at the equilibrium [rad]
    thetadot0: float = 0.0  # [rad/s]

    # Derived once; not part of the identity.
    profile: InputProfile = field(init=False, repr=False, compare=False)
    #: the turbulence its payload flies through (:mod:`towcable.case.turbulence`), or None
    gust_field: GustField | None = field(init=False, repr=False, compare=False)
    _base_drag: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = self.case
        object.__setattr__(self, "profile", c.profile())
        field_ = case_field(c, self.profile)
        object.__setattr__(self, "gust_field", field_)
        drag = 0.5 * c.environment.air_density * c.payload.drag_area * c.payload.drag_coefficient
        object.__setattr__(self, "_base_drag", drag)

    @property
    def length_scale(self) -> float:
        """``1 + p2``: the model's link over the deployed length."""
        return 1.0 + self.p2

    def initial_state(self) -> FloatArray:
        """The steady tow (eqs. 7-8) at the start."""
        c = self.case
        length = c.cable.length * self.length_scale
        q = np.array([0.0, c.tow.speed, 0.0, 0.0, length, 0.0])
        if self.length_law is not None:
            q[4], q[5], _ = (float(v) for v in self.length_law(0.0, c.tow.speed))
        q[3] = self.thetadot0
        if self.theta0 is None:
            p1 = self.p1(0.0, q)
            q[2] = sl.equilibrium_angle(  # at the model's own length (a length law sets it)
                c.tow.speed, q[4], c.environment.gravity, self._base_drag * (1.0 + p1),
                c.payload.mass, c.lumped_mass_per_length,
            )
        else:
            q[2] = self.theta0
        if self.breathes:
            q[4] = q[5] = 0.0  # eta and its rate
        return q

    @property
    def breathes(self) -> bool:
        """Whether states 4 and 5 are the breathing's ``eta`` and its rate (kernel mode 2)."""
        return self.gust_terms is not None and self.length_law is not None

    def max_step(self) -> float:
        # An explicit method stepping past its stability bound on the swing mode lets
        # round-off grow until the error estimate notices; 1/20 of the pendulum period
        # keeps h * omega < 0.32.
        """The largest step [s] (none for DOPRI5's error control)."""
        c = self.case
        period = 2 * math.pi * math.sqrt(c.cable.length * self.length_scale
                                         / max(c.environment.gravity, 1e-9))
        return period / 20.0

    @property
    def gust_kernel(self) -> tuple[Any, ...]:
        """The field as the compiled kernel reads it (no layers in still air)."""
        return self.gust_field.kernel() if self.gust_field is not None else still_air()

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` of eq. 4 at ``t``."""
        if self.gust_field is not None or self.breathes:  # the compiled one samples a field
            polys, consts = self.compiled_inputs()
            return solver.evaluate(t, np.ascontiguousarray(y, dtype=float),
                                   self.profile.duration, polys, consts)[0]
        c = self.case
        u1 = float(self.profile.aircraft_acceleration(t))
        if self.length_law is None:
            u2 = float(self.profile.reel_acceleration(t)) * self.length_scale
        else:
            length, rate, accel = self.length_law(t, y[1])
            y = y.copy()
            y[4], y[5], u2 = float(length), float(rate), float(accel)
        drag = self._base_drag * (1.0 + self.p1(t, y))
        return sl.rhs(y, u1, u2, c.environment.gravity, drag, c.payload.mass,
                      c.lumped_mass_per_length)

    def compiled_inputs(self) -> tuple[tuple[Any, ...], tuple[float | int, ...]]:
        """The laws as time polynomials and constants for the compiled kernel (cached)."""
        cached = self.__dict__.get("_compiled")
        if cached is not None:
            return cached
        c, p = self.case, self.profile
        form = self.p1.time_form(p)
        length = (self.length_law.time_form(p) if self.length_law is not None
                  else constant(0.0, 0.0, p.duration))
        arrays = tuple(np.ascontiguousarray(a, dtype=float) for a in (
            p.aircraft_acceleration.x, p.aircraft_acceleration.c,
            p.reel_acceleration.x, p.reel_acceleration.c,
            form.base.x, form.base.c, length.x, length.c))
        scale = form.gain_scale if form.gain_scale is not None else constant(1.0, 0.0,
                                                                              p.duration)
        polys = (*arrays, *(np.ascontiguousarray(a, dtype=float) for a in (scale.x, scale.c)),
                 self.gust_kernel)
        mode = 0 if self.length_law is None else 2 if self.breathes else 1
        terms = self.gust_terms.constants() if self.gust_terms is not None else (
            GustTerms().constants())
        consts = (c.environment.gravity, self._base_drag, c.payload.mass,
                  c.lumped_mass_per_length, form.gain_on, form.k1, form.k2, mode,
                  self.length_scale, *terms)
        object.__setattr__(self, "_compiled", (polys, consts))
        return polys, consts

    def integrate_compiled(self, t0: float, t1: float, y0: FloatArray, t_eval: FloatArray,
                           rtol: float, atol: float, max_step: float, h0: float,
                           method: str | None = None,
                           monitor: FloatArray | None = None) -> CompiledSolution:
        """Dormand-Prince 5(4) from ``t0`` to ``t1`` (no input breakpoint inside), in numba
        (``method``, if given, must be ``"DOPRI5"``)."""
        if method not in (None, "DOPRI5"):
            raise InputError(f"method = {method!r}: the single-link model's compiled "
                             "integrator is DOPRI5")
        polys, consts = self.compiled_inputs()
        y, samples, h_next, status, nfev, reached = solver.integrate(
            y0, t0, t1, t_eval, h0, rtol, atol, max_step, polys, consts)
        return CompiledSolution(t_eval[: samples.shape[0]], samples.T, y, status,
                                SOLVER_MESSAGES.get(status, "unknown status"), nfev, 0, 0,
                                h_next, reached)

    def integrate_whole(self, edges: FloatArray, grid: FloatArray, rtol: float,
                        atol: float, max_step: float, h0: float, method: str | None = None,
                        monitor: FloatArray | None = None
                        ) -> tuple[FloatArray, FloatArray, int, int]:
        """The whole run in one compiled call: Dormand-Prince over every segment
        ``[edges[i], edges[i + 1]]`` (step size handed on), sampled on ``grid``.

        Returns ``(states (6, n_t), kernel outputs (7, n_t), status, n_rhs)``; step for
        step the segment-by-segment run of :meth:`integrate_compiled`.
        """
        polys, consts = self.compiled_inputs()
        samples, extra, status, nfev = solver.integrate_grid_outputs(
            self.initial_state(), edges, grid, h0, rtol, atol, max_step, polys, consts)
        return samples.T, extra, status, nfev

    def outputs(self, t: FloatArray, y: FloatArray, extra: FloatArray | None = None
                ) -> dict[str, FloatArray]:
        """Tip position, rates and accelerations (exact, from the right-hand side) and
        the inputs at the samples ``t``; ``extra`` is the kernel's
        :data:`~towcable.kernels.single_link_solver.OUTPUT_ROWS` if already computed."""
        if extra is None:
            polys, consts = self.compiled_inputs()
            extra = solver.sample_outputs(np.ascontiguousarray(t, dtype=float),
                                          np.ascontiguousarray(y.T), float(t[-1]), polys,
                                          consts)
        (length, _, _, _, p1, u1, u2, behind, below, behind_rate, below_rate, behind_acc,
         below_acc) = extra
        # the aircraft's own position is the distance flown through the air (state x)
        gusts = gust_outputs(self.gust_field, y[0], 0.0, 0.0, -behind, 0.0, -below)
        return {
            **gusts,
            "tip_behind": behind,
            "tip_below": below,
            "tip_behind_rate": behind_rate,
            "tip_below_rate": below_rate,
            "tip_behind_acceleration": behind_acc,
            "tip_below_acceleration": below_acc,
            "theta": y[2],
            "theta_rate": y[3],
            "chord_length": length,
            "cable_length": length,
            "speed": y[1],
            "aircraft_acceleration": u1,
            "reel_acceleration": u2,
            "p1": p1,
        }

    def driven(self, profile: InputProfile) -> SingleLinkSystem:
        """The same model with its inputs from ``profile`` (closed loop: one sample's
        inputs); its length must follow the reel, not a prescribed law."""
        if self.length_law is not None:
            raise InputError(f"the {self.name} model prescribes its cable length; a "
                             "controller cannot drive it")
        twin = copy.copy(self)
        object.__setattr__(twin, "profile", profile)
        twin.__dict__.pop("_compiled", None)
        return twin
