"""The flexible multi-link cable of a case, driven by the case's maneuver.

The reel changes the unstrained length of the element at the aircraft,
``L_0(t) = l(t) - sum(L_1..L_{n-1})`` with ``l(t)`` the deployed length (as MoorDyn and
KiteModels do).  When ``L_0`` grows past ``split_ratio * L/n`` the top element splits (a
new node on its chord, at ``L/n`` above the old top node), and when it shrinks below
``merge_ratio * L/n`` it merges with the element below.  Node masses follow the unstrained
lengths, so the airborne cable mass is always ``w l(t)``: cable on the reel is not in the
air.  The split and merge times are roots of the exact deployed length, so the integrator
stops on them exactly.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError

if TYPE_CHECKING:
    from scipy.sparse import csr_matrix
from towcable.case.constants import CableConstants
from towcable.case.profile import InputProfile
from towcable.case.turbulence import GustField, case_field, gust_outputs
from towcable.kernels import esdirk, slack_events, step_control, trbdf2
from towcable.kernels import multi_link as ml
from towcable.kernels import multi_link_run as run
from towcable.kernels import multi_link_solver as solver
from towcable.kernels.gust_field import node_gusts, still_air
from towcable.statics.shape import StaticShape, static_shape
from towcable.systems import CompiledSolution, SystemBase
from towcable.systems.remesh import jerk, settle_with_rates

FloatArray = NDArray[np.float64]


SOLVER_MESSAGES = {
    step_control.SUCCESS: "ok",
    step_control.STEP_TOO_SMALL: "the step size fell below round-off (stiffness or a singularity)",
    step_control.NON_FINITE: "the state became non-finite",
    step_control.SINGULAR: "the Newton matrix became singular",
    step_control.SLACK_STOP: "an element went slack",
}


@dataclass(frozen=True)
class MultiLinkSystem(SystemBase):
    """The lumped-mass cable of one case; ``below_top`` are the unstrained lengths of
    elements 1..n-1 (element 0, at the aircraft, takes what the reel has paid out)."""

    case: Case
    below_top: FloatArray
    name: str = "multi"
    default_method: str = "ESDIRK43"
    #: the compiled integrators of this model (:mod:`towcable.kernels.esdirk`,
    #: :mod:`towcable.kernels.multi_link_solver`)
    compiled_methods: ClassVar[tuple[str, ...]] = ("ESDIRK43", "TRBDF2")
    #: its kernels estimate their first step after a breakpoint when given ``h0 <= 0``
    estimates_restart_step: ClassVar[bool] = True
    #: positions per node (the 3-D cable, :mod:`towcable.systems.multi_3d`, has 3)
    dims: ClassVar[int] = 2

    constants: CableConstants = field(init=False, repr=False, compare=False)
    profile: InputProfile = field(init=False, repr=False, compare=False)
    _args: tuple[Any, ...] = field(init=False, repr=False, compare=False)
    #: the turbulence it flies through (:mod:`towcable.case.turbulence`), None in still air
    gust_field: GustField | None = field(init=False, repr=False, compare=False)
    _lengths: FloatArray = field(init=False, repr=False, compare=False)
    _sum_below: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        constants = CableConstants.from_params(self.case)
        object.__setattr__(self, "constants", constants)
        object.__setattr__(self, "profile", self._input_profile())
        field = case_field(self.case, self.profile)
        object.__setattr__(self, "gust_field", field)
        kernel = field.kernel() if field is not None else still_air()
        args: tuple[Any, ...] = (*constants.kernel_args(), kernel)
        if self.dims == 3:  # the 3-D cable's right-hand side (chosen when compiled)
            args = solver.spatial_args(args)
        object.__setattr__(self, "_args", args)
        lengths = np.concatenate([[0.0], np.asarray(self.below_top, dtype=float)])
        object.__setattr__(self, "_lengths", lengths)
        object.__setattr__(self, "_sum_below", float(lengths[1:].sum()))

    def _input_profile(self) -> InputProfile:
        """The case's inputs over time (the 3-D cable adds its path and wind)."""
        return self.case.profile()

    @classmethod
    def from_case(cls, case: Case) -> MultiLinkSystem:
        """Equal elements of ``L / n`` (the case's ``cable.elements``)."""
        n = case.cable.elements
        return cls(case, np.full(n - 1, case.cable.length / n))

    @property
    def elements(self) -> int:
        """The number of elements now."""
        return self._lengths.shape[0]

    @property
    def nominal_element(self) -> float:
        """The nominal element length ``L / n`` [m]."""
        return self.case.cable.length / self.case.cable.elements

    def unstrained(self, t: float) -> FloatArray:
        """Unstrained element lengths at time ``t`` [m], element 0 at the aircraft."""
        lengths = self._lengths.copy()
        lengths[0] = float(self.profile.length(t)) - self._sum_below
        return lengths

    def static_shape(self, t: float = 0.0, speed: float | None = None) -> StaticShape:
        """Exact static shape at the speed (default: the maneuver's speed at ``t``)."""
        u = float(self.profile.speed(t)) if speed is None else speed
        return static_shape(self.constants, self.unstrained(t), u)

    def initial_state(self) -> FloatArray:
        """The static shape at the start, at rest in the aircraft's frame."""
        return self.static_shape(0.0).state()

    def max_step(self) -> float:
        """No step limit: the integrators are implicit."""
        return math.inf  # L-stable default method: no stability limit

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` of the cable at ``t`` (in the case's gusts)."""
        p = self.profile
        constants = self._args[:solver.CONSTANTS]
        if self.gust_field is None:
            return ml.rhs(y, self.unstrained(t), float(p.reel_rate(t)), float(p.speed(t)),
                          float(p.aircraft_acceleration(t)), *constants)
        gusts = node_gusts(self._args[solver.CONSTANTS], float(p.distance(t)), 0.0, 0.0, y, 2)
        return ml.rhs_in_gusts(y, self.unstrained(t), float(p.reel_rate(t)),
                               float(p.speed(t)), float(p.aircraft_acceleration(t)), gusts,
                               *constants)

    def chunk_inputs(self, t0: float, t1: float) -> tuple[FloatArray, FloatArray]:
        """Polynomial pieces of speed, u1, deployed length, reel speed valid on [t0, t1]."""
        return self.profile.pieces(t0, t1)

    def integrate_compiled(self, t0: float, t1: float, y0: FloatArray, t_eval: FloatArray,
                           rtol: float, atol: float, max_step: float, h0: float,
                           method: str | None = None, monitor: FloatArray | None = None
                           ) -> CompiledSolution:
        """ESDIRK 4(3) (default) or TR-BDF2 from ``t0`` to ``t1`` (no input breakpoint
        inside), all in numba; ``h0 <= 0`` asks the kernel to estimate the first step.
        ``monitor`` (:meth:`slack_monitor`) accounts slack at every step."""
        coef, lefts = self.chunk_inputs(t0, t1)
        lengths = self._lengths.copy()
        method = method or self.default_method
        watch = slack_events.off() if monitor is None else monitor
        if method == "TRBDF2":
            y, samples, h_next, status, nfev, steps, rejected, reached = trbdf2.integrate(
                y0, t0, t1, t_eval, h0, rtol, atol, max_step, coef, lefts, lengths,
                self._sum_below, self._args, watch)
        elif method in esdirk.TABLEAUX:
            y, samples, h_next, status, nfev, steps, rejected, reached = \
                esdirk.integrate_esdirk(y0, t0, t1, t_eval, h0, rtol, atol, max_step, coef,
                                        lefts, lengths, self._sum_below, self._args,
                                        *esdirk.TABLEAUX[method], watch)
        else:
            raise InputError(f"method = {method!r}: the multi-link model's compiled "
                             f"integrators are {', '.join(self.compiled_methods)}")
        return CompiledSolution(t_eval[: samples.shape[0]], samples.T, y, status,
                                SOLVER_MESSAGES.get(status, "unknown status"),
                                nfev, steps, rejected, h_next, reached)

    def integrate_whole(self, edges: FloatArray, grid: FloatArray, rtol: float,
                        atol: float, max_step: float, h0: float, method: str | None = None,
                        monitor: FloatArray | None = None
                        ) -> tuple[FloatArray, FloatArray, int, int] | None:
        """The whole run in one compiled call (:mod:`towcable.kernels.multi_link_run`):
        every segment ``[edges[i], edges[i + 1]]``, sampled on ``grid``, with the
        outputs.  Step for step the segment-by-segment run; ``None`` for the 3-D cable
        (whose outputs need Python), which then runs segment by segment.

        Returns ``(states (n_state, n_t), kernel outputs (8, n_t), status, n_rhs)``.
        """
        if self.dims != 2:
            return None
        method = method or self.default_method
        pieces = [self.chunk_inputs(float(a), float(b)) for a, b in itertools.pairwise(edges)]
        coefs = np.stack([p[0] for p in pieces])
        lefts = np.stack([p[1] for p in pieces])
        common = (self.initial_state(), edges, grid, h0, rtol, atol, max_step, coefs, lefts,
                  self._lengths.copy(), self._sum_below, self._args,
                  self.constants.axial_stiffness, self.constants.damping)
        watch = slack_events.off() if monitor is None else monitor
        if method == "TRBDF2":
            samples, extra, status, nfev = run.run_trbdf2(*common, watch)
        else:
            samples, extra, status, nfev = run.run_esdirk(*common, *esdirk.TABLEAUX[method],
                                                          watch)
        return samples.T, extra, status, nfev

    def driven(self, profile: InputProfile) -> MultiLinkSystem:
        """The same cable and mesh with its inputs from ``profile`` (closed loop)."""
        # A shallow copy, as copy.copy but without its protocol (once per closed-loop
        # sample): the mesh's arrays are shared and never written.
        twin = object.__new__(type(self))
        twin.__dict__.update(self.__dict__)
        object.__setattr__(twin, "profile", profile)
        return twin

    def banded(self) -> tuple[int, int]:
        """Lower and upper bandwidths of the Jacobian: a node's ``b = 2 d`` states couple
        to its neighbours' (``(7, 5)`` in the plane, ``(11, 8)`` in 3-D)."""
        b = 2 * self.dims
        return 2 * b - 1, 2 * b - 1 - self.dims

    def jacobian_sparsity(self) -> csr_matrix:
        """The block-tridiagonal sparsity for scipy's implicit methods."""
        from scipy.sparse import diags  # only for scipy's BDF and Radau

        size = 2 * self.dims * self.elements
        lo, up = self.banded()
        offsets = list(range(-lo, up + 1))
        return diags([np.ones(size - abs(k)) for k in offsets], offsets, format="csr")

    def node_states(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """Every node behind and below the aircraft and their rates [m, m/s], shape
        ``(n + 1, n_t)`` aircraft first, and every element's tension [N], ``(n, n_t)``."""
        zeros = np.zeros((1, *y.shape[1:]))
        tension = np.empty((self.elements, y.shape[1]))
        for k in range(y.shape[1]):
            lengths = self.unstrained(float(t[k]))
            rate = float(self.profile.reel_rate(float(t[k])))
            tension[:, k], _ = ml.element_tensions(np.ascontiguousarray(y[:, k]), lengths,
                                                   rate, self.constants.axial_stiffness,
                                                   self.constants.damping)
        return {"behind": np.vstack([zeros, -y[0::4]]), "below": np.vstack([zeros, -y[1::4]]),
                "behind_rate": np.vstack([zeros, -y[2::4]]),
                "below_rate": np.vstack([zeros, -y[3::4]]), "tension": tension}

    def outputs(self, t: FloatArray, y: FloatArray, extra: FloatArray | None = None
                ) -> dict[str, FloatArray]:
        """Tip position, rates and accelerations (exact, from the right-hand side), top
        tension, smallest strain and the inputs at samples ``t`` of one segment;
        ``extra``: the whole-run kernel's :data:`~towcable.kernels.multi_link_run.OUTPUT_ROWS`
        if already computed (then ``t`` may span segments)."""
        n = self.elements
        k = 4 * (n - 1)
        if extra is None:
            coef, lefts = self.chunk_inputs(float(t[0]), float(t[-1]))
            kernel = solver.sample_outputs(
                np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(y.T), coef, lefts,
                self._lengths.copy(), self._sum_below, self._args,
                self.constants.axial_stiffness, self.constants.damping)
            # Inputs from the same polynomial pieces the state was integrated with, so a
            # sample on a breakpoint is the consistent one-sided limit: speed, u1, length
            # and the reel speed's slope, by Horner's rule on all rows at once (the
            # operations of np.polyval, so bit for bit the whole-run kernel's).
            s = np.asarray(t, dtype=float)[None, :] - lefts[:3, None]
            values = np.zeros_like(s)
            for j in range(4):
                values = values * s + coef[:3, j:j + 1]
            s_reel = t - lefts[3]
            slope = np.zeros_like(s_reel)
            for j, power in enumerate((3.0, 2.0, 1.0)):
                slope = slope * s_reel + power * coef[3, j]
            extra = np.vstack([kernel, values, slope[None, :]])
        behind, below = -y[k], -y[k + 1]
        return {
            **self._cable_state_outputs(t, y, self.profile.distance(t), 0.0, 0.0, y[k], 0.0,
                                        y[k + 1]),
            "tip_behind": behind,
            "tip_below": below,
            "tip_behind_rate": -y[k + 2],
            "tip_below_rate": -y[k + 3],
            "tip_behind_acceleration": -extra[0],
            "tip_below_acceleration": -extra[1],
            "theta": np.arctan2(behind, below),
            "chord_length": np.hypot(behind, below),
            "speed": extra[4],
            "aircraft_acceleration": extra[5],
            "cable_length": extra[6],
            "reel_acceleration": extra[7],
            "top_tension": extra[2],
            "min_strain": extra[3],
            "elements": np.full(t.shape[0], float(n)),
        }

    def _cable_state_outputs(self, t: FloatArray, y: FloatArray, east: Any, north: Any,
                             heading: Any, tip_forward: Any, tip_left: Any, tip_up: Any
                             ) -> dict[str, FloatArray]:
        """Slack elements and the largest tension at each sample, and the gusts at the
        aircraft (at ``east``, ``north`` in the air mass, flying ``heading``) and the
        payload (forward, left and up of it) in turbulence."""
        t = np.asarray(t, dtype=float)
        top = self.profile.length(t) - self._sum_below
        count, peak = solver.slack_and_peak(
            np.ascontiguousarray(y.T), self._lengths[1:].copy(), np.asarray(top, dtype=float),
            np.asarray(self.profile.reel_rate(t), dtype=float),
            self.constants.axial_stiffness, self.constants.damping)
        gusts = gust_outputs(self.gust_field, east, north, heading, tip_forward, tip_left,
                             tip_up)
        return {"slack_elements": count, "max_tension": peak, **gusts}

    def _thresholds(self) -> tuple[float, float | None]:
        nominal = self.nominal_element
        split = self._sum_below + self.case.multilink.split_ratio * nominal
        merge = self._sum_below + self.case.multilink.merge_ratio * nominal
        return split, (merge if self.elements > 1 else None)

    def next_rebuild(self, t: float) -> float:
        """The next time the top element splits or merges (inf if never)."""
        candidates = [math.inf]
        for level in self._thresholds():
            if level is not None:
                roots = self.profile.length_crossings(level)
                later = roots[roots > t + 1e-9]
                if later.size:
                    candidates.append(float(later.min()))
        return min(candidates)

    def rebuild(self, t: float, y: FloatArray) -> tuple[MultiLinkSystem, FloatArray]:
        """Split or merge the top element at a threshold time.

        A re-mesh must not kick the cable: its highest transverse modes are damped only by
        the air (damping ratio ~1e-4 for Table 1) and, once rung, hold the integrator to
        steps of a fraction of a millisecond for minutes.  Re-lumping mass and drag onto
        a new (or one fewer) node changes the forces on the nodes around it, so after the
        re-mesh every node is moved (by millimetres) until its acceleration is what it was
        before, and the new node's is the cable material's there
        (:func:`towcable.systems.remesh.settle`).  The new node's velocity is the
        material's too: cable leaves the aircraft at the reel speed along the top element
        and moves with the node below at its end.
        """
        top = float(self.profile.length(t)) - self._sum_below
        nominal = self.nominal_element
        tol = 1e-6 * nominal
        d = self.dims
        before = self.rhs(t, y)
        reel_speed = float(self.profile.reel_rate(t))
        reel_accel = float(self.profile.reel_acceleration(t))
        reel_jerk = float(self.profile.reel_acceleration(t, 1))
        span = float(np.linalg.norm(y[0:d]))
        chord = y[0:d] / span
        # Cable leaves the reel at the reel speed unstrained, so at (1 + strain) times it
        # stretched: the speed of the material at the aircraft end of the top element.
        stretch = span / top
        if top >= self.case.multilink.split_ratio * nominal - tol:
            fraction = (top - nominal) / top
            new_node = np.empty(2 * d)
            new_node[0:d] = fraction * y[0:d]  # on the chord, then settled
            new_node[d:] = ((1.0 - fraction) * stretch * reel_speed * chord
                            + fraction * y[d:2 * d])
            targets = np.vstack([(1.0 - fraction) * stretch * reel_accel * chord
                                 + fraction * before[d:2 * d],
                                 before.reshape(-1, 2 * d)[:, d:]])
            system = type(self)(self.case, np.concatenate([[nominal], self._lengths[1:]]))
            system = system.driven(self.profile)
            jerks = jerk(self, t, y, f=before).reshape(-1, 2 * d)[:, d:]
            jerk_targets = np.vstack([(1.0 - fraction) * stretch * reel_jerk * chord
                                      + fraction * jerks[0], jerks])
            return system, settle_with_rates(system, t, np.concatenate([new_node, y]),
                                              targets, jerk_targets)
        if self.elements > 1 and top <= self.case.multilink.merge_ratio * nominal + tol:
            system = type(self)(self.case, self._lengths[2:].copy()).driven(self.profile)
            jerks = jerk(self, t, y, f=before).reshape(-1, 2 * d)[1:, d:]
            return system, settle_with_rates(system, t, y[2 * d:].copy(),
                                              before.reshape(-1, 2 * d)[1:, d:], jerks)
        return self, y

    def slack_monitor(self) -> FloatArray:
        """A new run's slack monitor: it stops the run at the first slack instant with
        ``multilink.slack = "fail"``."""
        return slack_events.new_monitor(self.case.multilink.slack == "fail")

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """A slack element with ``multilink.slack = "fail"``, or ``""``."""
        if self.case.multilink.slack == "continue":
            return ""  # slack elements carry no tension; the summary reports them
        strain = outputs["min_strain"]
        i = int(np.argmin(strain))
        if strain[i] < 0.0:
            return (f"an element went slack (strain {strain[i]:.3g}) at t = {t[i]:.4g} s; "
                    "multilink.slack = \"fail\" stops here (\"continue\" flies through)")
        return ""
