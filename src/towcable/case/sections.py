"""The ``[control]`` and ``[plan]`` sections of a case file: plain validated data.

They sit beside the other case sections (:mod:`towcable.case.params`,
:mod:`towcable.case.maneuver`) so that :mod:`towcable.case.case` imports nothing from the layers
that use them: the LQR design lives in :mod:`towcable.control.lqr`, the optimal control
problem in :mod:`towcable.planning.ocp`.  Frozen, unknown keys refused, SI units.  The
plan starts in the case's steady tow at ``tow.speed`` and ``cable.length``.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from towcable.case.errors import InputError


class Limits(BaseModel):
    """Actuator limits, applied as saturations at every sample (SI)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    aircraft_acceleration: float = Field(1.0, gt=0, description="|u1| limit [m/s^2]")
    reel_acceleration: float = Field(0.5, gt=0, description="|u2| limit [m/s^2]")
    reel_rate: float = Field(10.0, gt=0, description="|reel speed| limit [m/s]")
    speed: tuple[float, float] = Field((20.0, 100.0), description="airspeed range [m/s]")
    turn_rate: float = Field(6.0, gt=0, description="largest |turn rate| [deg/s] a 3-D "
                             "closed loop may command")

    @model_validator(mode="after")
    def _ordered(self) -> Limits:
        if not 0 < self.speed[0] < self.speed[1]:
            raise InputError(f"speed = {list(self.speed)}: must be [low, high] with "
                             "0 < low < high")
        return self

    def saturate(self, u1: float, u2: float, speed: float, reel_rate: float,
                 sample_time: float) -> tuple[float, float]:
        """Clip the commands so that over one hold the accelerations, the reel speed and
        the airspeed stay inside their limits."""
        low, high = self.speed
        u1 = min(max(u1, (low - speed) / sample_time), (high - speed) / sample_time)
        u1 = min(max(u1, -self.aircraft_acceleration), self.aircraft_acceleration)
        u2 = min(max(u2, (-self.reel_rate - reel_rate) / sample_time),
                 (self.reel_rate - reel_rate) / sample_time)
        u2 = min(max(u2, -self.reel_acceleration), self.reel_acceleration)
        return u1, u2



class MPCSettings(BaseModel):
    """The model predictive controller of ``[control] controller = "mpc"``: re-planned
    every sample on the design model over a receding horizon (docs/control.md)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    horizon: float = Field(40.0, gt=0, description="prediction horizon [s]")
    intervals: int = Field(20, ge=2, le=400, description="shooting intervals over the "
                           "horizon (controls constant on each)")
    substeps: int = Field(2, ge=1, le=20, description="Runge-Kutta steps per interval")
    error_scale: float | None = Field(None, gt=0, description="tip error scale [m] (not "
                                      "set: the LQR's control.error_scale)")
    integral_scale: float | None = Field(
        None, gt=0, description="scale of the tip error's integral [m s] (not set: no "
        "integral term; the measured tip's offset from the design model is fed back)")
    offset_time: float = Field(
        20.0, ge=0, description="time constant [s] with which the tip's remaining steady "
        "error (within 10 m of the target, slower than 0.2 m/s) moves the reference "
        "(0: off)")
    input_rate_scale: tuple[float, float] | None = Field(
        None, description="scales of the input rates [m/s^3], aircraft and reel (not "
        "set: input rates are not weighted)")
    max_overshoot: float | None = Field(None, ge=0, description="largest tip overshoot "
                                        "beyond the target [m] (a state constraint)")
    min_tension: float | None = Field(None, gt=0, description="smallest tension of the "
                                      "design model's link [N] (a state constraint)")
    solver: Literal["sqp", "qrqp", "ipopt"] = Field(
        "sqp", description="CasADi's SQP with the PIQP QP solver (the fastest measured: "
        "docs/control.md), SQP with qrqp, or IPOPT warm-started")
    max_failed_fraction: float = Field(0.05, ge=0, lt=1, description="a run fails when "
                                       "more solves than this fraction fail")

    @model_validator(mode="after")
    def _rates(self) -> MPCSettings:
        if self.input_rate_scale is not None and min(self.input_rate_scale) <= 0:
            raise InputError(f"input_rate_scale = {list(self.input_rate_scale)}: both "
                             "must be > 0")
        return self


class RobustSettings(BaseModel):
    """The loop shape of ``[control] controller = "robust"``: a Glover-McFarlane design
    on the design model (docs/control.md).  The shaped plant is
    ``W2 P W1`` with ``W2 = diag((1 + integral_corner / s) / tip_error_scale,
    1 / reel_rate_scale)`` on the tip_below error and the reel rate, and
    ``W1 = reel_acceleration_scale`` on the reel command."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    tip_error_scale: float = Field(10.0, gt=0, description="tip_below error that weighs "
                                   "as one unit [m]")
    integral_corner: float = Field(0.2, gt=0, description="below this frequency the tip "
                                   "error is integrated [rad/s]")
    reel_rate_scale: float = Field(3.0, gt=0, description="reel rate that weighs as one "
                                   "unit [m/s]")
    reel_acceleration_scale: float = Field(1.0, gt=0, description="reel command of one "
                                           "shaped unit [m/s^2]")
    gamma_factor: float = Field(1.1, gt=1.0, le=10.0, description="the design's gamma "
                                "over the least achievable (> 1)")
    reference_time_constant: float = Field(
        7.0, ge=0, description="the tip reference follows the step through "
        "1 / (T s + 1)^3 [s] (0: the bare step)")


