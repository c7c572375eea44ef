"""Each fixed design's certificate over a grid of speed x cable length
(``towcable control --envelope``, docs/control.md).

A design is made once, at the case's steady tow.  At every grid point the cable is
linearised afresh there, and the design's loop is checked against it
(:func:`towcable.control.certificate.certificate_at`): the nu-gap from the design model
(at the design point) to the cable at the point, ``certified = b > nu_gap`` with the
design's own margin ``b``, and whether the loop closed on the cable there is stable.
The controller works in deviations from the steady tow it starts in, so at each point it
is taken about that point's steady tip.  A point where the cable has no steady tow is
NaN, with the reason kept.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.analysis.envelope import LENGTH_FRACTIONS, SPEED_FRACTIONS, grid_values
from towcable.case.case import Case
from towcable.case.errors import InputError, OperatingPointError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CertificateEnvelope:
    """Per design, over ``(speeds, lengths)``: the gap to the cable, certified (1/0) and
    stable on the cable (1/0), NaN where the cable has no steady tow."""

    speeds: FloatArray
    lengths: FloatArray
    margins: dict[str, float]  # each design's b(P, K), at the design point
    gaps: dict[str, FloatArray]
    certified: dict[str, FloatArray]
    stable: dict[str, FloatArray]
    unavailable: dict[str, str]

    def csv(self) -> str:
        """``certificate_envelope.csv``: a row per point and design (docs/outputs.md)."""
        lines = ["speed_m_s,cable_length_m,design,stability_margin,nu_gap,certified,"
                 "stable_on_cable"]
        for name, gap in self.gaps.items():
            for i, v in enumerate(self.speeds):
                for j, length in enumerate(self.lengths):
                    if not np.isfinite(gap[i, j]):
                        continue
                    lines.append(f"{v!r},{length!r},{name},{self.margins[name]!r},"
                                 f"{gap[i, j]!r},{bool(self.certified[name][i, j])},"
                                 f"{bool(self.stable[name][i, j])}")
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """The envelope's block of ``summary.json``."""
        def nested(values: FloatArray, as_bool: bool = False) -> list[list[Any]]:
            return [[None if not np.isfinite(x) else (bool(x) if as_bool else float(x))
                     for x in row] for row in values]

        return {"speeds_m_s": self.speeds.tolist(), "cable_lengths_m": self.lengths.tolist(),
                "designs": {name: {"stability_margin": self.margins[name],
                                   "nu_gap": nested(self.gaps[name]),
                                   "certified": nested(self.certified[name], True),
                                   "stable_on_cable": nested(self.stable[name], True)}
                            for name in self.gaps},
                "unavailable": dict(self.unavailable)}


def certificate_envelope(case: Case, designs: Mapping[str, Any],
                         speeds: Sequence[float] | None = None,
                         lengths: Sequence[float] | None = None) -> CertificateEnvelope:
    """Every design's certificate at every grid point (module docstring); the default grid
    is :data:`~towcable.analysis.envelope.SPEED_FRACTIONS` x
    :data:`~towcable.analysis.envelope.LENGTH_FRACTIONS` of the case's speed and length."""
    from towcable.control.certificate import certificate_at, design_margin, loop_on
    from towcable.control.linearize import linearize

    v = grid_values("speeds", speeds, [f * case.tow.speed for f in SPEED_FRACTIONS])
    big_l = grid_values("lengths", lengths, [f * case.cable.length for f in LENGTH_FRACTIONS])
    aircraft = "thrust" in case.control.inputs  # a thrust design's cable carries it
    nominal = linearize(case, "multi", aircraft=aircraft)
    margins = {name: design_margin(loop_on(d, nominal)) for name, d in designs.items()}
    shape = (v.size, big_l.size)
    gaps = {name: np.full(shape, np.nan) for name in designs}
    certified = {name: np.full(shape, np.nan) for name in designs}
    stable = {name: np.full(shape, np.nan) for name in designs}
    unavailable: dict[str, str] = {}
    for i, j in np.ndindex(*shape):
        at = case.updated({"tow": {"speed": float(v[i])},
                           "cable": {"length": float(big_l[j])}})
        try:
            cable = linearize(at, "multi", aircraft=aircraft)
        except (OperatingPointError, InputError) as exc:  # no tow, or no trim, there
            unavailable[f"speed {v[i]:g}, cable_length {big_l[j]:g}"] = str(exc)
            continue
        for name, design in designs.items():
            verdict = certificate_at(loop_on(design, cable), margins[name])
            gaps[name][i, j] = verdict["nu_gap"]
            certified[name][i, j] = float(verdict["certified"])
            stable[name][i, j] = float(verdict["stable_on_cable"])
    return CertificateEnvelope(v, big_l, margins, gaps, certified, stable, unavailable)
