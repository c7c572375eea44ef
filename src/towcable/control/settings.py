"""The ``[control]`` section of a case file: the tip-height task and the actuator limits.

Plain validated settings (pydantic, frozen, unknown keys refused), so that a case carries
them and ``towcable params`` writes them; the design lives in :mod:`towcable.control.lqr`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator


class Limits(BaseModel):
    """Actuator limits, applied as saturations at every sample (SI)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    aircraft_acceleration: float = Field(1.0, gt=0, description="|u1| limit [m/s^2]")
    reel_acceleration: float = Field(0.5, gt=0, description="|u2| limit [m/s^2]")
    reel_rate: float = Field(10.0, gt=0, description="|reel speed| limit [m/s]")
    speed: tuple[float, float] = Field((20.0, 100.0), description="airspeed range [m/s]")

    @model_validator(mode="after")
    def _ordered(self) -> Limits:
        if not 0 < self.speed[0] < self.speed[1]:
            raise ValueError(f"speed = {list(self.speed)}: must be [low, high] with "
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
    inputs: tuple[Literal["reel_acceleration", "aircraft_acceleration"], ...] = Field(
        ("reel_acceleration",), min_length=1, description="inputs the controller uses")
    error_scale: float = Field(5.0, gt=0, description="LQR: acceptable tip error [m]")
    integral_scale: float = Field(50.0, gt=0, description="LQR: acceptable error integral "
                                  "[m s]")
    limits: Limits = Limits()

    @model_validator(mode="after")
    def _consistent(self) -> ControlSettings:
        if self.step_time >= self.duration:
            raise ValueError(f"step_time = {self.step_time} s must be before the end of the "
                             f"run (duration = {self.duration} s)")
        if len(set(self.inputs)) != len(self.inputs):
            raise ValueError(f"inputs = {list(self.inputs)}: each input at most once")
        return self