class AircraftSettings(BaseModel):
    """The tow aircraft ``[aircraft]``: a point mass in level flight with a parabolic drag
    polar (docs/aircraft.md).  The defaults are a single-turboprop utility aircraft of
    the Cessna 208 class."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    mass: float = Field(3600.0, gt=0, description="the aircraft's mass [kg]")
    wing_area: float = Field(26.0, gt=0, description="reference wing area S [m^2]")
    zero_lift_drag_coefficient: float = Field(0.035, ge=0, description="C_D0 of the "
                                              "polar C_D = C_D0 + k C_L^2")
    induced_drag_factor: float = Field(0.041, ge=0, description="k of the polar: "
                                       "1 / (pi e AR)")
    thrust: tuple[float, float] = Field((0.0, 9000.0), description="thrust range "
                                        "[min, max] [N]")
    thrust_time_constant: float = Field(1.5, gt=0, description="the engine's lag: the "
                                        "thrust follows its command through 1 / (tau s + 1) "
                                        "[s]")
    bank_limit: float = Field(30.0, description="largest bank angle [deg], 0-80")
    roll_time_constant: float = Field(1.0, gt=0, description="the bank follows its "
                                      "command through 1 / (tau s + 1) [s] (on a circle)")
    max_lift_coefficient: float = Field(1.5, gt=0, description="C_L,max: the wing stalls "
                                        "above it (flaps up)")
    autopilot: Literal["speed", "none"] = Field(
        "speed", description="\"speed\": thrust holds the maneuver's speed schedule; "
        "\"none\": the trimmed thrust plus [maneuver] thrust")
    speed_hold_bandwidth: float = Field(0.2, gt=0, description="the speed hold's "
                                        "bandwidth (critically damped) [rad/s]")

    @model_validator(mode="after")
    def _physical(self) -> AircraftSettings:
        low, high = self.thrust
        if not (low < high and high > 0):
            raise InputError(f"aircraft.thrust = {list(self.thrust)}: must be [min, max] "
                             "[N] with min < max and max > 0")
        if not 0.0 < self.bank_limit <= 80.0:
            raise InputError(f"aircraft.bank_limit = {self.bank_limit}: must be in "
                             "(0, 80] deg")
        return self


class ControlSettings(BaseModel):
    """The LQR task of ``towcable control``: raise (or lower) the payload by a step of
    ``tip_below`` at constant tow speed, within :class:`Limits`."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    tip_below_step: float = Field(-100.0, description="step of tip_below [m] (negative: up)")
    step_time: float = Field(10.0, ge=0, description="time of the step [s]")
    duration: float = Field(200.0, gt=0, description="closed-loop run [s]")
    sample_time: float = Field(0.1, gt=0, le=10.0, description="controller sample time [s]")
    design_model: Literal["improved", "single"] = Field(
        "improved", description="model the LQR is designed on")
    inputs: tuple[Literal["reel_acceleration", "aircraft_acceleration", "thrust"], ...] = Field(
        ("reel_acceleration",), min_length=1, description="inputs the controller uses "
        "(\"thrust\": the tow aircraft's thrust command, with [aircraft]; LQR only)")
    error_scale: float = Field(5.0, gt=0, description="LQR: acceptable tip error [m]")
    integral_scale: float = Field(50.0, gt=0, description="LQR: acceptable error integral "
                                  "[m s]")
    limits: Limits = Limits()
    controller: Literal["lqr", "mpc", "robust"] = Field(
        "lqr", description="the controller towcable control designs and flies")
    mpc: MPCSettings = MPCSettings()
    robust: RobustSettings = RobustSettings()

    @model_validator(mode="after")
    def _consistent(self) -> ControlSettings:
        if self.mpc.horizon < self.sample_time:
            raise InputError(f"mpc.horizon = {self.mpc.horizon} s is shorter than one "
                             f"sample (sample_time = {self.sample_time} s)")
        if self.step_time >= self.duration:
            raise InputError(f"step_time = {self.step_time} s must be before the end of the "
                             f"run (duration = {self.duration} s)")
        if len(set(self.inputs)) != len(self.inputs):
            raise InputError(f"inputs = {list(self.inputs)}: each input at most once")
        if "thrust" in self.inputs and "aircraft_acceleration" in self.inputs:
            raise InputError(f"inputs = {list(self.inputs)}: the aircraft is driven by its "
                             "thrust or by its acceleration, not both")
        if "thrust" in self.inputs and self.controller not in ("lqr", "mpc"):
            raise InputError(f"inputs = {list(self.inputs)}: controller = "
                             f"{self.controller!r} does not command thrust; the LQR and "
                             "the MPC do")
        if self.controller == "robust" and self.inputs != ("reel_acceleration",):
            raise InputError(f"inputs = {list(self.inputs)}: controller = 'robust' "
                             "commands the reel alone (inputs = ['reel_acceleration'])")
        return self



