"""Figures from results; nothing here simulates.

Every function takes finished :class:`~towcable.simulation.result.Result` objects (or arrays) and
returns a matplotlib ``Figure`` built with the object API (no pyplot, no global state,
no display needed: PNGs are rendered by Agg).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from towcable.simulation.result import Result

#: Okabe-Ito colours (colour-blind safe), each with its own line style so that the models
#: stay apart in greyscale print.  Labels start with the model's name, as on the CLI.
MODEL_COLOURS = {"single": "#D55E00", "improved": "#0072B2", "multi": "#009E73",
                 "exact": "#000000", "calibrated": "#CC79A7", "fitted": "#E69F00",
                 "reduced": "#56B4E9"}
MODEL_STYLES = {"single": "--", "improved": "-.", "multi": "-", "exact": ":",
                "calibrated": (0, (5, 1, 1, 1)), "fitted": (0, (1, 1)),
                "reduced": (0, (3, 1))}
MODEL_LABELS = {"single": "single (unadjusted single-link)",
                "improved": "improved (eq. 21)", "multi": "multi (multi-link truth)",
                "exact": "exact (eq. 12 replay)", "calibrated": "calibrated (speed-scheduled)",
                "fitted": "fitted (fitted K1, K2)",
                "reduced": "reduced (balanced truncation)",
                "turn_matched": "turn-matched (orbit-matched pendulum)"}


def model_colour(name: str) -> str:
    """The model's colour in every figure."""
    return MODEL_COLOURS.get(name, "grey")


def model_label(name: str) -> str:
    """The model's legend label."""
    return MODEL_LABELS.get(name, name)


def model_style(name: str) -> object:
    """The model's line style."""
    return MODEL_STYLES.get(name, "-")


def maneuver_spans(result: Result) -> list[tuple[float, float]]:
    """Time spans [s] where an input (aircraft or reel acceleration) is not zero."""
    import numpy as np

    active = np.zeros(result.t.size, dtype=bool)
    for name in ("aircraft_acceleration", "reel_acceleration"):
        if name in result.outputs:
            active |= np.abs(np.asarray(result[name])) > 0
    spans: list[tuple[float, float]] = []
    start = None
    for k, on in enumerate(active):
        if on and start is None:
            start = float(result.t[max(k - 1, 0)])
        if not on and start is not None:
            spans.append((start, float(result.t[k])))
            start = None
    if start is not None:
        spans.append((start, float(result.t[-1])))
    return spans


def _mark_maneuver(ax: object, result: Result) -> None:
    for k, (a, b) in enumerate(maneuver_spans(result)):
        ax.axvspan(a, b, color="0.85", zorder=0,  # type: ignore[attr-defined]
                   label="maneuver (inputs on)" if k == 0 else None)


