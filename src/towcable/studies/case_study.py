"""The paper's case study (Table 1, Figures 4-7) end to end, and its sensitivity.

:func:`run_case_study` runs the multi-link model, matches the simple model to its
equilibrium (eqs. 11, 19), runs the unadjusted, improved (eq. 21) and exact-replay
(eq. 12) simple models through the same maneuver and measures their tip errors.
:func:`sensitivity` repeats the matching under the choices the paper leaves open (the
multi-link drag law, the size of the Figure 4 maneuver).  Writing files is
:mod:`towcable.output.report`'s job.

The default maneuver (the paper gives Figure 4 only as a picture): +0.5 m/s^2 from
t = 10 s to 30 s (45 -> 55 m/s), then hold until t = 300 s, by which time the tip has
settled (``towcable params`` shows it; a case file overrides it).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.errors import RunError
from towcable.matching import plane as matching
from towcable.registry import make_system
from towcable.simulation.result import Result
from towcable.simulation.simulate import SimulationOptions, simulate
from towcable.statics.equilibria import multi_link_equilibrium

FloatArray = NDArray[np.float64]

#: What the paper reports for its case study (section 4).
PAPER: dict[str, Any] = {
    "p2": -0.0451,
    "max_error_m": {"improved": {"x": 39.77, "y": 41.03}},
    "max_error_percent_of_length": {"improved": {"x": 2.65, "y": 2.74}},
}

#: Sampling of the case study: fine enough that the exact replay's interpolated p1(t) is
#: far inside its 0.05 m budget (0.5 s gives 2.5 mm, 0.1 s gives 0.1 mm).
CASE_STUDY_OPTIONS = SimulationOptions(rtol=1e-9, atol=1e-9, output_interval=0.1)

SIMPLE_MODELS = ("single", "improved", "exact")
#: Keys renamed in 0.3 (one name per model): old summary.json key -> the model's name.
#: summary.json writes the old keys beside the new ones for this release.
RENAMED_KEYS = {"simple": "single"}

Progress = Callable[[str], None]


@dataclass(frozen=True)
class CaseStudy:
    """Everything the case study computed; plain data, ready to be written."""

    case: Case
    point: matching.MatchPoint
    results: dict[str, Result]
    p1_exact: FloatArray
    p1_improved: FloatArray
    p2_history: FloatArray
    errors: dict[str, dict[str, dict[str, float]]]
    wall_time: float

    def summary(self) -> dict[str, Any]:
        """The summary.json content (see the README for each key)."""
        by_unit: dict[str, dict[str, dict[str, float]]] = {
            "max_error_m": {}, "max_error_percent_of_length": {}}
        for model, err in self.errors.items():
            by_unit["max_error_m"][model] = err["m"]
            by_unit["max_error_percent_of_length"][model] = err["percent"]
        for old, new in RENAMED_KEYS.items():  # readable for a release (CHANGELOG)
            for block in by_unit.values():
                block[old] = block[new]
        paper = {"paper_case": self.paper_case, **({"paper": PAPER} if self.paper_case else {})}
        return {
            "p2": self.point.p2,
            "p1E": self.point.p1e,
            "theta_E_deg": float(np.degrees(self.point.theta)),
            "l_E_m": self.point.chord_length,
            **by_unit,
            **paper,
            "p2_instantaneous_range": [float(self.p2_history.min()),
                                       float(self.p2_history.max())],
            "cable_length_m": self.case.cable.length,
            "maneuver": self.case.maneuver.model_dump(mode="json"),
            "multilink": self.case.multilink.model_dump(mode="json"),
            "runs": {name: {"success": r.success, "message": r.message,
                            "wall_time_s": r.wall_time, "rhs_evaluations": r.nfev}
                     for name, r in self.results.items()},
            "wall_time_s": self.wall_time,
        }


    def law_block(self) -> dict[str, Any]:
        """The case study's figures under this study's drag law, for a per-law table."""
        return {
            "drag_magnitude": self.case.multilink.drag_magnitude,
            "label": DRAG_LAW_LABELS[self.case.multilink.drag_magnitude],
            "p2": self.point.p2,
            "p1E": self.point.p1e,
            "theta_E_deg": float(np.degrees(self.point.theta)),
            "l_E_m": self.point.chord_length,
            "improved_max_error_m": self.errors["improved"]["m"],
            "improved_max_error_percent": self.errors["improved"]["percent"],
            "single_max_error_m": self.errors["single"]["m"],
            "single_max_error_percent": self.errors["single"]["percent"],
            # the 0.2 names, readable for a release
            "simple_max_error_m": self.errors["single"]["m"],
            "simple_max_error_percent": self.errors["single"]["percent"],
        }

    @property
    def paper_case(self) -> bool:
        """True if this is the paper's case: Table 1 (any multi-link drag law or element
        count) flying the case study's maneuver (any duration).  Only then are the
        paper's figures set beside towcable's."""
        return is_paper_case(self.case)


def is_paper_case(case: Case) -> bool:
    """Table 1 and the case study's maneuver (see :attr:`CaseStudy.paper_case`)."""
    table1 = Case()
    same = all(getattr(case, name) == getattr(table1, name) for name in
               ("payload", "environment", "tow", "matching", "singlelink"))
    cable = case.cable.model_copy(update={"elements": table1.cable.elements})
    flown = case.maneuver.model_copy(update={"duration": table1.maneuver.duration})
    return same and cable == table1.cable and flown == table1.maneuver