class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class PlanTarget(_Frozen):
    """Where the plan ends: the steady tow of a speed and length, or the tip at a point
    relative to the aircraft; with ``at_rest`` false only the given quantities are
    reached (the swing is left free)."""

    speed: float | None = Field(None, gt=0, description="final airspeed [m/s]")
    cable_length: float | None = Field(None, gt=0, description="final deployed length [m]")
    tip_behind: float | None = Field(None, description="final tip behind the aircraft [m]")
    tip_below: float | None = Field(None, gt=0, description="final tip below the aircraft [m]")
    at_rest: bool = Field(True, description="end at rest (theta_rate and reel rate zero, "
                          "the steady angle)")
    turn_radius: float | None = Field(
        None, description="3-D: end on the steady orbit of this turn radius [m] (positive "
        "left) at the case's speed and length")
    payload_radius: float | None = Field(
        None, gt=0, description="3-D: end on the orbit that puts the payload this far from "
        "the axis [m] (its first solution, towcable equilibrium's design)")

    @property
    def turning(self) -> bool:
        """A 3-D target: a turn radius or a payload orbit."""
        return self.turn_radius is not None or self.payload_radius is not None

    @model_validator(mode="after")
    def _one_kind(self) -> PlanTarget:
        if self.turning:
            if self.turn_radius is not None and self.payload_radius is not None:
                raise InputError(f"turn_radius = {self.turn_radius} and payload_radius = "
                                 f"{self.payload_radius}: give one turn target, not both")
            if self.turn_radius == 0.0:
                raise InputError("turn_radius = 0.0: a turn target needs a non-zero radius "
                                 "[m] (positive: left)")
            others = [k for k in ("speed", "cable_length", "tip_behind", "tip_below")
                      if getattr(self, k) is not None]
            if others:
                kind = "turn_radius" if self.turn_radius is not None else "payload_radius"
                raise InputError(f"a turn target ({kind}) flies at the case's speed and "
                                 f"length: drop {', '.join(others)}")
            return self
        tip = (self.tip_behind is not None, self.tip_below is not None)
        if any(tip) and not all(tip):
            raise InputError("a tip target needs both tip_behind and tip_below")
        if all(tip) and (self.speed is not None or self.cable_length is not None):
            raise InputError("give either the tip (tip_behind, tip_below) or speed and/or "
                             "cable_length, not both")
        if not all(tip) and self.speed is None and self.cable_length is None:
            raise InputError("no target: give speed and/or cable_length, or tip_behind and "
                             "tip_below")
        return self


