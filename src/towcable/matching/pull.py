"""The matched pull: what a simple model's link does not carry of the cable's pull on the
tow aircraft (docs/aircraft.md).

A simple model lumps the cable's drag at the payload to match the tip, not the pull on
the aircraft: ``single`` carries none of the cable's own drag, and ``improved`` and
``calibrated`` carry all of it at the payload, where a reel-out's radial speed changes it
(the real cable slides along itself, which its cross-flow drag does not see).  So a
simple model with the aircraft pulls it with

* the payload's own tension along the link: the payload's radial equation with the
  payload's drag alone, ``S_p = D |v| (sin(theta) v_x + cos(theta) v_y) + M (g
  cos(theta) + u1 sin(theta) - lddot + l thetadot^2)``, ``M = m_p + mu l`` (the link's
  mass, weight and inertia, and the reel's);
* plus the rest of the cable's pull as it is at rest, the matched pull
  ``dP(V, L) = P_cable(V, L) - S_p(V, L) (sin(theta_E), cos(theta_E))`` at the current
  airspeed and deployed length (behind and down): ``P_cable`` from the multi-link statics
  (:func:`towcable.statics.trim.cable_pull`), ``theta_E`` the model's own steady angle
  with its p1E and p2 (fixed for ``improved``, the schedule's for ``calibrated``, none for
  ``single``), ``S_p = D V^2 sin(theta_E) + M g cos(theta_E)`` there.

So at every steady tow the model pulls the aircraft exactly as the cable does, and in a
maneuver the payload's tension adds the transient.  The cable's own shape follows the
aircraft's slow speed changes quasi-statically: its swing takes tens of seconds, the
aircraft's speed minutes.

``dP`` is sampled on a speed x length grid (:data:`SPEED_POINTS` x :data:`LENGTH_POINTS`,
:func:`correction_grid`) and fitted by a polynomial of degree :data:`DEGREE` in each of
the scaled speed and length, through the case's own steady tow (weighted 1e4): plain
arithmetic that numbers, complex steps and CasADi symbols share
(:meth:`PullCorrection.__call__`).  The fit's largest error on the grid is kept.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError, OperatingPointError
from towcable.kernels import single_link as sl
from towcable.statics.equilibria import multi_link_equilibrium
from towcable.statics.trim import cable_pull
from towcable.statics.trim import payload_pull as payload_tension_pull

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

FloatArray = NDArray[np.float64]
#: The fit's degree in speed and in length.
DEGREE = 5
#: Grid points in speed and in length.
SPEED_POINTS, LENGTH_POINTS = 10, 9


@dataclass(frozen=True)
class PullCorrection:
    """``dP(V, L)`` (behind, down) [N] over ``speeds`` x ``lengths`` [m/s, m] (module
    docstring); extrapolated outside them."""

    model: str
    speeds: tuple[float, float]
    lengths: tuple[float, float]
    behind: FloatArray  # (DEGREE + 1, DEGREE + 1) coefficients on scaled speed, length
    down: FloatArray
    #: the fit's largest error on its grid [N], behind and down
    fit_error: tuple[float, float]
    #: the largest |dP| on the grid [N], behind and down
    largest: tuple[float, float]

    def __call__(self, speed: Any, length: Any) -> tuple[Any, Any]:
        """``(dP_behind, dP_down)`` [N] at airspeed ``speed`` [m/s] and deployed ``length``
        [m] (floats, complex numbers or CasADi symbols)."""
        s = _scaled(speed, self.speeds)
        q = _scaled(length, self.lengths)
        return _poly2(self.behind, s, q), _poly2(self.down, s, q)


def _scaled(value: Any, span: tuple[float, float]) -> Any:
    return (value - 0.5 * (span[0] + span[1])) / (0.5 * (span[1] - span[0]))


def _poly2(c: FloatArray, s: Any, q: Any) -> Any:
    """``sum c[i, j] s^i q^j`` by Horner's rule in both variables."""
    total: Any = 0.0
    for i in range(c.shape[0] - 1, -1, -1):
        inner: Any = 0.0
        for j in range(c.shape[1] - 1, -1, -1):
            inner = inner * q + float(c[i, j])
        total = total * s + inner
    return total


