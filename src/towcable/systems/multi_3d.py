"""The 3-D lumped-mass cable of a case, flown along the case's path through its wind.

The same compiled integrators as the plane cable (ESDIRK 4(3) by default,
:mod:`towcable.kernels.esdirk`, or TR-BDF2, :mod:`towcable.kernels.multi_link_solver`;
6 x 6 blocks), the same reel re-meshing
(:class:`towcable.systems.multi.MultiLinkSystem`, in three dimensions) and the same
breakpoint handling; the right-hand side is
:func:`towcable.kernels.multi_link_3d.rhs_3d` in the heading frame.  A run starts at the
case's steady state: the exact steady orbit on a circle
(:mod:`towcable.statics.orbit`), else the plane statics at the initial airspeed, laid in
the heading frame.

Outputs add, to the plane model's, ``tip_lateral`` (positive to the right of the flight
direction) and its rates, the turn rate and heading, and ground-frame positions: the
aircraft's (``aircraft_east``, ``aircraft_north``; altitude 0) and the payload's
(``payload_east``, ``payload_north``, ``payload_up``), which include the drift of the air
mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.errors import InputError
from towcable.case.path import HeldInputs, SpatialProfile, flight_profile
from towcable.kernels import multi_link_3d as ml3
from towcable.kernels import multi_link_solver as solver
from towcable.statics.orbit import orbit_equilibrium
from towcable.systems.multi import MultiLinkSystem

FloatArray = NDArray[np.float64]

#: Outputs a 3-D run adds to :data:`towcable.systems.COMMON_OUTPUTS`, with units.
SPATIAL_OUTPUTS = {
    "tip_lateral": "m",
    "tip_lateral_rate": "m/s",
    "tip_lateral_acceleration": "m/s^2",
    "turn_rate": "rad/s",
    "heading": "rad",
    "aircraft_east": "m",
    "aircraft_north": "m",
    "payload_east": "m",
    "payload_north": "m",
    "payload_up": "m",
}


@dataclass(frozen=True)
class SpatialMultiLinkSystem(HeldInputs, MultiLinkSystem):
    """The lumped-mass cable in 3-D; see the module docstring."""

    dims: ClassVar[int] = 3

    def _input_profile(self) -> SpatialProfile:
        return flight_profile(self.case)

    @property
    def spatial_profile(self) -> SpatialProfile:
        """The case's path and wind over time."""
        assert isinstance(self.profile, SpatialProfile)
        return self.profile

    def initial_state(self) -> FloatArray:
        """The steady orbit or straight tow at the start."""
        if self.case.tow.circling:
            if self.elements != self.case.cable.elements or self.profile.reel_rate(0.0) != 0:
                raise InputError("a circle starts from its steady orbit: the mesh must be "
                                 "the case's")
            return orbit_equilibrium(self.case).state()
        plane = self.static_shape(0.0)
        y = np.zeros(6 * self.elements)
        y[0::6] = plane.node_x[1:]
        y[2::6] = plane.node_z[1:]
        return y

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt`` of the 3-D cable at ``t``."""
        coef, lefts = self.chunk_inputs(t, t)
        lengths = self._lengths.copy()
        return solver.evaluate(t, np.ascontiguousarray(y, dtype=float), coef, lefts,
                               lengths, self._sum_below, self._args)

    def node_states(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """Every node (aircraft first) behind, to the right of and below the aircraft, and
        their rates [m, m/s], ``(n + 1, n_t)``; element tensions [N], ``(n, n_t)``."""
        zeros = np.zeros((1, *y.shape[1:]))
        tension = np.empty((self.elements, y.shape[1]))
        for k in range(y.shape[1]):
            lengths = self.unstrained(float(t[k]))
            rate = float(self.profile.reel_rate(float(t[k])))
            tension[:, k], _ = ml3.element_tensions_3d(
                np.ascontiguousarray(y[:, k]), lengths, rate, self.constants.axial_stiffness,
                self.constants.damping)

        def rows(i: int) -> FloatArray:
            return np.vstack([zeros, -y[i::6]])

        return {"behind": rows(0), "right": rows(1), "below": rows(2),
                "behind_rate": rows(3), "right_rate": rows(4), "below_rate": rows(5),
                "tension": tension}

    def outputs(self, t: FloatArray, y: FloatArray, extra: FloatArray | None = None
                ) -> dict[str, FloatArray]:
        """The plane outputs in 3-D plus :data:`SPATIAL_OUTPUTS`, at samples ``t`` of one
        segment (``extra`` is for the plane cable's one-call run, which 3-D has not)."""
        if extra is not None:
            raise InputError("the 3-D cable has no one-call run: outputs take no extra")
        n = self.elements
        k = 6 * (n - 1)
        coef, lefts = self.chunk_inputs(float(t[0]), float(t[-1]))
        extra = solver.sample_outputs(
            np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(y.T), coef, lefts,
            self._lengths.copy(), self._sum_below, self._args,
            self.constants.axial_stiffness, self.constants.damping)
        behind, right, below = -y[k], -y[k + 1], -y[k + 2]

        def ev(row: int, nu: int = 0) -> FloatArray:
            c = np.polyder(coef[row], nu) if nu else coef[row]
            return np.polyval(c, t - lefts[row])

        profile = self.spatial_profile
        heading = ev(5)
        air_east, air_north = profile.air_track(t)
        drift_e, drift_n = profile.drift(t)
        east, north = air_east + drift_e, air_north + drift_n
        cos, sin = np.cos(heading), np.sin(heading)
        fwd, left = y[k], y[k + 1]
        return {
            **self._cable_state_outputs(t, y, air_east, air_north, heading, y[k], y[k + 1],
                                        y[k + 2]),
            "tip_behind": behind,
            "tip_below": below,
            "tip_lateral": right,
            "tip_behind_rate": -y[k + 3],
            "tip_lateral_rate": -y[k + 4],
            "tip_below_rate": -y[k + 5],
            "tip_behind_acceleration": -extra[0],
            "tip_lateral_acceleration": -extra[1],
            "tip_below_acceleration": -extra[2],
            "theta": np.arctan2(behind, below),
            "chord_length": np.sqrt(behind**2 + right**2 + below**2),
            "speed": ev(0),
            "aircraft_acceleration": ev(1),
            "cable_length": ev(2),
            "reel_acceleration": ev(3, 1),
            "turn_rate": ev(4),
            "heading": heading,
            "aircraft_east": east,
            "aircraft_north": north,
            "payload_east": east + cos * fwd - sin * left,
            "payload_north": north + sin * fwd + cos * left,
            "payload_up": y[k + 2],
            "top_tension": extra[3],
            "min_strain": extra[4],
            "elements": np.full(t.shape[0], float(n)),
        }

    def max_step(self) -> float:
        """No step limit: the integrators are implicit."""
        return math.inf

    def next_rebuild(self, t: float) -> float:
        """The next re-mesh, or the next jump of the turn rate (:meth:`rebuild`)."""
        times, _ = self.spatial_profile.turn_rate_jumps()
        later = times[times > t + 1e-9]
        return min(super().next_rebuild(t), float(later[0]) if later.size else math.inf)

    def rebuild(self, t: float, y: FloatArray) -> tuple[MultiLinkSystem, FloatArray]:
        """At a jump of the turn rate, velocities relative to the heading frame jump by
        ``-(delta omega) e_z x r`` (the cable's inertial velocities are continuous); at a
        re-mesh time, the plane model's split or merge in 3-D."""
        times, jumps = self.spatial_profile.turn_rate_jumps()
        hit = np.flatnonzero(np.abs(times - t) <= 1e-9 * max(1.0, t))
        if hit.size:
            y = self.turn_jump(y, float(jumps[hit[0]]))
        return super().rebuild(t, y)

    def turn_jump(self, y: FloatArray, jump: float) -> FloatArray:
        """The state after the turn rate jumps by ``jump`` [rad/s]: velocities relative to
        the heading frame change by ``-(jump) e_z x r``."""
        y = np.array(y, dtype=float)
        y[3::6] += jump * y[1::6]
        y[4::6] -= jump * y[0::6]
        return y