#: The multi-link drag laws the case study is shown under (``multilink.drag_magnitude``).
DRAG_LAW_LABELS = {"normal": "cross-flow (default)", "full": "full-speed (paper-matching)"}


def other_drag_law(case: Case) -> Case:
    """The same case under the other drag magnitude law."""
    other = "full" if case.multilink.drag_magnitude == "normal" else "normal"
    return case.updated({"multilink": {"drag_magnitude": other}})


class CaseStudyFailed(RunError):
    """One of the runs failed; the message says which and why."""


def _checked(result: Result) -> Result:
    if not result.success:
        raise CaseStudyFailed(f"{result.model} run failed: {result.message}")
    return result


def run_case_study(case: Case, options: SimulationOptions = CASE_STUDY_OPTIONS,
                   progress: Progress | None = None) -> CaseStudy:
    """Run the four models through ``case`` and match them (eqs. 11-21)."""
    case.require_plane("the case study (the paper's plane matching)")
    started = time.perf_counter()
    say = progress or (lambda _: None)
    say("multi-link run")
    multi = _checked(simulate(make_system(case, "multi"), options=options))
    point = matching.match_equilibrium(case)
    say("simple, improved and exact-replay runs")
    results = {
        "multi": multi,
        "single": _checked(simulate(make_system(case, "single"), options=options)),
        "improved": _checked(simulate(matching.improved_system(case, point), options=options)),
        "exact": _checked(simulate(matching.exact_system(case, multi), options=options)),
    }
    p1_exact, rates = matching.exact_p1_history(case, multi)
    errors = {m: matching.max_errors(results[m], multi, case.cable.length)
              for m in SIMPLE_MODELS}
    return CaseStudy(
        case=case, point=point, results=results, p1_exact=p1_exact,
        p1_improved=results["improved"]["p1"],
        p2_history=rates.length / case.cable.length - 1.0,
        errors=errors, wall_time=time.perf_counter() - started,
    )


@dataclass(frozen=True)
class SensitivityRow:
    """One variant of the case study: what changed, p2, p1E and the errors [m, %]."""

    label: str
    p2: float
    p1e: float
    theta_e_deg: float
    improved_percent: tuple[float, float]
    single_percent: tuple[float, float]


def _variant(case: Case, label: str, options: SimulationOptions) -> SensitivityRow:
    multi = _checked(simulate(make_system(case, "multi"), options=options))
    point = matching.match_equilibrium(case)
    improved = _checked(simulate(matching.improved_system(case, point), options=options))
    single = _checked(simulate(make_system(case, "single"), options=options))
    e_imp = matching.max_errors(improved, multi, case.cable.length)["percent"]
    e_single = matching.max_errors(single, multi, case.cable.length)["percent"]
    return SensitivityRow(label, point.p2, point.p1e, float(np.degrees(point.theta)),
                          (e_imp["x"], e_imp["y"]), (e_single["x"], e_single["y"]))


def sensitivity(case: Case, options: SimulationOptions | None = None,
                progress: Progress | None = None) -> list[SensitivityRow]:
    """The case study under each drag law and three maneuver sizes."""
    opts = options or SimulationOptions(rtol=1e-8, atol=1e-8, output_interval=0.5)
    say = progress or (lambda _: None)
    rows = []
    for evaluation in ("midpoint", "nodes"):
        for area in ("diameter", "perimeter"):
            label = f"drag at {evaluation}, tangential on {area}"
            say(f"sensitivity: {label}")
            variant = case.updated({"multilink": {"drag_evaluation": evaluation,
                                                  "tangential_area": area}})
            rows.append(_variant(variant, label, opts))
    segments = case.maneuver.aircraft_acceleration
    if segments.kind == "segments" and segments.segments:
        for scale in (0.5, 2.0):
            label = f"maneuver x{scale:g} (speed step x{scale:g})"
            say(f"sensitivity: {label}")
            scaled = [[a, b, v * scale] for a, b, v in segments.segments]
            variant = case.updated({"maneuver": {"aircraft_acceleration": {
                "kind": "segments", "segments": scaled}}})
            rows.append(_variant(variant, label, opts))
    return rows


#: Other readings of Table 1 (and modelling choices) tried against the paper's p2.
ALTERNATIVE_READINGS: dict[str, dict[str, dict[str, float]]] = {
    "payload 0.75 read as a diameter [m]": {"payload": {"drag_area": 0.25 * 3.141592653589793
                                                        * 0.75**2}},
    "cable 100x stiffer (no stretch)": {"cable": {"youngs_modulus": 1.2e13}},
    "cable diameter 3 mm": {"cable": {"diameter": 0.003}},
    "normal drag coefficient doubled": {"cable": {"normal_drag_coefficient": 2.2}},
    "no payload drag": {"payload": {"drag_coefficient": 0.0}},
}


def alternative_readings(case: Case) -> list[tuple[str, float, float]]:
    """``(label, p2, theta_E [deg])`` of the static match under other readings."""
    rows = []
    for label, change in ALTERNATIVE_READINGS.items():
        variant = case.updated(change)
        eq = multi_link_equilibrium(variant)  # p2 needs only the statics (eq. 11)
        rows.append((label, matching.p2_from_equilibrium(eq.chord_length,
                                                         variant.cable.length),
                     float(np.degrees(eq.theta))))
    return rows