def payload_pull(case: Case, speed: float, length: float, p1e: float, p2: float
                 ) -> tuple[float, float]:
    """The payload's steady tension along the link ``(behind, down)`` [N] at ``speed``
    [m/s] with ``length`` [m] deployed and the model's ``p1e`` and ``p2`` (module
    docstring; :func:`towcable.statics.trim.payload_pull` at the model's ``theta_E``)."""
    g, mp, mu = case.environment.gravity, case.payload.mass, case.lumped_mass_per_length
    drag = CableConstants.from_params(case).payload_drag  # 0.5 rho A C_d
    model_length = length * (1.0 + p2)
    theta = sl.equilibrium_angle(speed, model_length, g, drag * (1.0 + p1e), mp, mu)
    return payload_tension_pull(case, speed, theta, model_length)


def correction_grid(case: Case) -> tuple[tuple[float, float], tuple[float, float]]:
    """The speeds and lengths the correction is fitted over: 0.6-1.5 x the tow speed and
    0.5-2 x the cable length, widened to the plan's bounds and the maneuver's range."""
    profile = case.profile()
    bounds = case.plan.bounds
    v, big_l = case.tow.speed, case.cable.length
    speeds = (min(0.6 * v, bounds.speed[0]), max(1.5 * v, bounds.speed[1]))
    lengths = (min(0.5 * big_l, bounds.cable_length[0], profile.minimum("length")[0]),
               max(2.0 * big_l, bounds.cable_length[1], profile.maximum("length")[0]))
    return speeds, lengths


def pull_correction(case: Case, model: str, calibration: Calibration | None = None
                    ) -> PullCorrection:
    """The matched pull of ``model`` (``single``, ``improved``, or ``improved`` with a
    ``calibration``: the calibrated model) on ``case``'s grid (:func:`correction_grid`).

    Raises
    ------
    InputError
        For another model, or a circle case (the matched pull is the straight tow's).
    """
    if model not in ("single", "improved"):
        raise InputError(f"model = {model!r}: the matched pull is a simple model's "
                         "(single, improved, calibrated)")
    if case.spatial:
        raise InputError("the matched pull is the straight tow's: a circle or wind case "
                         "pulls the aircraft with the link alone")
    return _fitted(case, model, calibration)


@functools.lru_cache(maxsize=32)
def _cable_grid(case: Case) -> FloatArray:
    """Rows ``(V, L, P_behind, P_down)`` of the cable's steady pull on the grid, the
    case's own steady tow first (the costly part: one multi-link statics a point)."""
    speeds, lengths = correction_grid(case)
    v_grid = np.linspace(*speeds, SPEED_POINTS)
    l_grid = np.linspace(*lengths, LENGTH_POINTS)
    rows = []
    for big_l, v in [(case.cable.length, case.tow.speed)] + [(a, b) for a in l_grid
                                                             for b in v_grid]:
        at = case.updated({"cable": {"length": float(big_l)}})
        rows.append((v, big_l, *cable_pull(at, multi_link_equilibrium(at, float(v)))))
    return np.array(rows)


def _fitted(case: Case, model: str, calibration: Calibration | None) -> PullCorrection:
    from towcable.matching import plane as matching

    speeds, lengths = correction_grid(case)
    if calibration is None and model == "improved":
        point = matching.match_equilibrium(case)
        fixed: tuple[float, float] | None = (point.p1e, point.p2)
    else:
        fixed = (0.0, 0.0) if calibration is None else None
    data = _cable_grid(case).copy()
    for row in data:
        v, big_l = float(row[0]), float(row[1])
        if fixed is None:
            assert calibration is not None
            p1e = float(calibration.schedule.p1e_at(v, big_l))
            p2 = float(calibration.schedule.p2_at(v, big_l))
        else:
            p1e, p2 = fixed
        link = payload_pull(case, v, big_l, p1e, p2)
        row[2:] -= link
    fits, errors = _fit(_scaled(data[:, 0], speeds), _scaled(data[:, 1], lengths), DEGREE,
                        DEGREE, data[:, 2:])
    name = "calibrated" if calibration is not None else model
    return PullCorrection(name, speeds, lengths, fits[0], fits[1],
                          (errors[0], errors[1]),
                          (float(np.max(np.abs(data[:, 2]))),
                           float(np.max(np.abs(data[:, 3])))))


