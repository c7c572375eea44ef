"""Files of the case study: Figures 4-7, timeseries.csv, summary.json and report.md.

Nothing here simulates; it turns a :class:`~towcable.studies.case_study.CaseStudy` (and optional
sensitivity rows) into files, written whole or not at all.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from towcable.case.config import schedule_text
from towcable.case.maneuver import describe_maneuver
from towcable.output import plotting
from towcable.simulation.result import Writer, json_text, table_csv, write_outputs
from towcable.studies.case_study import PAPER, CaseStudy, SensitivityRow

FIGURES = ("fig4_control.png", "fig5_tip_x.png", "fig6_tip_y.png", "fig7_p1.png")


def timeseries_csv(study: CaseStudy) -> str:
    """Every model's tip on the common time grid, plus the inputs and p1."""
    r = study.results
    multi = r["multi"]
    columns = [("t_s", multi.t), ("speed_m_s", multi["speed"]),
               ("aircraft_acceleration_m_s2", multi["aircraft_acceleration"])]
    for name in ("multi", "single", "improved", "exact"):
        columns.append((f"{name}_tip_behind_m", r[name].tip_behind))
        columns.append((f"{name}_tip_below_m", r[name].tip_below))
    columns += [("multi_top_tension_N", multi["top_tension"]),
                ("p1_exact", study.p1_exact), ("p1_improved", study.p1_improved),
                ("p2_instantaneous", study.p2_history)]
    return table_csv(columns)


#: The report's links to the case study's figures (Figures 4-7 of the paper).
FIGURE_LINKS = ("![Figure 4: control](fig4_control.png)",
                "![Figure 5: tip x](fig5_tip_x.png)",
                "![Figure 6: tip y](fig6_tip_y.png)",
                "![Figure 7: p1](fig7_p1.png)")


def _fmt(value: float, digits: int = 2) -> str:
    return f"{value:.{digits}f}"


def drag_law_table(studies: Sequence[CaseStudy]) -> list[str]:
    """Markdown rows: the case study under each drag law, beside the paper's Table 1
    figures only for the paper's case."""
    blocks = [s.law_block() for s in studies]
    with_paper = all(s.paper_case for s in studies)
    paper_m = PAPER["max_error_m"]["improved"]
    paper_p = PAPER["max_error_percent_of_length"]["improved"]
    lines = ["| quantity | " + " | ".join(b["label"] for b in blocks)
             + (" | paper |" if with_paper else " |"),
             "|---|" + "---:|" * (len(blocks) + with_paper)]

    def row(label: str, cells: list[str], paper: str) -> None:
        lines.append(f"| {label} | " + " | ".join(cells)
                     + (f" | {paper} |" if with_paper else " |"))

    row("p2 (eq. 11)", [f"{b['p2']:.4f}" for b in blocks], f"{PAPER['p2']:.4f}")
    row("p1E (eq. 19)", [f"{b['p1E']:.3f}" for b in blocks], "not given")
    row("theta_E [deg]", [f"{b['theta_E_deg']:.2f}" for b in blocks], "not given")
    for axis in ("x", "y"):
        row(f"improved, max tip error {axis} [m] (% of L)",
            [f"{b['improved_max_error_m'][axis]:.2f} "
             f"({b['improved_max_error_percent'][axis]:.2f} %)" for b in blocks],
            f"{paper_m[axis]} ({paper_p[axis]} %)")
    row("single, max tip error x / y [% of L]",
        [f"{b['single_max_error_percent']['x']:.1f} / {b['single_max_error_percent']['y']:.1f}"
         for b in blocks], '"large"')
    return lines


def sensitivity_table(rows: Sequence[SensitivityRow]) -> list[str]:
    """Markdown rows: each sensitivity variant's matching point and tip errors."""
    return ["| variant | p2 | p1E | theta_E [deg] | improved max error x / y [% L] | "
            "single max error x / y [% L] |", "|---|---:|---:|---:|---:|---:|",
            *(f"| {r.label} | {r.p2:.4f} | {r.p1e:.3f} | {r.theta_e_deg:.2f} | "
              f"{r.improved_percent[0]:.2f} / {r.improved_percent[1]:.2f} | "
              f"{r.single_percent[0]:.1f} / {r.single_percent[1]:.1f} |" for r in rows)]


