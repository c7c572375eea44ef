"""The ``[plan]`` section of a case file: objective, target, bounds (SI units).

The plan starts in the case's steady tow at ``tow.speed`` and ``cable.length``.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator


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

    @model_validator(mode="after")
    def _one_kind(self) -> PlanTarget:
        tip = (self.tip_behind is not None, self.tip_below is not None)
        if any(tip) and not all(tip):
            raise ValueError("a tip target needs both tip_behind and tip_below")
        if all(tip) and (self.speed is not None or self.cable_length is not None):
            raise ValueError("give either the tip (tip_behind, tip_below) or speed and/or "
                             "cable_length, not both")
        if not all(tip) and self.speed is None and self.cable_length is None:
            raise ValueError("no target: give speed and/or cable_length, or tip_behind and "
                             "tip_below")
        return self


class PlanBounds(_Frozen):
    """Limits the plan must respect throughout."""

    speed: tuple[float, float] = Field((40.0, 60.0), description="airspeed [m/s]")
    aircraft_acceleration: tuple[float, float] = Field((-1.0, 1.0), description="[m/s^2]")
    reel_rate: tuple[float, float] = Field((-10.0, 10.0), description="reel speed [m/s]")
    reel_acceleration: tuple[float, float] = Field((-0.5, 0.5), description="[m/s^2]")
    cable_length: tuple[float, float] = Field((1000.0, 1500.0), description="deployed [m]")

    @model_validator(mode="after")
    def _ordered(self) -> PlanBounds:
        for name in type(self).model_fields:
            low, high = getattr(self, name)
            if not low < high:
                raise ValueError(f"{name} = [{low}, {high}]: must be [low, high], low < high")
        if self.speed[0] <= 0 or self.cable_length[0] <= 0:
            raise ValueError("speed and cable_length bounds must be > 0")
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
            raise ValueError("horizon must be finite")
        return self