@dataclass(frozen=True)
class TurnPullCorrection:
    """A pendulum's matched pull in a turn: ``dP(V, L) = P_cable - P_link`` (behind, down,
    outward) [N] at the steady orbits of the case's circle (on a scheduled turn, the
    straight tow's), added to the link's whole tension (docs/aircraft.md); fitted as
    :class:`PullCorrection` is, in speed and (when the maneuver pays out) length."""

    model: str
    speeds: tuple[float, float]
    lengths: tuple[float, float]
    coefficients: FloatArray  # (3, speed degree + 1, length degree + 1)
    #: the fit's largest error on its grid [N], behind, down and outward
    fit_error: tuple[float, float, float]

    def __call__(self, speed: Any, length: Any) -> tuple[Any, Any, Any]:
        """``(dP_behind, dP_down, dP_outward)`` [N] at ``speed`` [m/s] and ``length`` [m]."""
        s = _scaled(speed, self.speeds)
        q = _scaled(length, self.lengths) if self.lengths[1] > self.lengths[0] else 0.0
        b, d, o = (_poly2(c, s, q) for c in self.coefficients)
        return b, d, o


def turn_pull_correction(case: Case, pendulum: Any) -> TurnPullCorrection:
    """The matched pull of the spherical pendulum ``pendulum`` (its parameters on
    ``case``) in the case's turn, over 0.6-1.5 x the tow speed and the lengths the
    maneuver pays out to (module docstring of :class:`TurnPullCorrection`; cached per
    case and parameters)."""
    return _turn_fit(case, pendulum.parameters, pendulum.name)


@functools.lru_cache(maxsize=32)
def _turn_fit(case: Case, parameters: Any, name: str) -> TurnPullCorrection:
    """:func:`turn_pull_correction`'s fit (the costly part: two orbits a grid point)."""
    from towcable.statics.orbit import orbit_equilibrium, straight_orbit
    from towcable.statics.trim import orbit_pull
    from towcable.systems.pendulum_3d import SphericalPendulumSystem, pendulum_orbit

    speeds = (0.6 * case.tow.speed, 1.5 * case.tow.speed)
    longest = max(case.cable.length, case.profile().maximum("length")[0])
    lengths = (case.cable.length, longest)
    l_grid = np.linspace(*lengths, 5) if longest > case.cable.length else lengths[:1]
    rows = []
    for big_l, v in [(case.cable.length, case.tow.speed)] + [
            (a, b) for a in l_grid for b in np.linspace(*speeds, SPEED_POINTS)]:
        at = case.updated({"tow": {"speed": float(v)}, "cable": {"length": float(big_l)}})
        try:
            cable = orbit_equilibrium(at) if at.tow.circling else straight_orbit(at)
            link = pendulum_orbit(SphericalPendulumSystem(at, parameters, name=name))
        except (OperatingPointError, ValueError):
            continue  # no steady orbit at this point of the grid
        rows.append((v, big_l, *np.subtract(orbit_pull(at, cable), orbit_pull(at, link))))
    data = np.array(rows)
    q = _scaled(data[:, 1], lengths) if len(l_grid) > 1 else np.zeros(len(rows))
    fits, errors = _fit(_scaled(data[:, 0], speeds), q, min(DEGREE, SPEED_POINTS - 1),
                        3 if len(l_grid) > 1 else 0, data[:, 2:])
    return TurnPullCorrection(name, speeds, lengths, np.array(fits),
                              (errors[0], errors[1], errors[2]))


def _fit(s: FloatArray, q: FloatArray, degree_s: int, degree_q: int, values: FloatArray
         ) -> tuple[list[FloatArray], list[float]]:
    """Least-squares polynomials of ``degree_s`` in the scaled speed ``s`` and ``degree_q``
    in the scaled length ``q``, one per column of ``values``, through the first row
    (the case's own steady state, weighted 1e4); their coefficients and largest errors."""
    basis = np.stack([s ** i * q ** j for i in range(degree_s + 1)
                      for j in range(degree_q + 1)], axis=1)
    weight = np.ones(s.size)
    weight[0] = 1e4
    fits, errors = [], []
    for column in values.T:
        coeffs = np.linalg.lstsq(basis * weight[:, None], column * weight, rcond=None)[0]
        fits.append(np.asarray(coeffs.reshape(degree_s + 1, degree_q + 1), dtype=np.float64))
        errors.append(float(np.max(np.abs(basis @ coeffs - column))))
    return fits, errors