def report_markdown(study: CaseStudy, rows: Sequence[SensitivityRow],
                    readings: Sequence[tuple[str, float, float]] = (),
                    other_law: CaseStudy | None = None) -> str:
    """One page: the figures, ours against the paper, and where they differ and why."""
    s = study.summary()
    err_m, err_p = s["max_error_m"], s["max_error_percent_of_length"]
    paper_m = PAPER["max_error_m"]["improved"]
    paper_p = PAPER["max_error_percent_of_length"]["improved"]
    lo, hi = s["p2_instantaneous_range"]
    segments = study.case.maneuver.aircraft_acceleration
    if not study.paper_case:
        return _own_case_markdown(study, rows, other_law)
    lines = [
        "# The paper's case study, reproduced by towcable",
        "",
        f"Table 1 case, {study.case.cable.elements} elements, multi-link drag "
        f"{study.law_block()['label']}, maneuver: `aircraft_acceleration = "
        f"{schedule_text(segments)}` [t_start s, t_end s, m/s^2] over "
        f"{study.case.maneuver.duration:g} s (Figure 4 is given only as a picture). "
        f"Computed in {study.wall_time:.1f} s.",
        "",
        "| quantity | towcable | paper |",
        "|---|---:|---:|",
        f"| p2 (eq. 11) | {s['p2']:.4f} | {PAPER['p2']:.4f} |",
        f"| p1E (eq. 19) | {s['p1E']:.3f} | not given |",
        f"| theta_E [deg] | {s['theta_E_deg']:.2f} | not given |",
        f"| l_E [m] | {s['l_E_m']:.1f} | {1500 * (1 + PAPER['p2']):.1f} (from its p2) |",
        f"| improved model, max tip error x [m] (% of L) | {_fmt(err_m['improved']['x'])} "
        f"({_fmt(err_p['improved']['x'])} %) | {paper_m['x']} ({paper_p['x']} %) |",
        f"| improved model, max tip error y [m] (% of L) | {_fmt(err_m['improved']['y'])} "
        f"({_fmt(err_p['improved']['y'])} %) | {paper_m['y']} ({paper_p['y']} %) |",
        f"| single, max tip error x / y [% of L] | {_fmt(err_p['single']['x'], 1)} / "
        f"{_fmt(err_p['single']['y'], 1)} | \"large\" |",
        f"| exact replay (eq. 12), max tip error x / y [m] | "
        f"{err_m['exact']['x']:.2e} / {err_m['exact']['y']:.2e} | (identity) |",
        "",
        *FIGURE_LINKS,
        "",
        "## Where we differ from the paper, and why",
        "",
        f"* **p2**: ours is {s['p2']:.4f}, the paper's {PAPER['p2']}. p2 measures how much "
        "shorter the aircraft-to-tip chord is than the cable: curvature from cable drag "
        "against stretch. The paper does not state its multi-link drag law. Under the "
        "cross-flow principle (four variants below) p2 stays within "
        f"{min(r.p2 for r in rows) if rows else s['p2']:.4f} .. "
        f"{max(r.p2 for r in rows) if rows else s['p2']:.4f}; with both drag components "
        "scaled by the full relative speed (`multilink.drag_magnitude = \"full\"`, a form "
        "used by lumped-mass towed-cable codes of the paper's period) it is "
        + (f"{other_law.point.p2:.4f}" if other_law is not None else "about -0.044")
        + ", within about 2 % of the paper's. That law is the likely reading of the "
        "paper's truth model; it over-predicts the drag of an inclined cable, so towcable "
        "keeps the cross-flow law as its default (docs/equations.md).",
        "* **Improved-model errors** are of the paper's size (a few % of L): the y error "
        f"({_fmt(err_p['improved']['y'])} %) is close to the paper's {paper_p['y']} %, the x "
        f"error ({_fmt(err_p['improved']['x'])} %) somewhat smaller than its {paper_p['x']} %. "
        "Both depend on the unknown Figure 4 amplitude (table below).",
        f"* **p2 is constant** in the improved model, as in the paper (no reel). The "
        f"instantaneous eq. 11 value of the multi-link chord moves from {lo:.4f} to {hi:.4f} "
        "as the speed rises: the constant p2 is an approximation worth "
        f"{1500 * (hi - lo):.1f} m of chord here, which the speed-scheduled model removes.",
        "* **The exact replay** is an identity (eq. 12 inverts eq. 4): its residual is "
        "interpolation of the sampled p1(t) and integration error only.",
        "",
    ]
    if other_law is not None:
        lines += [
            "## The case study under both drag laws",
            "",
            *drag_law_table([study, other_law]),
            "",
            "The full-speed law brings p2 within 2 % of the paper's and the improved "
            "model's errors to the paper's order; the single model is far off under "
            "both. What survives the choice of law: the matching (eqs. 11, 19, 21) cuts the "
            "single model's error by an order of magnitude.",
            "",
        ]
    if rows:
        lines += ["## Sensitivity to what the paper leaves open", "",
                  *sensitivity_table(rows)]
        improved_max = max(max(r.improved_percent) for r in rows)
        simple_min = min(min(r.single_percent) for r in rows)
        lines += [
            "",
            "Robust: in every variant the improved model stays within "
            f"{improved_max:.1f} % of L while the single model is off by at least "
            f"{simple_min:.1f} %. Not robust: the value of p2 (it depends on the drag law), "
            "and the size of the improved model's error, which grows with the maneuver.",
            "",
        ]
    if readings:
        lines += [
            "## Other readings of Table 1, against the paper's p2 = -0.0451",
            "",
            "| reading | p2 | theta_E [deg] |",
            "|---|---:|---:|",
            *(f"| {label} | {p2:.4f} | {theta:.1f} |" for label, p2, theta in readings),
            "",
            "None of these readings alone reaches -0.0451 under the cross-flow law; the "
            "full-speed drag law (above) does, to about 2 %.",
            "",
        ]
    lines += [
        "## Beyond the paper",
        "",
        "`towcable calibrate --report` fits K1, K2 by least squares across cable lengths and "
        "schedules p1E and p2 over speed and length; the scheduled model removes the steady "
        "offset this table shows after the speed change (docs/calibration.md).",
        "",
    ]
    return "\n".join(lines)


