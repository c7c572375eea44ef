"""The tow aircraft flown as a plant on a straight tow (``towcable simulate`` with
``[aircraft]``, docs/aircraft.md).

The aircraft's speed follows its momentum balance on the model's own cable
(:class:`~towcable.control.aircraft_plant.AircraftDynamics`), and its thrust follows the
command through the engine's lag.  The command is

* ``autopilot = "speed"`` (the default): a speed hold that flies the maneuver's speed
  schedule, ``T_c = T_trim + m a_ref + K_p (V_ref - V) + K_i z`` with ``z' = V_ref - V``
  (held while the command is clipped), ``K_p = 2 omega m`` and ``K_i = omega^2 m``,
  ``omega`` the ``speed_hold_bandwidth``: a critically damped speed loop on the aircraft's
  mass;
* ``autopilot = "none"``: the trimmed thrust plus ``[maneuver] thrust``.

Either is clipped to ``aircraft.thrust``.  The model's equations are its linearisation's
(:mod:`towcable.control.linearize`: eq. 4 for a link, the complex-safe cable for
``multi``, the schedule for ``calibrated``), integrated by scipy (LSODA): exact, and
slower than the compiled kernels.  Still air; straight tows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.case.maneuver import as_ppoly
from towcable.case.piecewise import Piecewise
from towcable.case.profile import InputProfile
from towcable.control.aircraft_plant import AircraftDynamics
from towcable.control.autopilot import check_thrust_schedule, thrust_command
from towcable.matching.pull import pull_correction
from towcable.systems import SystemBase

FloatArray = NDArray[np.float64]
#: The cable's top element may shrink by this fraction of an element (no re-meshing).
SHRINK = 0.9
#: The plant's outputs at each sample (SI).
OUTPUTS = ("tip_behind", "tip_below", "cable_length", "chord_length", "theta", "speed",
           "aircraft_acceleration", "reel_acceleration", "thrust", "thrust_command",
           "aircraft_drag", "cable_pull_behind", "cable_pull_down", "top_tension",
           "reel_rate", "tip_behind_rate", "tip_below_rate")


@dataclass(frozen=True)
class AircraftTow(SystemBase):
    """A plane model with the case's aircraft in the loop (module docstring); its state
    is the model's, then the thrust [N] and the speed hold's error integral [m]."""

    check_status: ClassVar[str] = "OUT_OF_DOMAIN"  # a stalled wing

    case: Case
    model: str
    calibration: Any = None
    name: str = "multi"
    default_method: str = "LSODA"
    profile: InputProfile = field(init=False, repr=False, compare=False)
    dynamics: AircraftDynamics = field(init=False, repr=False, compare=False)
    #: ``[maneuver] thrust`` over the run, piecewise constant [N]
    thrust_schedule: Piecewise = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        from towcable.control.linearize import model_pieces

        c = self.case
        if c.aircraft is None:
            raise InputError("the aircraft plant needs an [aircraft] section")
        if c.spatial or c.environment.turbulence is not None:
            raise InputError("[aircraft] on this plant flies straight tows in still air: "
                             "a turn or wind flies on the turn's plant, "
                             "[environment.turbulence] the aircraft's motion as given")
        check_thrust_schedule(c)
        object.__setattr__(self, "profile", c.profile())
        shortest = c.cable.length - self.profile.minimum("length")[0]
        if self.model == "multi" and shortest > SHRINK * c.cable.length / c.cable.elements:
            raise InputError(f"maneuver.reel_acceleration reels in {shortest:.4g} m: the "
                             "aircraft plant does not re-mesh the reeled cable yet, so it "
                             f"reels in at most {SHRINK:.0%} of an element "
                             f"({SHRINK * c.cable.length / c.cable.elements:.4g} m)")
        object.__setattr__(self, "thrust_schedule",
                           as_ppoly(c.maneuver.thrust, c.maneuver.duration))
        pieces = model_pieces(c, self.model, c.tow.speed, self.calibration)
        correction = (None if self.model == "multi"
                      else pull_correction(c, self.model, self.calibration))
        object.__setattr__(self, "dynamics", AircraftDynamics(pieces, c, correction))

    def driven(self, profile: InputProfile) -> AircraftTow:
        """A closed loop cannot drive it: the aircraft flies its own speed hold."""
        raise InputError("the aircraft plant flies its own thrust; a controller cannot "
                         "drive its acceleration")

    def breakpoints(self) -> FloatArray:
        """The inputs' breakpoints and the thrust schedule's edges [s]."""
        return np.union1d(np.asarray(self.profile.breakpoints(), dtype=float),
                          self.thrust_schedule.x)

    def initial_state(self) -> FloatArray:
        """The trimmed steady tow."""
        return np.concatenate([np.real(self.dynamics.pieces.x0), [self.dynamics.trim, 0.0]])

    def max_step(self) -> float:
        """No limit: the command is smooth between breakpoints, where the runs are cut."""
        return math.inf

    def command(self, t: float, y: FloatArray) -> tuple[float, float]:
        """``(unclipped, clipped)`` thrust command [N] at ``t``."""
        d = self.dynamics
        return thrust_command(self.case, self.profile, self.thrust_schedule, d.trim, d.mass,
                              t, y[d.speed_index], y[-1])

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``dy/dt``: the model driven by the aircraft's acceleration, the engine's lag and
        the speed hold's integral."""
        a = self.case.aircraft
        assert a is not None
        raw, cmd = self.command(t, y)
        held = a.autopilot == "none" or raw != cmd
        integral = 0.0 if held else float(self.profile.speed(t)) - y[self.dynamics.speed_index]
        return self.rates(y, cmd, float(self.profile.reel_acceleration(t)), integral)

    def rates(self, y: FloatArray, thrust_command: float, reel_acceleration: float,
              integral_rate: float = 0.0) -> FloatArray:
        """``dy/dt`` under a thrust command [N] and a reel acceleration [m/s^2] (a
        controller's held commands, :mod:`towcable.control.aircraft_loop`)."""
        a = self.case.aircraft
        assert a is not None
        d = self.dynamics
        x, thrust = y[:-2], y[-2]
        u1 = d.acceleration(x, thrust, reel_acceleration)
        field_ = d.pieces.fast_field or d.pieces.field
        rates = np.real(field_(x, np.array([float(u1), reel_acceleration])))
        return np.concatenate([rates, [(thrust_command - thrust) / a.thrust_time_constant,
                                       integral_rate]])

    def check(self, t: FloatArray, outputs: Mapping[str, FloatArray]) -> str:
        """The wing stalled (:func:`stall_problem`, the lift holding the weight and the
        cable's pull down), or ``""``."""
        a = self.case.aircraft
        assert a is not None
        lift = a.mass * self.case.environment.gravity + outputs["cable_pull_down"]
        return stall_problem(self.case, t, outputs["speed"], lift)

    def domain_problem(self, y: FloatArray) -> str:
        """Why the plant cannot go on from ``y`` (the cable's top element reeled in to
        less than :data:`SHRINK` of an element: no re-meshing yet), or ``""``."""
        if self.model != "multi":
            return ""
        c = self.case.cable
        element = c.length / c.elements
        top = float(self.dynamics.pieces.positions(y[:-2])[2]) - (c.length - element)
        if top >= (1.0 - SHRINK) * element:
            return ""
        return (f"the cable's top element is reeled in to {top:.3g} m: the aircraft plant "
                f"does not re-mesh the reeled cable yet (it reels in at most {SHRINK:.0%} "
                f"of an element, {SHRINK * element:.4g} m)")

    def measure(self, t: float, y: FloatArray, reel_acceleration: float = 0.0
                ) -> dict[str, float]:
        """What a controller measures at ``y``: the tip, the deployed length and their
        rates (the positions' derivative along the state's rate, by complex step), the
        speed and the thrust [s, m, m/s, N]."""
        d = self.dynamics
        x = y[:-2]
        u1 = d.acceleration(x, y[-2], reel_acceleration)
        rate = np.real(d.pieces.field(x, np.array([u1, reel_acceleration])))
        h = 1e-30
        moved = d.pieces.positions(x + 1j * h * rate)
        behind, below, length = (float(np.real(v)) for v in moved[:3])
        behind_rate, below_rate, reel_rate = (float(np.imag(v)) / h for v in moved[:3])
        return {"t": t, "tip_behind": behind, "tip_below": below,
                "tip_behind_rate": behind_rate, "tip_below_rate": below_rate,
                "cable_length": length, "reel_rate": reel_rate,
                "speed": float(x[d.speed_index]), "thrust": float(y[-2])}

    def outputs(self, t: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
        """The tip, lengths and speed, the aircraft's acceleration and forces, the reel,
        the cable's top tension and the rates a controller measures."""
        rows = [self.sample(float(t[k]), y[:, k], self.command(float(t[k]), y[:, k])[1],
                            float(self.profile.reel_acceleration(float(t[k]))))
                for k in range(t.size)]
        return {name: np.array([r[name] for r in rows], dtype=float) for name in OUTPUTS}

    def sample(self, t: float, y: FloatArray, thrust_command: float,
               reel_acceleration: float) -> dict[str, float]:
        """One sample of :data:`OUTPUTS` at ``y`` under the given commands [N, m/s^2]."""
        d = self.dynamics
        x, thrust = y[:-2], y[-2]
        u1, drag, behind, down = (float(np.real(v)) for v in
                                  d.forces(x, thrust, reel_acceleration))
        behind_tip, below_tip, length = (float(np.real(v)) for v in d.pieces.positions(x)[:3])
        tension = d.pieces.tension(x, np.array([u1, reel_acceleration]),
                                   np.zeros((d.pieces.forward.size, 3)))
        rates = self.measure(t, y, reel_acceleration)
        values = (behind_tip, below_tip, length, math.hypot(behind_tip, below_tip),
                  math.atan2(behind_tip, below_tip), float(x[d.speed_index]), u1,
                  reel_acceleration, float(thrust), thrust_command, drag, behind, down,
                  float(np.real(tension)), rates["reel_rate"], rates["tip_behind_rate"],
                  rates["tip_below_rate"])
        return dict(zip(OUTPUTS, values, strict=True))


def stall_problem(case: Case, t: FloatArray, speed: FloatArray, lift: FloatArray) -> str:
    """Where the wing first stalls along a run: its lift coefficient for ``lift`` [N]
    above ``aircraft.max_lift_coefficient`` (or the speed at zero), or ``""``."""
    a = case.aircraft
    assert a is not None
    q_s = 0.5 * case.environment.air_density * speed * speed * a.wing_area
    stalled = (speed <= 0.0) | (lift > a.max_lift_coefficient * q_s)
    if np.any(stalled):
        k = int(np.argmax(stalled))
        return (f"the aircraft stalls at t = {t[k]:.4g} s: at {speed[k]:.4g} m/s its "
                "lift coefficient exceeds aircraft.max_lift_coefficient = "
                f"{a.max_lift_coefficient:g}; its thrust does not hold this tow")
    return ""
