"""A case: one towed-cable system plus one maneuver, checked together.

The checks that need both (the speed stays positive, the reel never pulls the cable in
to nothing) live here, so every way of building a case runs them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pydantic import BaseModel, model_validator

from towcable.maneuver import InputProfile, Maneuver
from towcable.params import SystemParameters

#: The shortest deployed length a reel maneuver may leave, as a fraction of L.
MIN_LENGTH_FRACTION = 0.01


class Case(SystemParameters):
    """System parameters (Table 1 by default) and a maneuver (the default case study)."""

    maneuver: Maneuver = Maneuver()

    @model_validator(mode="after")
    def _maneuver_is_physical(self) -> Case:
        profile = self.profile()
        v_min, t_v = profile.minimum("speed")
        if v_min <= 0.0:
            raise ValueError(
                f"maneuver.aircraft_acceleration drives the speed to {v_min:.4g} m/s at "
                f"t = {t_v:.4g} s; the tow speed must stay > 0"
            )
        l_min, t_l = profile.minimum("length")
        floor = MIN_LENGTH_FRACTION * self.cable.length
        if l_min <= floor:
            raise ValueError(
                f"maneuver.reel_acceleration drives the cable length to {l_min:.4g} m at "
                f"t = {t_l:.4g} s; it must stay > {floor:.4g} m "
                f"({MIN_LENGTH_FRACTION:.0%} of cable.length)"
            )
        return self

    def profile(self) -> InputProfile:
        """Exact inputs, speed and deployed length of this case over time."""
        return self.maneuver.profile(self.tow.speed, self.cable.length)

    def updated(self, changes: Mapping[str, Any]) -> Case:
        """A new, validated case with nested ``changes``, e.g. ``{"tow": {"speed": 50.0}}``."""
        return Case.model_validate(_merge(self.model_dump(), changes))


def _merge(base: dict[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in changes.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        elif isinstance(value, BaseModel):
            out[key] = value.model_dump()
        else:
            out[key] = value
    return out


def builtin_case() -> Case:
    """The paper's Table 1 with the default case-study maneuver."""
    return Case()
