"""P&M Fig. 4(b) animated: the MB1 capture run as a GIF, robot to scale from
:meth:`Robot.body_poses`, target marker from ``target_x``/``target_y``.

Frames are drawn on the Agg canvas by blitting (the axes, labels, target path and legend are
drawn once; each frame redraws only the robot, the target marker and the clock, about ten times
faster than a full redraw per frame) and written with Pillow (a dependency of matplotlib) to a
temporary file renamed into place.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from .drawing import RobotArtist, outline_bounds, robot_outline
from .figures import new_figure, pm4b_frames
from .io import atomic_path

__all__ = ["animate_pm4b"]


def animate_pm4b(df, path, *, frames: int = 48, fps: int = 8, dpi: int = 80) -> Path:
    """Write the animated view of P&M Fig. 4(b) to ``path`` (a .gif), atomically.

    ``frames`` samples evenly spaced in time (the last frame is the last sample).
    Raises NotInDataset when the MB1 capture run (10 % model error, seed 0) is missing."""
    run, robot, qs = pm4b_frames(df)
    t = run["t"].to_numpy(float)
    idx = np.unique(np.linspace(0, len(run) - 1, max(2, int(frames))).round().astype(int))
    outlines = [robot_outline(robot, qs[k]) for k in idx]
    tx, ty = run["target_x"].to_numpy(float), run["target_y"].to_numpy(float)
    xmin, xmax, ymin, ymax = outline_bounds(outlines)
    xmin, xmax = min(xmin, np.nanmin(tx)), max(xmax, np.nanmax(tx))
    ymin, ymax = min(ymin, np.nanmin(ty)), max(ymax, np.nanmax(ty))
    pad = 0.05 * max(xmax - xmin, ymax - ymin)
    width = 6.0   # in; the height follows the data's aspect ratio (equal axes), plus room for the labels
    height = float(np.clip(width * (ymax - ymin + 2 * pad) / (xmax - xmin + 2 * pad), 2.5, 8.0)) + 0.9
    fig, (ax,) = new_figure("pm_fig4b_anim", "P&M Fig. 4(b) — animated view, MB1, 10 % model error",
                            size=(width, height))
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.plot(tx, ty, ":", color="r", lw=0.8, label="target path")
    (target,) = ax.plot([], [], "x", color="r", ms=9, mew=2, label="target")
    artist = RobotArtist(ax, outlines[0], color="C0", label="robot")
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")

    path = Path(path)
    moving = [*artist.update(outlines[0]), target, clock]
    for a in moving:
        a.set_animated(True)   # left out of the background; drawn per frame
    fig.set_dpi(dpi)
    canvas = fig.canvas
    canvas.draw()   # layout and background once
    fig.set_layout_engine("none")
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for k, outline in zip(idx, outlines):
        canvas.restore_region(background)
        artist.update(outline)
        target.set_data([tx[k]], [ty[k]])
        clock.set_text(f"t = {t[k]:5.2f} s   {run['phase'].iloc[k]}")
        for a in moving:
            ax.draw_artist(a)
        buf = canvas.buffer_rgba()
        images.append(Image.frombuffer("RGBA", (buf.shape[1], buf.shape[0]), bytes(buf), "raw", "RGBA", 0, 1)
                      .convert("RGB"))
    with atomic_path(path, suffix=".gif") as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    return path
