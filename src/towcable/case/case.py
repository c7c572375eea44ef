"""A case: one towed-cable system plus one maneuver, checked together.

The checks that need both (the speed stays positive, the reel never pulls the cable in
to nothing) live here, so every way of building a case runs them.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError, model_validator

from towcable.case.errors import CaseFileError, InputError, describe_error
from towcable.case.maneuver import CASE_STUDY_MANEUVER, Maneuver
from towcable.case.params import SystemParameters
from towcable.case.profile import InputProfile
from towcable.case.sections import AircraftSettings, ControlSettings, PlanSettings

#: The shortest deployed length a reel maneuver may leave, as a fraction of L.
MIN_LENGTH_FRACTION = 0.01


class Case(SystemParameters):
    """System parameters (Table 1 by default) and a maneuver.

    With no ``maneuver`` given the case flies the paper's case study
    (:data:`~towcable.case.maneuver.CASE_STUDY_MANEUVER`); a given ``maneuver`` section starts
    from no schedules, so it flies only what it names.  :meth:`updated` changes a case
    key by key (its maneuver included).
    """

    maneuver: Maneuver = CASE_STUDY_MANEUVER
    control: ControlSettings = ControlSettings()
    plan: PlanSettings = PlanSettings()
    #: the tow aircraft (docs/aircraft.md); None: its motion is given, as in the paper
    aircraft: AircraftSettings | None = None

    @model_validator(mode="after")
    def _maneuver_is_physical(self) -> Case:
        if self.tow.circling and self.maneuver.turns:
            raise InputError("maneuver.turn_rate with tow.path = \"circle\": the circle "
                             "sets the turn rate (speed / turn_radius); use path = "
                             "\"straight\" to schedule turns")
        profile = self.profile()
        v_min, t_v = profile.minimum("speed")
        if v_min <= 0.0:
            raise InputError(
                f"maneuver.aircraft_acceleration drives the speed to {v_min:.4g} m/s at "
                f"t = {t_v:.4g} s; the tow speed must stay > 0"
            )
        if "thrust" in self.control.inputs and self.aircraft is None:
            raise InputError("control.inputs: \"thrust\" commands the tow aircraft; it "
                             "needs an [aircraft] section")
        thrust = self.plan.bounds.thrust
        if thrust is not None:
            if self.aircraft is None:
                raise InputError(f"plan.bounds.thrust = {list(thrust)}: a thrust bound "
                                 "needs an [aircraft] section")
            low, high = self.aircraft.thrust
            if thrust[0] < low or thrust[1] > high:
                raise InputError(f"plan.bounds.thrust = {list(thrust)}: must lie within "
                                 f"aircraft.thrust = [{low:g}, {high:g}] N")
        l_min, t_l = profile.minimum("length")
        floor = MIN_LENGTH_FRACTION * self.cable.length
        if l_min <= floor:
            raise InputError(
                f"maneuver.reel_acceleration drives the cable length to {l_min:.4g} m at "
                f"t = {t_l:.4g} s; it must stay > {floor:.4g} m "
                f"({MIN_LENGTH_FRACTION:.0%} of cable.length)"
            )
        return self

    def profile(self) -> InputProfile:
        """Exact inputs, speed and deployed length of this case over time."""
        return self.maneuver.profile(self.tow.speed, self.cable.length)

    @property
    def spatial(self) -> bool:
        """True if the case leaves the vertical plane or the still air: a circle, a
        scheduled turn or any wind.  Such cases run on the 3-D models
        (:mod:`towcable.systems.multi_3d`, :mod:`towcable.systems.pendulum_3d`)."""
        return self.tow.circling or self.maneuver.turns or self.environment.has_wind

    def require_plane(self, what: str) -> None:
        """Raise :class:`~towcable.case.errors.CaseFileError` (one line) if ``what`` (a
        plane-only capability) is asked of a 3-D case."""
        if self.spatial:
            reasons = [name for name, on in (
                ("tow.path = \"circle\"", self.tow.circling),
                ("maneuver.turn_rate", self.maneuver.turns),
                ("environment.wind", self.environment.has_wind)) if on]
            raise CaseFileError(f"{', '.join(reasons)}: {what} is plane-only (straight tow "
                                "in still air); 3-D cases run simulate and equilibrium")

    def updated(self, changes: Mapping[str, Any]) -> Case:
        """A new, validated case with nested ``changes``, in the shape of a case file:
        ``{"tow": {"speed": 50.0}, "maneuver": {"aircraft_acceleration": [[10, 30, 0.5]]}}``
        (a schedule may also be a CSV path or a ``Segments``/``Table`` object).

        Raises :class:`~towcable.case.errors.CaseFileError` naming the key, as the CLI does.
        """
        return validate_case(_merge(self.model_dump(), changes))


def validate_case(data: Mapping[str, Any], name: str | None = None,
                  base: Path | None = None) -> Case:
    """Validate nested plain data (from TOML, JSON or Python) strictly as a case.

    Strict: a string is not a number and ``true`` is not a mass.  ``name`` prefixes the
    error (the file); ``base`` is where relative CSV schedules are read from.
    """
    try:
        # Through JSON: strict mode then accepts arrays for tuples and coerces nothing else.
        text = json.dumps(data, allow_nan=True, default=_plain)
        context = {"base": base} if base is not None else None
        return Case.model_validate_json(text, strict=True, context=context)
    except ValidationError as exc:
        message = describe_error(exc, Case)
        raise CaseFileError(f"{name}: {message}" if name else message) from None
    except TypeError as exc:  # json could not write a value
        raise CaseFileError(f"{name + ': ' if name else ''}{exc}") from None


def _plain(value: Any) -> Any:
    """JSON form of the values Python users pass: numpy scalars and arrays, paths, models."""
    if isinstance(value, np.ndarray | np.generic):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, BaseModel):
        return value.model_dump(mode="json")
    raise TypeError(f"value {value!r} of type {type(value).__name__} is not case data")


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
