"""Uniform wind: steady ``[east, north, up]`` or a time table for gusts [m/s].

The wind is uniform in space.  A table is linear between its points and held at its end
values outside them (a gust that has passed leaves the wind it ends on).  Files write it
as a 3-list, as an inline table ``{time = [...], east = [...], north = [...], up = [...]}``
or as the path of a four-column CSV file (time [s], east, north, up [m/s]; a header line
allowed; relative to the case file).
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, model_validator

from towcable.case.errors import InputError
from towcable.case.piecewise import Piecewise

FloatArray = NDArray[np.float64]


class WindTable(BaseModel):
    """Wind over time, linear between points, held outside [s, m/s]."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    time: tuple[float, ...]
    east: tuple[float, ...]
    north: tuple[float, ...]
    up: tuple[float, ...]
    source: str = Field("", description="where the table came from (for messages)")

    @model_validator(mode="after")
    def _consistent(self) -> WindTable:
        n = len(self.time)
        if n < 2:
            raise InputError(f"wind table has {n} point(s); it needs at least 2")
        for name in ("east", "north", "up"):
            if len(getattr(self, name)) != n:
                raise InputError(f"wind table: {name} has {len(getattr(self, name))} values "
                                 f"for {n} times; they must match")
        if any(b <= a for a, b in zip(self.time, self.time[1:], strict=False)):
            raise InputError("wind table: times must increase strictly")
        if self.time[0] < 0:
            raise InputError(f"wind table starts at t = {self.time[0]} s; it must be >= 0")
        return self


def read_wind_csv(path: Path) -> WindTable:
    """A four-column CSV (time, east, north, up) as a :class:`WindTable`."""
    try:
        rows = list(csv.reader(path.read_text().splitlines()))
    except OSError as exc:
        raise InputError(f"cannot read wind file {path}: {exc.strerror}") from None
    values: list[list[float]] = []
    for number, row in enumerate(rows, 1):
        cells = [c.strip() for c in row if c.strip()]
        if not cells:
            continue
        try:
            numbers = [float(c) for c in cells]
        except ValueError:
            if number == 1:
                continue  # header
            raise InputError(f"{path}, line {number}: {','.join(cells)!r} is not four "
                             "numbers (time, east, north, up)") from None
        if len(numbers) != 4:
            raise InputError(f"{path}, line {number}: {len(numbers)} columns; the wind file "
                             "has four (time [s], east, north, up [m/s])")
        values.append(numbers)
    if not values:
        raise InputError(f"{path}: no wind data")
    columns = np.asarray(values).T
    return WindTable(time=tuple(columns[0]), east=tuple(columns[1]),
                     north=tuple(columns[2]), up=tuple(columns[3]), source=str(path))


def coerce_wind(value: Any, info: ValidationInfo) -> Any:
    """Every way of writing the wind, as a 3-tuple or the data of a :class:`WindTable`."""
    if isinstance(value, str | Path):
        base = (info.context or {}).get("base") if info.context else None
        path = Path(value)
        if not path.is_absolute() and base is not None:
            path = Path(base) / path
        return read_wind_csv(path)
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, list | tuple):
        if len(value) != 3:
            raise InputError(f"{len(value)} numbers; the wind is [east, north, up] in m/s, "
                             "a table {time, east, north, up} or a CSV path")
        return tuple(value)  # strict validation wants tuples
    if isinstance(value, dict):
        return {k: tuple(v) if isinstance(v, list) else v for k, v in value.items()}
    return value


def initial_wind_up(wind: tuple[float, float, float] | WindTable) -> float:
    """The vertical wind at ``t = 0`` [m/s] (what a steady state at the start sees)."""
    if isinstance(wind, WindTable):
        return float(np.interp(0.0, wind.time, wind.up))
    return float(wind[2])


def wind_pieces(wind: tuple[float, float, float] | WindTable, duration: float
                ) -> tuple[Piecewise, Piecewise, Piecewise]:
    """East, north and up wind over ``[0, duration]`` as exact piecewise-linear functions."""
    if not isinstance(wind, WindTable):
        return tuple(Piecewise(np.array([[0.0], [float(v)]]), np.array([0.0, duration]))
                     for v in wind)  # type: ignore[return-value]
    t = np.asarray(wind.time, dtype=float)
    breaks = np.unique(np.concatenate([[0.0, duration], t[(t > 0) & (t < duration)]]))
    out = []
    for column in (wind.east, wind.north, wind.up):
        v = np.interp(breaks, t, np.asarray(column, dtype=float))  # held outside the table
        slope = np.diff(v) / np.diff(breaks)
        out.append(Piecewise(np.vstack([slope, v[:-1]]), breaks))
    return out[0], out[1], out[2]
