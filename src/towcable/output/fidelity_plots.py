"""Figures of ``towcable fidelity``: Bode plots, relative errors and the envelope map.

They draw a :class:`~towcable.analysis.fidelity.Fidelity` or an
:class:`~towcable.analysis.envelope.Envelope` already computed; nothing here linearises.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import LogLocator, NullLocator

from towcable.output.plotting import model_colour, model_label, model_style


def _unit(name: str, scale: dict[str, float]) -> str:
    if name in scale:
        return f"/{scale[name]:g}"
    units = {"tip_behind": "m", "tip_below": "m", "tip_lateral": "m", "top_tension": "N",
             "aircraft_acceleration": "m/s^2", "reel_acceleration": "m/s^2",
             "turn_rate": "rad/s", "gust_u": "m/s", "gust_v": "m/s", "gust_w": "m/s"}
    return units.get(name, "")


def _light_ticks(fig: Figure) -> None:
    """Decades only on the log axes (the minor ticks of thirty panels cost seconds)."""
    for ax in fig.axes:
        ax.xaxis.set_minor_locator(NullLocator())
        if ax.get_yscale() == "log":
            ax.yaxis.set_minor_locator(NullLocator())
            ax.yaxis.set_major_locator(LogLocator(numticks=5))


def bode(fid: Any) -> Figure:
    """Magnitude and phase of every model on each channel (outputs down, inputs across;
    each output's magnitude above its phase)."""
    ni, no = len(fid.inputs), len(fid.outputs)
    # a fixed layout: the constrained one costs seconds on this many panels
    fig = Figure(figsize=(3.0 * ni, 2.1 * 2 * no))
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.05, top=0.95, wspace=0.42,
                        hspace=0.38)
    axes = fig.subplots(2 * no, ni, sharex=True, squeeze=False)
    w = fid.frequency
    for k, out in enumerate(fid.outputs):
        for j, inp in enumerate(fid.inputs):
            mag, ph = axes[2 * k, j], axes[2 * k + 1, j]
            for name, m in fid.models.items():
                g = m.response[:, k, j]
                style = {"color": model_colour(name), "linestyle": model_style(name),
                         "linewidth": 1.6 if name == "multi" else 1.1}
                mag.loglog(w, np.maximum(np.abs(g), 1e-300), label=model_label(name),
                           **style)
                ph.semilogx(w, np.degrees(np.unwrap(np.angle(g))), **style)
            mag.set_title(f"{inp} -> {out}", fontsize=8)
            mag.set_ylabel(f"|G| [{_unit(out, fid.scale)} per {_unit(inp, fid.scale)}]",
                           fontsize=7)
            ph.set_ylabel("phase [deg]", fontsize=7)
            for ax in (mag, ph):
                ax.axvline(fid.bandwidth, color="grey", linewidth=0.6, linestyle=":")
                ax.grid(True, which="major", alpha=0.3)
                ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [rad/s]", fontsize=8)
    axes[0, 0].legend(fontsize=6)
    fig.suptitle("frequency responses at the steady state (dotted: the bandwidth)",
                 fontsize=9)
    _light_ticks(fig)
    return fig


