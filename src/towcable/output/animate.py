"""Animations of the cable in the aircraft's frame (side view); nothing here simulates.

:func:`cable_animation` draws node histories (``(n_t, n_nodes)`` behind/below, NaN-padded
when the reel re-meshes), optionally the simple models' straight links beside them, a
time stamp and the current speed and deployed length, on fixed axes, and writes a GIF
(Pillow) or an MP4 (when matplotlib finds ffmpeg).  At most ``max_frames`` frames
whatever the run's length: a long run is thinned evenly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.animation import FFMpegWriter, FuncAnimation, writers
from matplotlib.artist import Artist
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from towcable.case.errors import InputError
from towcable.simulation.result import write_outputs

FloatArray = NDArray[np.float64]
MAX_FRAMES = 300
FORMATS = {".gif": "GIF (Pillow)", ".mp4": "MP4 (ffmpeg)"}
LINK_STYLES = {"single": ("#D55E00", "--"), "improved": ("#0072B2", "-.")}


def frame_indices(samples: int, every: int | None = None, max_frames: int = MAX_FRAMES
                  ) -> NDArray[np.int64]:
    """Sample indices drawn: every ``every``-th (default: as many as fit ``max_frames``),
    never more than ``max_frames``, always ending on the last sample."""
    step = every if every is not None else max(1, math.ceil(samples / max_frames))
    index = np.arange(0, samples, step, dtype=np.int64)
    if index.size > max_frames:
        index = np.linspace(0, samples - 1, max_frames).round().astype(np.int64)
    if index[-1] != samples - 1:
        index = np.append(index[: max_frames - 1], samples - 1)
    return index


def check_target(path: Path) -> str:
    """The writer for ``path``'s suffix, or ``ValueError`` naming what is allowed."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"--out {path}: the animation format comes from the suffix; "
                         f"allowed: {', '.join(FORMATS)}")
    if suffix == ".mp4" and not writers.is_available("ffmpeg"):
        raise InputError(f"--out {path}: MP4 needs ffmpeg on the PATH; write a .gif instead")
    return suffix


def cable_animation(t: ArrayLike, behind: ArrayLike, below: ArrayLike, speed: ArrayLike,
                    length: ArrayLike, path: str | Path,
                    links: Mapping[str, tuple[ArrayLike, ArrayLike]] | None = None,
                    fps: int = 20, every: int | None = None,
                    max_frames: int = MAX_FRAMES, title: str = "multi-link cable") -> int:
    """Write the animation to ``path`` (``.gif`` or ``.mp4``); returns the frame count."""
    target = Path(path)
    suffix = check_target(target)
    t = np.asarray(t, dtype=float)
    x, z = np.asarray(behind, dtype=float), np.asarray(below, dtype=float)
    u, big_l = np.asarray(speed, dtype=float), np.asarray(length, dtype=float)
    frames = frame_indices(t.size, every, max_frames)
    tips = {name: (np.asarray(a, dtype=float), np.asarray(b, dtype=float))
            for name, (a, b) in (links or {}).items()}
    xs = [x] + [a for a, _ in tips.values()]
    zs = [z] + [b for _, b in tips.values()]
    x_lo = min(0.0, *(np.nanmin(v) for v in xs))
    x_hi = max(np.nanmax(v) for v in xs)
    z_hi = max(np.nanmax(v) for v in zs)
    pad = 0.05 * max(x_hi - x_lo, z_hi, 1.0)

    fig = Figure(figsize=(6.4, 5.0), dpi=80, layout="constrained")
    ax = fig.subplots()
    ax.set_xlim(x_lo - pad, x_hi + pad)
    ax.set_ylim(z_hi + pad, -pad)  # below grows downwards
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("behind aircraft [m]")
    ax.set_ylabel("below aircraft [m]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.plot([0.0], [0.0], marker=">", color="black", markersize=10, linestyle="none",
            label="aircraft")
    (cable,) = ax.plot([], [], color="#009E73", marker="o", markersize=3, linewidth=2,
                       label="multi-link cable")
    drawn = {}
    for name, _ in tips.items():
        colour, style = LINK_STYLES.get(name, ("grey", ":"))
        (drawn[name],) = ax.plot([], [], color=colour, linestyle=style, linewidth=1.5,
                                 label=f"{name} model link")
    stamp = ax.text(0.02, 0.02, "", transform=ax.transAxes, fontsize=9, family="monospace")
    ax.legend(loc="upper right", fontsize="small")

    def draw(k: int) -> list[Artist]:
        i = int(frames[k])
        cable.set_data(x[i], z[i])
        for name, line in drawn.items():
            a, b = tips[name]
            line.set_data([0.0, a[i]], [0.0, b[i]])
        stamp.set_text(f"t = {t[i]:7.1f} s   U = {u[i]:5.1f} m/s   L = {big_l[i]:7.1f} m")
        return [cable, stamp, *drawn.values()]

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    moving = [cable, stamp, *drawn.values()]
    for artist in moving:
        artist.set_animated(True)
    canvas.draw()  # lays out once; the axes are fixed, so that layout is kept
    fig.set_layout_engine("none")
    if suffix == ".gif":
        # Blitting: the axes, ticks and legend are drawn once; each frame restores them
        # and draws only what moves (about 40x faster than redrawing the figure).
        from PIL import Image

        background = canvas.copy_from_bbox(fig.bbox)
        images: list[Image.Image] = []
        palette: Image.Image | None = None
        for k in range(len(frames)):
            canvas.restore_region(background)
            for artist in draw(k):
                fig.draw_artist(artist)
            rgb = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())
            if palette is None:  # one palette for the whole film: the colours are fixed
                palette = rgb.quantize(colors=64)
            images.append(rgb.quantize(palette=palette, dither=Image.Dither.NONE))

        def save_gif(path: Path) -> None:
            images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                           duration=round(1000 / fps), loop=0)

        write_outputs(target.parent, {target.name: save_gif}, run_folder=False)
    else:
        for artist in moving:
            artist.set_animated(False)
        animation = FuncAnimation(fig, draw, frames=len(frames), blit=False)
        write_outputs(target.parent, {target.name: lambda p: animation.save(
            p, writer=FFMpegWriter(fps=fps))}, run_folder=False)
    return len(frames)
