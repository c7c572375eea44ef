"""Figures of 3-D runs (the 3-D cable and pendulum): ground tracks from above and in 3-D.

Like :mod:`towcable.output.plotting`, these only draw results; they never simulate.  Tracks are
ground-frame: east and north from the aircraft's start, altitude relative to the
aircraft's (constant) altitude.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from towcable.output.plotting import model_colour, model_label, model_style
from towcable.simulation.result import Result

AIRCRAFT = "#000000"
BRANCH_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


def top_view(results: Sequence[Result]) -> Figure:
    """Aircraft and payload ground tracks seen from above (east right, north up)."""
    fig = Figure(figsize=(6.5, 6), layout="constrained")
    ax = fig.subplots()
    if results:
        r0 = results[0]
        ax.plot(r0["aircraft_east"], r0["aircraft_north"], color=AIRCRAFT, linewidth=1.0,
                label="aircraft")
        ax.plot(r0["aircraft_east"][0], r0["aircraft_north"][0], "o", color=AIRCRAFT)
    for r in results:
        ax.plot(r["payload_east"], r["payload_north"], color=model_colour(r.model),
                linestyle=model_style(r.model), label=f"payload, {model_label(r.model)}")
        ax.plot(r["payload_east"][0], r["payload_north"][0], "o", color=model_colour(r.model))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Ground tracks, top view (o: start)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def view_3d(results: Sequence[Result]) -> Figure:
    """Aircraft and payload tracks in 3-D (east, north, altitude below the aircraft's)."""
    fig = Figure(figsize=(7, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    if results:
        r0 = results[0]
        ax.plot(r0["aircraft_east"], r0["aircraft_north"], 0.0 * r0.t, color=AIRCRAFT,
                linewidth=1.0, label="aircraft")
    for r in results:
        ax.plot(r["payload_east"], r["payload_north"], r["payload_up"], color=model_colour(r.model),
                linestyle=model_style(r.model), label=f"payload, {model_label(r.model)}")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("height rel. aircraft [m]")
    ax.set_title("Tracks in 3-D")
    ax.legend()
    return fig


def tip_components(results: Sequence[Result]) -> Figure:
    """Tip behind, to the right of and below the aircraft over time, one panel each."""
    fig = Figure(figsize=(7, 8), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    names = (("tip_behind", "behind"), ("tip_lateral", "right of track"),
             ("tip_below", "below"))
    for ax, (key, label) in zip(axes, names, strict=True):
        for r in results:
            ax.plot(r.t, r[key], color=model_colour(r.model), linestyle=model_style(r.model),
                    label=model_label(r.model))
        ax.set_ylabel(f"tip {label} [m]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].legend()
    return fig


def branch_diagram(parameter_label: str, parameter_column: str,
                   branches: dict[int, list[Any]], folds: Sequence[float],
                   log_x: bool = False) -> Figure:
    """Payload distance from the axis, phase, depth and top tension of every orbit
    against the swept parameter (``towcable orbits``): each branch a colour, stable parts
    solid, unstable dashed; folds marked by vertical dotted lines.  ``branches`` are
    :class:`towcable.analysis.branches.OrbitPoint` lists in parameter order."""
    fig = Figure(figsize=(10, 7), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    # Drawn as the payload's distance from the axis and its phase over the full circle
    # (the CSV's signed radius and phase within +-90 deg jump where the phase passes 90)
    panels = (("distance", "payload distance from the axis [m]"),
              ("phase", "payload phase, full circle [deg]"),
              ("payload_depth_m", "payload depth [m]"),
              ("top_tension_N", "top tension [N]"))

    def shown(p: Any, key: str) -> float:
        if key == "distance":
            return float(abs(p.payload_radius_m))
        if key == "phase":
            full = p.payload_phase_deg + (180.0 if p.payload_radius_m < 0 else 0.0)
            return float((full + 180.0) % 360.0 - 180.0)
        return float(getattr(p, key))

    for ax, (key, label) in zip(axes.flat, panels, strict=True):
        for number, points in sorted(branches.items()):
            # a right turn's radii are negative: drawn by size on the log axis
            x = [abs(getattr(p, parameter_column)) if log_x else getattr(p, parameter_column)
                 for p in points]
            y = [shown(p, key) for p in points]
            if key == "phase":  # continuous along the branch
                y = list(np.degrees(np.unwrap(np.radians(y))))
            stable = [p.stable for p in points]
            colour = BRANCH_COLOURS[number % len(BRANCH_COLOURS)]
            # runs of equal stability, joined at their ends so the line is unbroken
            start = 0
            for k in range(1, len(points) + 1):
                if k == len(points) or stable[k] != stable[start]:
                    end = min(k + 1, len(points))
                    ax.plot(x[start:end], y[start:end], color=colour,
                            linestyle="-" if stable[start] else "--",
                            label=f"branch {number}" if start == 0 else None)
                    start = k
        for fold in folds:
            ax.axvline(abs(fold), color="grey", linestyle=":", linewidth=1)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if log_x:
            ax.set_xscale("log")
    for ax in axes[1]:
        ax.set_xlabel(parameter_label)
    axes[0, 0].legend(fontsize="small", title="solid: stable, dashed: unstable")
    fig.suptitle("steady orbits" + (f" ({len(folds)} fold(s), dotted)" if folds else ""))
    return fig


def orbit_hold(series: dict[str, tuple[Any, Any, Any]]) -> Figure:
    """The payload's orbit-radius and depth errors against time (``towcable control``
    on a circle): ``series`` maps a label to ``(t, radius error, depth error)`` [s, m]."""
    fig = Figure(figsize=(9, 6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    styles = ("-", "--", "-.", ":")
    for k, (label, (t, radius, depth)) in enumerate(series.items()):
        top.plot(t, radius, linestyle=styles[k % 4], label=label)
        bottom.plot(t, depth, linestyle=styles[k % 4], label=label)
    top.set_ylabel("payload orbit radius error [m]")
    bottom.set_ylabel("payload depth error [m]")
    bottom.set_xlabel("time [s]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    top.legend(fontsize="small")
    fig.suptitle("holding the payload on its orbit")
    return fig


def turn_plan_errors(series: dict[str, tuple[Any, Any]], plan_end: float) -> Figure:
    """The cable's tip distance from the target orbit's tip against time
    (``towcable plan`` with a turn target); the plan's end dotted."""
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    styles = ("-", "--", "-.", ":")
    for k, (label, (t, error)) in enumerate(series.items()):
        ax.plot(t, error, linestyle=styles[k % 4], label=label)
    ax.axvline(plan_end, color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tip distance from the target orbit [m]")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle("turn entry flown on the cable")
    return fig