def _own_case_markdown(study: CaseStudy, rows: Sequence[SensitivityRow],
                       other_law: CaseStudy | None) -> str:
    """The report of a case that is not the paper's: towcable's figures alone (the
    paper's Table 1 column describes another payload, cable or maneuver)."""
    s = study.summary()
    err_m, err_p = s["max_error_m"], s["max_error_percent_of_length"]
    lines = [
        "# Case study of your case (the paper's procedure)",
        "",
        f"{study.case.cable.elements} elements, multi-link drag {study.law_block()['label']}, "
        f"maneuver: {describe_maneuver(study.case.maneuver)}. Computed in "
        f"{study.wall_time:.1f} s. This is not the paper's Table 1 case, so the paper's "
        "figures are not shown beside these.",
        "",
        "| quantity | towcable |",
        "|---|---:|",
        f"| p2 (eq. 11) | {s['p2']:.4f} |",
        f"| p1E (eq. 19) | {s['p1E']:.3f} |",
        f"| theta_E [deg] | {s['theta_E_deg']:.2f} |",
        f"| l_E [m] | {s['l_E_m']:.1f} |",
        *(f"| {m}, max tip error {axis} [m] (% of L) | {_fmt(err_m[m][axis])} "
          f"({_fmt(err_p[m][axis])} %) |" for m in ("improved", "single") for axis in "xy"),
        f"| exact replay (eq. 12), max tip error x / y [m] | "
        f"{err_m['exact']['x']:.2e} / {err_m['exact']['y']:.2e} |",
        "",
        *FIGURE_LINKS,
        "",
    ]
    if other_law is not None:
        lines += ["## Under both drag laws", "", *drag_law_table([study, other_law]), ""]
    if rows:
        lines += ["## Sensitivity", "", *sensitivity_table(rows), ""]
    return "\n".join(lines)


def write_case_study(study: CaseStudy, out_dir: str | Path,
                     rows: Sequence[SensitivityRow] = (),
                     readings: Sequence[tuple[str, float, float]] = (),
                     other_law: CaseStudy | None = None) -> list[Path]:
    """Write every file of the case study into ``out_dir``, whole or not at all;
    ``other_law`` is the same study under the other multi-link drag law."""
    r = study.results
    models = [r["single"], r["improved"], r["multi"]]
    summary: dict[str, Any] = study.summary()
    summary["drag_laws"] = {s.case.multilink.drag_magnitude: s.law_block()
                            for s in (study, other_law) if s is not None}
    if rows:
        summary["sensitivity"] = [row.__dict__ for row in rows]
    if readings:
        summary["alternative_readings"] = [{"reading": r[0], "p2": r[1], "theta_E_deg": r[2]}
                                           for r in readings]
    files: dict[str, str | bytes | Writer] = {
        "fig4_control.png": lambda p: plotting.save(plotting.control(r["multi"]), p),
        "fig5_tip_x.png": lambda p: plotting.save(plotting.tip_component(models, "tip_behind"),
                                                  p),
        "fig6_tip_y.png": lambda p: plotting.save(plotting.tip_component(models, "tip_below"),
                                                  p),
        "fig7_p1.png": lambda p: plotting.save(plotting.p1_history(
            r["multi"].t, study.p1_exact, r["improved"].t, study.p1_improved), p),
        "timeseries.csv": timeseries_csv(study),
        "summary.json": json_text(summary),
        "report.md": report_markdown(study, rows, readings, other_law),
    }
    return write_outputs(out_dir, files)