def error(fid: Any) -> Figure:
    """``|G - G_multi| / |G_multi|`` of each simple model on each channel."""
    ni, no = len(fid.inputs), len(fid.outputs)
    fig = Figure(figsize=(3.0 * ni, 2.2 * no))
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.09, top=0.9, wspace=0.3,
                        hspace=0.35)
    axes = fig.subplots(no, ni, sharex=True, squeeze=False)
    for k, out in enumerate(fid.outputs):
        for j, inp in enumerate(fid.inputs):
            ax = axes[k, j]
            for name in fid.simple_models():
                m = fid.models[name]
                gap = m.nu_gap[(inp, out)].value
                ax.loglog(fid.frequency, m.relative_error[:, k, j], color=model_colour(name),
                          linestyle=model_style(name), label=f"{name} (nu-gap {gap:.2f})")
            ax.axhline(0.1, color="grey", linewidth=0.6)
            ax.axvline(fid.bandwidth, color="grey", linewidth=0.6, linestyle=":")
            ax.set_title(f"{inp} -> {out}", fontsize=8)
            ax.grid(True, which="major", alpha=0.3)
            ax.tick_params(labelsize=7)
            ax.legend(fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [rad/s]", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("relative error", fontsize=8)
    fig.suptitle("relative error to the cable (line: 10 %; dotted: the bandwidth)",
                 fontsize=9)
    _light_ticks(fig)
    return fig


def envelope_map(env: Any, threshold: float) -> Figure:
    """Each simple model's MIMO nu-gap over speed x cable length (one panel per model
    and turn radius), the ``threshold`` contour drawn."""
    models = env.models
    radii = env.radii if env.radii is not None else [None]
    fig = Figure(figsize=(3.4 * len(models), 3.0 * len(radii)), layout="constrained")
    axes = fig.subplots(len(radii), len(models), squeeze=False)
    for r, radius in enumerate(radii):
        for k, name in enumerate(models):
            ax = axes[r, k]
            gap = env.gaps[name] if env.radii is None else env.gaps[name][:, :, r]
            mesh = ax.pcolormesh(env.lengths, env.speeds, gap, vmin=0.0, vmax=1.0,
                                 cmap="viridis", shading="nearest")
            finite = np.isfinite(gap)
            if finite.sum() >= 4 and np.nanmin(gap) < threshold < np.nanmax(gap):
                ax.contour(env.lengths, env.speeds, np.where(finite, gap, 1.0),
                           levels=[threshold], colors="white", linewidths=1.2)
            for i, v in enumerate(env.speeds):
                for j, length in enumerate(env.lengths):
                    text = "-" if not finite[i, j] else f"{gap[i, j]:.2f}"
                    ax.text(length, v, text, ha="center", va="center", fontsize=6,
                            color="white" if finite[i, j] and gap[i, j] < 0.6 else "black")
            title = name if radius is None else f"{name}, R = {radius:g} m"
            ax.set_title(title, fontsize=8)
            ax.set_xlabel("cable length [m]", fontsize=8)
            ax.set_ylabel("speed [m/s]", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.colorbar(mesh, ax=axes, shrink=0.8, label="nu-gap to the cable (MIMO)")
    fig.suptitle(f"where each simple model holds the cable (white: nu-gap {threshold:g})",
                 fontsize=9)
    return fig


def certificate_map(env: Any) -> Figure:
    """Each fixed design's nu-gap to the cable over speed x cable length (one panel per
    design), its margin ``b`` as the contour where the gap reaches it: certified below
    it; a cell closed unstable on the cable is marked ``U``."""
    names = list(env.gaps)
    fig = Figure(figsize=(3.4 * len(names), 3.0), layout="constrained")
    axes = fig.subplots(1, len(names), squeeze=False)[0]
    mesh = None
    for ax, name in zip(axes, names, strict=True):
        gap, b = env.gaps[name], env.margins[name]
        mesh = ax.pcolormesh(env.lengths, env.speeds, gap, vmin=0.0, vmax=1.0,
                             cmap="viridis", shading="nearest")
        finite = np.isfinite(gap)
        if finite.sum() >= 4 and np.nanmin(gap) < b < np.nanmax(gap):
            ax.contour(env.lengths, env.speeds, np.where(finite, gap, 1.0), levels=[b],
                       colors="white", linewidths=1.2)
        for i, v in enumerate(env.speeds):
            for j, length in enumerate(env.lengths):
                if not finite[i, j]:
                    text = "-"
                else:
                    text = f"{gap[i, j]:.2f}" + ("" if env.stable[name][i, j] else " U")
                ax.text(length, v, text, ha="center", va="center", fontsize=6,
                        color="white" if finite[i, j] and gap[i, j] < 0.6 else "black")
        verdict = "certified everywhere" if np.all(env.certified[name][finite] == 1) else (
            "certified nowhere" if np.all(env.certified[name][finite] == 0) else
            "certified inside the contour")
        ax.set_title(f"{name}: b = {b:.3f}, {verdict}", fontsize=8)
        ax.set_xlabel("cable length [m]", fontsize=8)
        ax.set_ylabel("speed [m/s]", fontsize=8)
        ax.tick_params(labelsize=7)
    if mesh is not None:
        fig.colorbar(mesh, ax=list(axes), shrink=0.8, label="nu-gap to the cable")
    fig.suptitle("each design, fixed, against the cable over the envelope (U: unstable)",
                 fontsize=9)
    return fig
