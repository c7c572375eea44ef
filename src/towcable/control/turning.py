"""Linear models of a steady circular orbit, in the frame turning with the aircraft.

In the heading frame of :mod:`towcable.kernels.multi_link_3d` (x forward, y left, z up,
turning at ``omega = V / R``) a steady orbit is a rest point, so each 3-D model
linearises about it as the plane models do about the straight tow
(:mod:`towcable.control.linearize`):

* ``multi``: the 3-D cable, states ``(x, y, z, vx, vy, vz)`` of nodes 1..n, then speed,
  deployed length and reel rate (6 n + 3); derivatives by complex step of the numpy
  right-hand side (:func:`towcable.kernels.multi_link_numpy.rhs_3d`, which the tests hold
  to the compiled kernel), exact to round-off;
* ``single`` and ``improved``: the spherical pendulum (the turn-matched one for
  ``improved``, :mod:`towcable.matching.orbit`), states speed, theta, theta_rate, phi,
  phi_rate, deployed length and reel rate; central differences of the compiled kernel
  (step 1e-6 of each state's scale, relative error about 1e-10).

Inputs are ``aircraft_acceleration`` and ``reel_acceleration`` [m/s^2] as on the plane,
and ``turn_rate`` [rad/s] (positive left), a change of the turn rate at constant airspeed.
What the aircraft holds while its speed changes is ``hold``: ``"radius"`` (the default,
and what a circle case's path does in ``simulate`` and ``fidelity``: ``omega = V / R``,
so a speed change ``dV`` turns ``dV / R`` faster) or ``"turn_rate"`` (what the
orbit-holding controller does: it commands the turn rate, so the radius follows the
speed).  The turn rate's derivative enters the
frame's Euler term ``-Omegadot x r``; so that a step of turn rate is a step and not an
impulse, the states are ``z = x - E domega`` with ``E = df/d(omegadot)`` (only rates
move: the node velocities are then relative to the frame turning at the orbit's rate),
which gives ``B = B_x + A E`` and ``D = C E + dy/domega`` (zero unless a turn
calibration's link length follows the turn rate: the outputs are positions).
Outputs: ``tip_behind``, ``tip_below``, ``cable_length`` and ``tip_lateral`` [m]
(positive to the right), and ``top_tension`` [N] (the top element's for the cable; the
link's from the tip's radial equation for the pendulum, with a turn calibration's
schedule rates left out of the link's length acceleration).  Gusts ``gust_u``,
``gust_v``, ``gust_w`` (forward, right, up) enter as on the plane
(:class:`~towcable.control.linear_model.Disturbance`): a wave frozen in the air mass
along the track, each node meeting it its forward offset over the airspeed earlier
(the track's curvature over the cable's length left out).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.constants import CableConstants
from towcable.case.errors import InputError, OperatingPointError
from towcable.case.wind import initial_wind_up
from towcable.control.linear_model import (
    Disturbance,
    LinearModel,
    OperatingPoint,
    central_jacobian,
    complex_step_jacobian,
    gust_entry,
)
from towcable.kernels import multi_link_numpy
from towcable.kernels import spherical_pendulum as sp
from towcable.statics.orbit import OrbitEquilibrium, orbit_equilibrium, straight_orbit

FloatArray = NDArray[np.float64]

TURN_INPUTS = ("aircraft_acceleration", "reel_acceleration", "turn_rate")
TURN_OUTPUTS = ("tip_behind", "tip_below", "cable_length", "tip_lateral", "top_tension")
#: The orbit's gust inputs (forward, right, up), the columns of a gust.
TURN_GUST_INPUTS = ("gust_u", "gust_v", "gust_w")
#: What an input holds while it acts: ``radius`` (a circle case's own path: the turn
#: rate follows the airspeed, ``omega = V / R``, as ``simulate`` flies it) or
#: ``turn_rate`` (the turn rate is held unless commanded, as a controller commanding it
#: flies).
HOLDS = ("radius", "turn_rate")
#: The states that only integrate inputs (zero eigenvalues whatever the orbit): left
#: out of a stability verdict, which is about the cable at fixed speed, length and turn.
INPUT_STATES = ("speed", "cable_length", "reel_rate")
FD_STEP = 1e-6


def linearize_orbit(case: Case, model: str = "multi", speed: float | None = None,
                    cable_length: float | None = None, branch: int = 0,
                    orbit: OrbitEquilibrium | None = None,
                    parameters: Any = None, hold: str = "radius", gusts: bool = True
                    ) -> LinearModel:
    """The turning-frame linear model of ``model`` about the case's steady orbit.

    Parameters
    ----------
    case : Case
        A circle case (``tow.path = "circle"``, ``tow.turn_radius``).
    model : str
        ``multi``, ``single``, ``improved`` or, with ``parameters``, any name of a
        pendulum (``calibrated``: a turn calibration's).
    speed, cable_length : float, optional
        Airspeed [m/s] and deployed length [m] (default: the case's).
    branch : int
        Which cable orbit (``multi``), as :func:`~towcable.statics.orbit.orbit_equilibrium`.
    orbit : OrbitEquilibrium, optional
        The cable's orbit, already solved (``multi``; overrides ``branch``).
    parameters : PendulumParameters, optional
        The pendulum's parameters in place of ``model``'s own (a turn calibration's).
    hold : {"radius", "turn_rate"}
        What the aircraft holds while its speed changes (module docstring).
    gusts : bool
        Whether to work out the gusts' entry (``disturbance``; a stability verdict,
        which needs only ``A``, skips it).

    Raises
    ------
    OperatingPointError
        No such orbit, or the orbit found is not a rest point of the linearised field.
    """
    if not case.tow.circling:
        raise InputError("a turning-frame linearisation needs tow.path = \"circle\"")
    if hold not in HOLDS:
        raise InputError(f"hold = {hold!r}: must be one of {', '.join(HOLDS)}")
    at = case
    changes: dict[str, Any] = {}
    if speed is not None:
        changes["tow"] = {"speed": float(speed)}
    if cable_length is not None:
        changes["cable"] = {"length": float(cable_length)}
    if changes:
        at = case.updated(changes)
    pieces, eq, _ = orbit_pieces(at, model, branch, orbit, parameters)
    jacobian: Any = complex_step_jacobian if model == "multi" else central_jacobian
    output_turn = pieces.output_turn
    field_, output, tension, x0, names = (pieces.field, pieces.positions, pieces.tension,
                                          pieces.x0, pieces.states)
    u0 = np.zeros(4)
    no_gust = np.zeros((pieces.forward.size, 3))

    def outputs(x: Any, v: Any, gust: Any = no_gust) -> Any:
        return np.concatenate([output(x), [tension(x, v, gust)]])

    a = jacobian(lambda x: field_(x, u0.astype(x.dtype)), x0)
    bu = jacobian(lambda v: field_(x0.astype(v.dtype), v), u0)
    c = jacobian(lambda x: outputs(x, u0.astype(x.dtype)), x0)
    du = jacobian(lambda v: outputs(x0.astype(v.dtype), v), u0)
    speed_index = names.index("speed")
    if hold == "radius":  # omega = V / R: the speed turns the frame, u1 / R its rate
        a[:, speed_index] += bu[:, 2] / eq.turn_radius
        bu[:, 0] += bu[:, 3] / eq.turn_radius
        c[:, speed_index] += du[:, 2] / eq.turn_radius
        du[:, 0] += du[:, 3] / eq.turn_radius
    euler = bu[:, 3]
    b = bu[:, :3].copy()
    b[:, 2] += a @ euler
    d = du[:, :3].copy()
    d[:, 2] += c @ euler
    if output_turn is not None:  # a turn calibration's link follows the turn rate at once
        d[:len(TURN_OUTPUTS) - 1, 2] += output_turn(x0)
        if hold == "radius":
            c[:len(TURN_OUTPUTS) - 1, speed_index] += output_turn(x0) / eq.turn_radius
    residual = float(np.max(np.abs(np.real(field_(x0, u0)))))
    floor = 64 * np.finfo(float).eps * np.abs(a).max() * max(np.abs(x0).max(), 1.0)
    if not residual < max(1e-6, floor):
        raise OperatingPointError(f"the steady orbit of {model} at R = {eq.turn_radius:g} m "
                                  f"is not a rest point (residual {residual:.3g})")
    forward, left, up = pieces.forward, pieces.left, pieces.up
    disturbance = None
    if gusts:
        bg, dg = gust_entry(lambda x, g: field_(x, u0.astype(x.dtype), g),
                            lambda x, g: outputs(x, u0.astype(x.dtype), g), x0,
                            forward.size, (0, 1, 2), jacobian)
        disturbance = Disturbance(TURN_GUST_INPUTS, bg, dg, forward, up, left, eq.speed)
    point = OperatingPoint(eq.speed, at.cable.length, x0, _chord_angle(eq), eq.tip_behind,
                           eq.payload_depth, eq.top_tension)
    return LinearModel(model, a, b, c, d, names, TURN_INPUTS, TURN_OUTPUTS, point, field_,
                       output, frame="turning", turn_radius=eq.turn_radius, orbit=eq,
                       turn_shift=euler, disturbance=disturbance)


def orbit_pieces(case: Case, model: str = "multi", branch: int = 0,
                 orbit: OrbitEquilibrium | None = None, parameters: Any = None
                 ) -> tuple[OrbitPieces, OrbitEquilibrium, Any]:
    """``(pieces, orbit, pendulum)``: what ``model``'s turning-frame model is made of about
    the case's steady orbit (arguments as :func:`linearize_orbit`; off a circle, the
    straight tow, an orbit of infinite radius), its orbit, and its spherical pendulum
    system (None for ``multi``).

    Raises
    ------
    InputError
        An unknown model.
    OperatingPointError
        No such orbit.
    """
    if model == "multi":
        if orbit is not None:
            eq = orbit
        else:
            eq = (orbit_equilibrium(case, branch=branch) if case.tow.circling
                  else straight_orbit(case))
        return _multi(case, eq), eq, None
    if model in ("single", "improved") or parameters is not None:
        from towcable.matching.orbit import simple_system
        from towcable.systems.pendulum_3d import SphericalPendulumSystem, pendulum_orbit

        system: Any = (simple_system(case, model) if parameters is None
                       else SphericalPendulumSystem(case, parameters, name=model))
        eq = pendulum_orbit(system)
        return _pendulum(case, system, eq), eq, system
    raise InputError(f"model = {model!r}: must be one of single, improved, multi")


def _chord_angle(eq: OrbitEquilibrium) -> float:
    """The chord's angle from the downward vertical [rad]."""
    p = eq.payload
    return math.atan2(math.hypot(float(p[0]), float(p[1])), -float(p[2]))


@dataclass(frozen=True)
class OrbitPieces:
    """What one model's linearisation about its orbit is made of (each builder gives
    one); the turning frame's counterpart of the plane's
    :class:`~towcable.control.linearize.ModelPieces`."""

    field: Callable[..., Any]  # f(x, v, gust=None) [state rates]
    positions: Callable[..., Any]  # (tip_behind, tip_below, cable_length, tip_lateral)(x)
    tension: Callable[[Any, Any, Any], Any]  # top tension T(x, v, gust) [N]
    x0: FloatArray
    states: tuple[str, ...]
    forward: FloatArray  # the gust points, the aircraft first, payload last [m]
    left: FloatArray
    up: FloatArray
    #: d(outputs)/d(turn rate) at a state (a turn calibration's link follows the turn
    #: rate at once); None: the outputs do not depend on it (the cable's)
    output_turn: Callable[[FloatArray], FloatArray] | None = None


def _multi(case: Case, eq: OrbitEquilibrium) -> OrbitPieces:
    """The :class:`OrbitPieces` of the 3-D cable about its orbit."""
    n = case.cable.elements
    constants = CableConstants.from_params(case)
    args = constants.kernel_args()
    below = np.asarray(eq.unstrained[1:], dtype=float)
    omega0 = eq.turn_rate
    wind_up = initial_wind_up(case.environment.wind)

    def unstrained(big_l: Any) -> Any:
        return np.concatenate([[big_l - below.sum()], below.astype(np.result_type(big_l))])

    def f(x: Any, v: Any, gust: Any = None) -> Any:
        y = x[:6 * n]
        big_u, big_l, big_ld = x[6 * n], x[6 * n + 1], x[6 * n + 2]
        rates = multi_link_numpy.rhs_3d(y, unstrained(big_l), big_ld, big_u, v[0],
                                        omega0 + v[2], v[3], 0.0, 0.0, wind_up, *args,
                                        gusts=gust)
        return np.concatenate([rates, [v[0], big_ld, v[1]]])

    def tension(x: Any, v: Any, gust: Any) -> Any:
        return multi_link_numpy.top_tension(x, unstrained(x[6 * n + 1]), x[6 * n + 2],
                                            constants.axial_stiffness, constants.damping, 3)

    def y_out(x: Any) -> Any:
        i = 6 * (n - 1)
        return np.array([-x[i], -x[i + 2], x[6 * n + 1], -x[i + 1]])

    x0 = np.concatenate([eq.state(), [eq.speed, case.cable.length, 0.0]])
    nodes = (f"node{j}_{c}" for j in range(1, n + 1)
             for c in ("x", "y", "z", "vx", "vy", "vz"))
    points = [np.concatenate([[0.0], x0[k:6 * n:6]]) for k in range(3)]
    return OrbitPieces(f, y_out, tension, x0, (*nodes, *INPUT_STATES), points[0], points[1],
                       points[2])


def _pendulum(case: Case, system: Any, eq: OrbitEquilibrium) -> OrbitPieces:
    """The :class:`OrbitPieces` of the spherical pendulum, with the outputs' derivative
    with respect to the turn rate (a turn calibration's link follows it)."""
    from towcable.systems.pendulum_3d import kernel_constants

    (payload_mass, mass_per_length, drag, gravity, p1, gain, p2, turn_fraction,
     swing_fraction, schedule, reference) = kernel_constants(case, system.parameters)
    omega0 = eq.turn_rate
    wind_up = initial_wind_up(case.environment.wind)

    def accelerations(x: Any, v: Any, gust: Any) -> tuple[Any, ...]:
        big_u, th, thd, ph, phd, big_l, big_ld = (float(a) for a in x)
        g = (0.0, 0.0, 0.0) if gust is None else (float(gust[-1, 0]), -float(gust[-1, 1]),
                                                   float(gust[-1, 2]))
        q = np.array([th, thd, ph, phd])
        return sp.tip_accelerations(q, big_u, float(v[0]), big_l, big_ld,
                                    omega0 + float(v[2]), float(v[3]), 0.0, 0.0, wind_up,
                                    payload_mass, mass_per_length, drag, gravity, p1, gain,
                                    p2, turn_fraction, swing_fraction, schedule, reference,
                                    *g)

    def f(x: Any, v: Any, gust: Any = None) -> Any:
        thdd, phdd, _, _, _, _ = accelerations(x, v, gust)
        return np.array([float(v[0]), float(x[2]), thdd, float(x[4]), phdd, float(x[6]),
                         float(v[1])])

    def tension(x: Any, v: Any, gust: Any) -> Any:
        # T = M (e . A - lddot + l |e'|^2), e the unit vector to the tip, A the specific
        # force without the link; lddot = (l / L) u2 (a schedule's rates left out)
        _, _, ax, ay, az, length = accelerations(x, v, gust)
        th, thd, ph, phd, big_l = (float(x[k]) for k in (1, 2, 3, 4, 5))
        ux, uy, uz = sp.direction(th, ph)
        lddot = length / big_l * float(v[1])
        swing = thd * thd * math.cos(ph) ** 2 + phd * phd
        mass = payload_mass + mass_per_length * length
        return mass * (ux * ax + uy * ay + uz * az - lddot + length * swing)

    def y_out(x: Any, turn: float = 0.0) -> Any:
        length = float(system.link(float(x[0]), 0.0, float(x[5]), float(x[6]),
                                   omega0 + turn, 0.0)[3])
        ux, uy, uz = sp.direction(float(x[1]), float(x[3]))
        return np.array([-length * ux, -length * uz, float(x[5]), -length * uy])

    def y_turn(x: FloatArray) -> FloatArray:  # d(outputs)/d(turn rate) at the state
        h = FD_STEP * max(abs(omega0), 1e-3)
        return np.asarray((y_out(x, h) - y_out(x, -h)) / (2.0 * h))

    p = eq.payload
    length = float(np.linalg.norm(p))
    theta = math.atan2(-float(p[0]), -float(p[2]))
    phi = math.asin(max(-1.0, min(1.0, float(p[1]) / length)))
    x0 = np.array([eq.speed, theta, 0.0, phi, 0.0, case.cable.length, 0.0])
    names = ("speed", "theta", "theta_rate", "phi", "phi_rate", "cable_length", "reel_rate")
    tip = [np.array([float(p[k])]) for k in range(3)]
    return OrbitPieces(f, y_out, tension, x0, names, tip[0], tip[1], tip[2],
                       output_turn=y_turn)