class PlanBounds(_Frozen):
    """Limits the plan must respect throughout."""

    speed: tuple[float, float] = Field((40.0, 60.0), description="airspeed [m/s]")
    aircraft_acceleration: tuple[float, float] = Field((-1.0, 1.0), description="[m/s^2]")
    reel_rate: tuple[float, float] = Field((-10.0, 10.0), description="reel speed [m/s]")
    reel_acceleration: tuple[float, float] = Field((-0.5, 0.5), description="[m/s^2]")
    cable_length: tuple[float, float] = Field((1000.0, 1500.0), description="deployed [m]")
    turn_rate: tuple[float, float] = Field((-3.0, 3.0), description="3-D: turn rate [deg/s]")
    turn_acceleration: tuple[float, float] = Field(
        (-0.5, 0.5), description="3-D: turn acceleration [deg/s^2], a roll-rate proxy")
    thrust: tuple[float, float] | None = Field(
        None, description="with [aircraft]: the thrust command's range [N]; the plan then "
        "commands thrust (through the engine's lag) in place of the aircraft's "
        "acceleration (docs/aircraft.md)")

    @model_validator(mode="after")
    def _ordered(self) -> PlanBounds:
        for name in type(self).model_fields:
            if getattr(self, name) is None:
                continue
            low, high = getattr(self, name)
            if not low <= high:
                raise InputError(f"{name} = [{low}, {high}]: must be [low, high], low <= high "
                                 "(equal bounds fix it, e.g. reel_rate = [0.0, 0.0] for a "
                                 "tow without a winch)")
        if self.speed[0] <= 0 or self.cable_length[0] <= 0:
            raise InputError("speed and cable_length bounds must be > 0")
        return self


class PlanSettings(_Frozen):
    """The optimal control problem of ``towcable plan``."""

    objective: Literal["time", "effort"] = Field(
        "time", description="minimum time, or minimum effort over a fixed horizon")
    horizon: float = Field(120.0, gt=0, description="fixed final time (effort) or its upper "
                           "bound (time) [s]")
    intervals: int = Field(60, ge=4, le=2000, description="collocation intervals")
    degree: int = Field(3, ge=1, le=9, description="collocation points per interval (Radau)")
    design_model: Literal["improved", "single"] = Field("improved",
                                                        description="model planned on")
    settle: float = Field(60.0, ge=0, description="flown on after the plan ends [s]")
    target: PlanTarget = PlanTarget(speed=55.0, cable_length=1500.0)
    bounds: PlanBounds = PlanBounds()

    @model_validator(mode="after")
    def _finite(self) -> PlanSettings:
        if not math.isfinite(self.horizon):
            raise InputError("horizon must be finite")
        return self
