"""P&M Fig. 4(b) animated: the MB1 capture run as a GIF, robot to scale from
:meth:`Robot.body_poses`, target marker from ``target_x``/``target_y``.

Frames are drawn on the Agg canvas and written with matplotlib's Pillow writer (Pillow is a
dependency of matplotlib), to a temporary file renamed into place.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.animation import PillowWriter

from .drawing import RobotArtist, outline_bounds, robot_outline
from .figures import new_figure, pm4b_frames

__all__ = ["animate_pm4b"]


def animate_pm4b(df, path, *, frames: int = 48, fps: int = 8, dpi: int = 72) -> Path:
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
    fig, (ax,) = new_figure("pm_fig4b_anim", "P&M Fig. 4(b) — animated view, MB1, 10 % model error",
                            size=(5.0, 5.0))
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
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}-", suffix=".gif")
    os.close(fd)
    try:
        writer = PillowWriter(fps=fps)
        with writer.saving(fig, tmp, dpi):
            for k, outline in zip(idx, outlines):
                artist.update(outline)
                target.set_data([tx[k]], [ty[k]])
                phase = run["phase"].iloc[k]
                clock.set_text(f"t = {t[k]:5.2f} s   {phase}")
                writer.grab_frame()
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
