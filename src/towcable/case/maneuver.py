"""Inputs over time: aircraft acceleration u1(t) and cable reel acceleration u2(t).

A schedule is either piecewise-constant segments ``(t_start, t_end, value)`` (zero
outside them) or a table of ``(time, value)`` points joined linearly (zero outside the
table).  Files and code write a schedule the same ways (:func:`coerce_schedule`): a list
of ``[t_start, t_end, value]`` segments, the path of a two-column CSV file (time [s],
value [m/s^2]; relative to the case file, or to the working directory from code), or a
:class:`Segments` / :class:`Table` object.  Both become exact piecewise polynomials
(:class:`towcable.case.piecewise.Piecewise`), so speed and deployed length are their exact
integrals, and the integrator can be told where the inputs are not smooth
(:meth:`towcable.case.profile.InputProfile.breakpoints`).
"""

from __future__ import annotations

import csv
import functools
import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    model_validator,
)

from towcable.case.errors import InputError
from towcable.case.piecewise import Piecewise
from towcable.case.profile import InputProfile, integral

FloatArray = NDArray[np.float64]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Segments(_Frozen):
    """Piecewise-constant input: each ``(t_start, t_end, value)``, zero elsewhere."""

    kind: Literal["segments"] = "segments"
    segments: tuple[tuple[float, float, float], ...] = ()

    @model_validator(mode="after")
    def _ordered(self) -> Segments:
        previous_end = -np.inf
        for start, end, _ in sorted(self.segments):
            if start < 0:
                raise InputError(f"segment starts at t = {start} s; it must start at t >= 0")
            if end <= start:
                raise InputError(
                    f"segment [{start}, {end}] is reversed or empty; t_end must exceed t_start"
                )
            if start < previous_end:
                raise InputError(
                    f"segment starting at t = {start} s overlaps the one ending at "
                    f"t = {previous_end} s; segments must not overlap"
                )
            previous_end = end
        return self

    @property
    def end_time(self) -> float:
        """The time [s] at which the last segment ends."""
        return max((end for _, end, _ in self.segments), default=0.0)


class Table(_Frozen):
    """Tabulated input, linear between points and zero outside the table."""

    kind: Literal["table"] = "table"
    time: tuple[float, ...]
    value: tuple[float, ...]
    source: str = Field("", description="where the table came from (for messages)")

    @model_validator(mode="after")
    def _consistent(self) -> Table:
        if len(self.time) != len(self.value):
            raise InputError("time and value columns differ in length")
        if len(self.time) < 2:
            raise InputError("a table needs at least two rows")
        if self.time[0] < 0:
            raise InputError(f"table starts at t = {self.time[0]} s; it must start at t >= 0")
        if np.any(np.diff(self.time) <= 0):
            raise InputError("table times must be strictly increasing")
        return self

    @property
    def end_time(self) -> float:
        """The table's last time [s]."""
        return self.time[-1]