def tip_trajectory(results: Sequence[Result]) -> Figure:
    """Tip below against tip behind, with the aircraft at the origin."""
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.subplots()
    for r in results:
        ax.plot(r.tip_behind, r.tip_below, color=model_colour(r.model),
                linestyle=model_style(r.model), label=model_label(r.model))
        ax.plot(r.tip_behind[0], r.tip_below[0], "o", color=model_colour(r.model))
    ax.invert_yaxis()
    ax.set_xlabel("tip behind aircraft [m]")
    ax.set_ylabel("tip below aircraft [m]")
    ax.set_title("Cable tip trajectory (o: start)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def tip_component(results: Sequence[Result], component: str) -> Figure:
    """One tip coordinate over time (``tip_behind`` or ``tip_below``), as Figures 5-6."""
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    if results:
        _mark_maneuver(ax, results[0])
    for r in results:
        ax.plot(r.t, r[component], color=model_colour(r.model), linestyle=model_style(r.model),
                label=model_label(r.model))
    label = "behind" if component == "tip_behind" else "below"
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"tip {label} aircraft [m]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def control(result: Result) -> Figure:
    """Aircraft acceleration and speed over time, as Figure 4."""
    fig = Figure(figsize=(7, 5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for ax in (ax1, ax2):
        _mark_maneuver(ax, result)
    ax1.plot(result.t, result["aircraft_acceleration"], color="black")
    ax1.set_ylabel("aircraft acceleration [m/s$^2$]")
    ax2.plot(result.t, result["speed"], color="black")
    ax2.set_ylabel("speed [m/s]")
    ax2.set_xlabel("time [s]")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    return fig


def p1_history(t_exact: ArrayLike, p1_exact: ArrayLike,
               t_pred: ArrayLike, p1_pred: ArrayLike) -> Figure:
    """Exact p1(t) (eq. 12) and the eq. 21 prediction, as Figure 7."""
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    ax.plot(t_exact, p1_exact, color=MODEL_COLOURS["multi"], label="exact p1 (eq. 12, "
            "multi-link)")
    ax.plot(t_pred, p1_pred, color=MODEL_COLOURS["improved"], linestyle="-.",
            label="predicted p1 (eq. 21)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("p1 [-]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def mode_shapes(static_behind: ArrayLike, static_below: ArrayLike,
                shapes: Sequence[tuple[str, ArrayLike]], scale: float,
                notes: Sequence[str] = ()) -> Figure:
    """Mode shapes drawn on the static cable: ``shapes`` are ``(label, (n + 1, 2)
    displacements behind/below)``, scaled by ``scale`` metres; ``notes`` (e.g. each
    model's swing) are written in a box beside them."""
    import numpy as np

    fig = Figure(figsize=(6, 6), layout="constrained")
    ax = fig.subplots()
    x0, z0 = np.asarray(static_behind), np.asarray(static_below)
    ax.plot(x0, z0, color="black", linewidth=2, label="static shape")
    styles = ["-", "--", "-.", ":"]
    for k, (label, shape) in enumerate(shapes):
        d = np.asarray(shape)
        ax.plot(x0 + scale * d[:, 0], z0 + scale * d[:, 1], linestyle=styles[k % 4],
                label=label)
    ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("behind aircraft [m]")
    ax.set_ylabel("below aircraft [m]")
    ax.set_title(f"Cable modes (displacements x {scale:g} m)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper right")
    if notes:
        ax.text(0.02, 0.02, "\n".join(notes), transform=ax.transAxes, fontsize="small",
                va="bottom", ha="left", bbox={"facecolor": "white", "alpha": 0.8})
    return fig


def closed_loop(t_ref: ArrayLike, reference: ArrayLike,
                runs: Sequence[tuple[str, Result]], quantity: str, ylabel: str,
                step_time: float | None = None, settle_band: float | None = None) -> Figure:
    """One closed-loop quantity over time for several (label, run) pairs; for
    ``tip_below``, the change from each run's start beside the commanded step, with the
    settling band (``settle_band`` metres about the command) shaded; the step time
    marked."""
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    styles = ["-", "--", "-.", ":"]
    colours = ["#0072B2", "#0072B2", "#D55E00", "#D55E00"]  # colour-blind safe pairs
    import numpy as np

    relative = quantity == "tip_below"  # each run from its own steady tow
    if relative:
        ref = np.asarray(reference)
        ax.plot(t_ref, ref - ref[0], color="black", linewidth=1, label="command")
        if settle_band is not None:
            ax.fill_between(t_ref, ref - ref[0] - settle_band, ref - ref[0] + settle_band,
                            color="grey", alpha=0.25, linewidth=0,
                            label=f"settling band (+-{settle_band:g} m)")
    for k, (label, run) in enumerate(runs):
        if quantity in run.outputs:
            values = run[quantity] - (run[quantity][0] if relative else 0.0)
            ax.plot(run.t, values, linestyle=styles[k % 4], color=colours[k % 4],
                    label=label)
    if step_time is not None:
        ax.axvline(step_time, color="grey", linewidth=0.8, linestyle=":")
    if quantity == "tip_below":
        ax.invert_yaxis()
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def plan_controls(t: ArrayLike, controls: ArrayLike, flown: Result,
                  thrust: bool = False) -> Figure:
    """Planned controls (steps) and those the tracking LQR applied on the cable: the
    aircraft's acceleration, or with ``thrust`` its thrust command, and the reel's."""
    import numpy as np

    fig = Figure(figsize=(7, 5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    c = np.asarray(controls)
    first = (("thrust_command", "thrust command [kN]", 1e-3) if thrust
             else ("aircraft_acceleration", "aircraft acceleration [m/s$^2$]", 1.0))
    for ax, row, (name, label, scale) in ((axes[0], 0, first),
                                          (axes[1], 1, ("reel_acceleration",
                                                        "reel acceleration [m/s$^2$]", 1.0))):
        ax.step(t, scale * c[row], where="post", color="black", label="plan")
        ax.step(flown.t, scale * flown[name], where="post", color=MODEL_COLOURS["multi"],
                linestyle="--", label="applied on the cable (tracking LQR)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="small")
    axes[1].set_xlabel("time [s]")
    return fig


def tip_paths(runs: Sequence[tuple[str, Result]], target: ArrayLike) -> Figure:
    """Tip paths (below against behind) of several runs, and the target."""
    import numpy as np

    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.subplots()
    styles = [("#0072B2", "-."), ("#D55E00", ":"), ("#009E73", "-")]
    for (label, run), (colour, style) in zip(runs, styles, strict=False):
        ax.plot(run.tip_behind, run.tip_below, color=colour, linestyle=style, label=label)
    goal = np.asarray(target)
    ax.plot(goal[0], goal[1], marker="x", color="black", markersize=10, linestyle="none",
            label="target")
    ax.invert_yaxis()
    ax.set_xlabel("tip behind aircraft [m]")
    ax.set_ylabel("tip below aircraft [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def sweep_figure(rows: Sequence[dict[str, Any]], keys: Sequence[str],
                 figures: Sequence[str], labels: Mapping[str, str] | None = None) -> Figure:
    """A sweep at a glance: each figure against each swept key (a grid of scatter plots)
    and, beside it, each key's Spearman rank correlation with each figure (the
    sensitivity ranking of a Monte Carlo).  ``labels`` give the axes' names with units
    (default: the names themselves)."""
    names = dict(labels or {})

    def label(name: str) -> str:
        return names.get(name, name)

    import numpy as np
    from scipy.stats import spearmanr

    good = [r for r in rows if r.get("success")]
    shown = [f for f in figures if any(np.isfinite(float(r[f])) for r in good)][:6]
    fig = Figure(figsize=(3.0 * len(keys) + 3.5, 2.4 * max(len(shown), 1)),
                 layout="constrained")
    axes = fig.subplots(max(len(shown), 1), len(keys) + 1, squeeze=False)
    for i, name in enumerate(shown):
        y = np.array([float(r[name]) for r in good])
        rho = []
        for j, key in enumerate(keys):
            x = np.array([float(r[key]) for r in good])
            ax = axes[i, j]
            ax.plot(x, y, "o", markersize=3, color="#0072B2", alpha=0.7)
            ax.grid(True, alpha=0.3)
            if i == len(shown) - 1:
                ax.set_xlabel(label(key))
            if j == 0:
                ax.set_ylabel(label(name))
            rho.append(float(spearmanr(x, y).statistic) if np.ptp(x) > 0 else 0.0)
        order = np.argsort(np.abs(rho))
        bars = axes[i, -1]
        bars.barh([keys[k] for k in order], [rho[k] for k in order], color="#D55E00")
        bars.set_xlim(-1, 1)
        bars.axvline(0, color="black", linewidth=0.8)
        bars.set_title("rank correlation" if i == 0 else "", fontsize="small")
    return fig


def save(fig: Figure, path: object) -> None:
    """Write a figure as PNG."""
    fig.savefig(path, dpi=120, format="png")  # type: ignore[arg-type]


def gust_psd(frequency: ArrayLike, psd: Mapping[str, ArrayLike],
             predicted: Mapping[str, tuple[ArrayLike, ArrayLike]],
             title: str = "tip motion in turbulence: simple models against the truth",
             predicted_label: str = "linear prediction") -> Figure:
    """Tip-below PSDs of a gust study: each model's Monte Carlo (Welch, mean over
    seeds) and the simple models' linear predictions (thin lines) [m^2/Hz]."""
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for name, values in psd.items():
        ax.loglog(frequency[1:], values[1:], color=model_colour(name),  # type: ignore[index]
                  linestyle=model_style(name), label=f"{model_label(name)}, Monte Carlo")
    alone = not psd  # the spectral answer alone: each model in its own style
    for name, (f, values) in predicted.items():
        ax.loglog(f, values, color=model_colour(name),
                  linestyle=model_style(name) if alone else "-",
                  linewidth=1.5 if alone else 0.8, alpha=1.0 if alone else 0.7,
                  label=f"{model_label(name) if alone else name}, {predicted_label}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("tip below PSD [m$^2$/Hz]")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return fig


def gust_psd_spectral(psd: Mapping[str, tuple[ArrayLike, ArrayLike]]) -> Figure:
    """Tip-below PSDs of the linearised models in the case's turbulence (``towcable
    gusts --method spectral``) [m^2/Hz]."""
    return gust_psd([], {}, psd, "tip motion in turbulence, linearised models (closed "
                    "form)", "spectral")
