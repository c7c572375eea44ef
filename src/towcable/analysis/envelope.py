"""The fidelity envelope: each simple model's nu-gap to the cable over a grid of speed x
cable length (x turn radius on circles), so that a designer sees where each model holds
a threshold of their choice (docs/fidelity.md).

At every grid point every model is linearised afresh (:func:`towcable.analysis.fidelity
.fidelity` at that point) and the MIMO gap over the control inputs to the tip outputs is
mapped, with every channel's gap in the CSV.  A point where a model has no steady state
(no turn-matched pendulum, a calibration's schedule that does not reach) is NaN for that
model, with the reason kept.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.analysis.fidelity import fidelity
from towcable.case.case import Case
from towcable.case.errors import InputError, OperatingPointError

FloatArray = NDArray[np.float64]

#: The default grid about the case: speeds and lengths as fractions of the case's.
SPEED_FRACTIONS = (0.8, 0.95, 1.1, 1.25, 1.4)
LENGTH_FRACTIONS = (0.5, 0.875, 1.25, 1.625, 2.0)


@dataclass(frozen=True)
class Envelope:
    """Nu-gaps over the grid: ``gaps[model]`` is ``(speeds, lengths)`` (``(speeds,
    lengths, radii)`` on circles), NaN where the model has no steady state."""

    speeds: FloatArray
    lengths: FloatArray
    radii: FloatArray | None
    models: list[str]
    gaps: dict[str, FloatArray]
    rows: list[dict[str, Any]]  # one per point and model: the CSV
    unavailable: dict[str, str]  # "model at V, L[, R]": why

    def csv(self) -> str:
        """``envelope.csv``: a row per point and model (docs/outputs.md)."""
        keys: list[str] = []
        for row in self.rows:
            keys += [k for k in row if k not in keys]
        lines = [",".join(keys)]
        for row in self.rows:
            lines.append(",".join(_cell(row.get(k, "")) for k in keys))
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """The envelope's block of ``fidelity.json``."""
        return {"speeds_m_s": self.speeds.tolist(), "cable_lengths_m": self.lengths.tolist(),
                **({"turn_radii_m": self.radii.tolist()} if self.radii is not None else {}),
                "nu_gap_mimo": {m: _nested(g) for m, g in self.gaps.items()},
                "unavailable": dict(self.unavailable)}


def _nested(values: FloatArray) -> Any:
    """Nested lists with None for NaN (JSON has no NaN)."""
    if values.ndim == 0:
        return float(values) if np.isfinite(values) else None
    return [_nested(v) for v in values]


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def grid_values(name: str, values: Sequence[float] | None, default: Sequence[float]
                ) -> FloatArray:
    """A grid axis: ``values`` as given (finite, > 0, strictly increasing), or the
    default."""
    out = np.asarray(default if values is None else values, dtype=float)
    if out.size == 0 or not np.all(np.isfinite(out)) or not np.all(out > 0) \
            or np.any(np.diff(out) <= 0):
        raise InputError(f"envelope {name} = {list(map(float, out))}: must be finite "
                         "numbers > 0, strictly increasing")
    return out


def envelope(case: Case, speeds: Sequence[float] | None = None,
             lengths: Sequence[float] | None = None, radii: Sequence[float] | None = None,
             calibration: Any = None, reduce: int | None = None,
             scale: Mapping[str, float] | None = None) -> Envelope:
    """Every simple model's nu-gap to the cable at every grid point (module docstring);
    the default grid is :data:`SPEED_FRACTIONS` x :data:`LENGTH_FRACTIONS` of the
    case's speed and length (and its turn radius alone on a circle)."""
    circle = case.tow.circling
    if radii is not None and not circle:
        raise InputError("envelope radii: a plane case has no turn radius (tow.path = "
                         "\"circle\")")
    v = grid_values("speeds", speeds, [f * case.tow.speed for f in SPEED_FRACTIONS])
    big_l = grid_values("lengths", lengths,
                        [f * case.cable.length for f in LENGTH_FRACTIONS])
    r = None
    if circle:
        assert case.tow.turn_radius is not None
        r = grid_values("radii", radii, [case.tow.turn_radius])
    names = ["single", "improved", *(["calibrated"] if calibration is not None else []),
             *(["reduced"] if reduce is not None else [])]
    shape = (v.size, big_l.size) + ((r.size,) if r is not None else ())
    gaps = {m: np.full(shape, np.nan) for m in names}
    rows: list[dict[str, Any]] = []
    unavailable: dict[str, str] = {}
    for index in np.ndindex(*shape):
        point = {"speed_m_s": float(v[index[0]]), "cable_length_m": float(big_l[index[1]])}
        changes: dict[str, Any] = {"tow": {"speed": point["speed_m_s"]},
                                   "cable": {"length": point["cable_length_m"]}}
        if r is not None:
            point["turn_radius_m"] = float(r[index[2]])
            changes["tow"]["turn_radius"] = point["turn_radius_m"]
        at = case.updated(changes)
        where = ", ".join(f"{k} {val:g}" for k, val in point.items())
        try:
            fid = fidelity(at, calibration, reduce, scale)
        except OperatingPointError as exc:  # the cable itself has no steady state there
            for m in names:
                unavailable[f"{m} at {where}"] = str(exc)
            continue
        for m, reason in fid.unavailable.items():
            unavailable[f"{m} at {where}"] = reason
        for m in names:
            if m not in fid.models:
                continue
            f = fid.models[m]
            assert f.nu_gap_mimo is not None
            gaps[m][index] = f.nu_gap_mimo.value
            row: dict[str, Any] = {**point, "model": m, "nu_gap_mimo": f.nu_gap_mimo.value,
                                   "winding_condition_mimo": f.nu_gap_mimo.winding_condition}
            for (i, o), g in f.nu_gap.items():
                row[f"nu_gap_{i}_{o}"] = g.value
            rows.append(row)
    return Envelope(v, big_l, r, names, gaps, rows, unavailable)