def read_schedule_csv(path: Path) -> Table:
    """Read a two-column CSV (time [s], value [m/s^2]; ``#`` comments and one header row
    allowed) into a :class:`Table`; ``ValueError`` with a one-line message otherwise."""
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            rows = [r for r in csv.reader(handle) if r and not r[0].lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read CSV '{path}' ({exc})") from None
    if rows and not _is_number(rows[0][0]):
        rows = rows[1:]  # header
    times: list[float] = []
    values: list[float] = []
    for number, row in enumerate(rows, start=1):
        if len(row) < 2 or not (_is_number(row[0]) and _is_number(row[1])):
            raise InputError(f"CSV '{path}' data row {number} = {row!r}; each row must be "
                             "two finite numbers: time [s], acceleration [m/s^2]")
        times.append(float(row[0]))
        values.append(float(row[1]))
    try:
        return Table(time=tuple(times), value=tuple(values), source=str(path))
    except ValidationError as exc:
        message = exc.errors()[0]["msg"].removeprefix("Value error, ")
        raise InputError(f"CSV '{path}': {message}") from None


def _is_number(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def _tuples(value: Any) -> Any:
    """Lists (and arrays) as tuples, recursively: strict validation wants tuples."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, list | tuple):
        return tuple(_tuples(v) for v in value)
    if isinstance(value, dict):
        return {k: _tuples(v) for k, v in value.items()}
    return value


def coerce_schedule(value: Any, info: ValidationInfo) -> Any:
    """Every way of writing a schedule, as the data of :class:`Segments` or :class:`Table`.

    A list of ``[t_start, t_end, value]`` is segments; a string or path is a CSV file,
    read relative to ``info.context["base"]`` (the case file's folder) when given.
    """
    if isinstance(value, Segments | Table):
        return value
    if isinstance(value, str | Path):
        base = (info.context or {}).get("base") if info.context else None
        path = Path(value)
        if base is not None and not path.is_absolute():
            path = Path(base) / path
        return read_schedule_csv(path)
    if isinstance(value, list | tuple | np.ndarray):
        return {"kind": "segments", "segments": _tuples(value)}
    if isinstance(value, dict):
        data = _tuples(value)
        if "kind" not in data:
            data["kind"] = "table" if "time" in data else "segments"
        return data
    raise InputError("must be a list of [t_start, t_end, value] segments, the path of a CSV "
                     "file, or a Segments or Table object")


Schedule = Annotated[Segments | Table, BeforeValidator(coerce_schedule),
                     Field(discriminator="kind")]


class Maneuver(_Frozen):
    """What the aircraft and the reel do, and for how long [s, m/s^2].

    Every schedule defaults to none (a steady tow): a ``[maneuver]`` section flies only
    what it gives.  The paper's case study (:data:`CASE_STUDY_MANEUVER`) is the maneuver
    of a case that has no ``[maneuver]`` section at all.
    """

    duration: float = Field(300.0, gt=0, description="simulated time [s]")
    aircraft_acceleration: Schedule = Field(
        Segments(), description="aircraft acceleration [m/s^2] along the flight path")
    reel_acceleration: Schedule = Field(
        Segments(), description="reel acceleration [m/s^2], positive paying out")
    turn_rate: Schedule = Field(
        Segments(), description="aircraft turn rate [deg/s], positive left "
        "(counter-clockwise), same forms as the accelerations; turns the straight path")
    thrust: Annotated[Segments, BeforeValidator(coerce_schedule)] = Field(
        Segments(), description="thrust added to the trim [N], with [aircraft] autopilot "
        "= \"none\" (segments only)")

    @model_validator(mode="after")
    def _within_duration(self) -> Maneuver:
        for name in ("aircraft_acceleration", "reel_acceleration", "turn_rate", "thrust"):
            schedule: Segments | Table = getattr(self, name)
            if schedule.end_time > self.duration:
                raise InputError(
                    f"{name} runs to t = {schedule.end_time} s, past duration "
                    f"{self.duration} s; it must end within the duration"
                )
        return self

    @property
    def turns(self) -> bool:
        """True if ``turn_rate`` is anywhere non-zero."""
        schedule = self.turn_rate
        if isinstance(schedule, Segments):
            return any(v != 0.0 for _, _, v in schedule.segments)
        return any(v != 0.0 for v in schedule.value)

    def profile(self, initial_speed: float, initial_length: float) -> InputProfile:
        """The exact inputs and their integrals for a given start [m/s, m].

        Memoised (the maneuver is immutable): a loop that runs one case many times
        builds its polynomials once.  The profile is shared, so never modify its arrays.
        """
        return _profile(self, float(initial_speed), float(initial_length))


def describe_maneuver(maneuver: Maneuver) -> str:
    """One line of what a maneuver flies, e.g. ``aircraft_acceleration 0.5 m/s^2 over
    10-30 s; 300 s`` (``steady tow`` when no schedule is set)."""
    parts = []
    for name, unit in (("aircraft_acceleration", "m/s^2"), ("reel_acceleration", "m/s^2"),
                       ("turn_rate", "deg/s")):
        schedule: Segments | Table = getattr(maneuver, name)
        if isinstance(schedule, Table):
            parts.append(f"{name} from {schedule.source or 'a table'}")
        elif schedule.segments:
            pieces = ", ".join(f"{v:g} {unit} over {a:g}-{b:g} s"
                               for a, b, v in schedule.segments)
            parts.append(f"{name} {pieces}")
    return f"{'; '.join(parts) or 'steady tow'}; {maneuver.duration:g} s"


#: The case study's maneuver (+0.5 m/s^2 from 10 s to 30 s: 45 -> 55 m/s, then hold to
#: 300 s): the maneuver of a case with no ``[maneuver]`` section.
CASE_STUDY_MANEUVER = Maneuver(aircraft_acceleration=Segments(segments=((10.0, 30.0, 0.5),)))


@functools.lru_cache(maxsize=256)
def _profile(maneuver: Maneuver, initial_speed: float, initial_length: float
             ) -> InputProfile:
    u1 = as_ppoly(maneuver.aircraft_acceleration, maneuver.duration)
    u2 = as_ppoly(maneuver.reel_acceleration, maneuver.duration)
    speed = integral(u1, initial_speed)
    reel_rate = integral(u2, 0.0)
    length = integral(reel_rate, initial_length)
    return InputProfile(maneuver.duration, u1, speed, u2, reel_rate, length)


def as_ppoly(schedule: Segments | Table, duration: float) -> Piecewise:
    """Piecewise-linear polynomial (slope, value at left break) over [0, duration]."""
    if isinstance(schedule, Segments):
        ends = [0.0, duration]
        for start, end, _ in schedule.segments:
            ends += [start, end]
        breaks = np.unique(np.asarray(ends, dtype=float))
        mid = 0.5 * (breaks[:-1] + breaks[1:])
        level = np.zeros_like(mid)
        for start, end, value in schedule.segments:
            level[(mid > start) & (mid < end)] = value
        slope = np.zeros_like(mid)
    else:
        t = np.asarray(schedule.time, dtype=float)
        v = np.asarray(schedule.value, dtype=float)
        breaks = np.unique(np.concatenate([[0.0, duration], t]))
        mid = 0.5 * (breaks[:-1] + breaks[1:])
        inside = (mid > t[0]) & (mid < t[-1])
        left = breaks[:-1]
        level = np.where(inside, np.interp(left, t, v), 0.0)
        slope = np.where(inside, np.diff(np.interp(breaks, t, v)) / np.diff(breaks), 0.0)
    return Piecewise(np.vstack([slope, level]), breaks)
