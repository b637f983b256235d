"""The robot drawn to scale in the x-y plane from :meth:`Robot.body_poses`: links as lines
joint to joint (to the end effector), the spacecraft as the circle through its appendage
mounts with a tick along its x axis (the papers give no spacecraft outline)."""
from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle

__all__ = ["robot_outline", "RobotArtist", "draw_snapshots", "outline_bounds"]


def robot_outline(robot, q) -> dict:
    """Points (inertial x, y, z; m) of one posture.

    Returns ``{"center": (3,), "x_axis": (3,) unit, "radius": float, "chains": [(k, 3), ...]}``:
    the spacecraft CM, its x axis, the mount circle radius, and per appendage the points
    mount (joint 1), joint 2, ..., end effector."""
    poses = robot.body_poses(q)
    ees = robot.end_effector_poses(q)
    sc_name = robot.body_names[0]
    center, R0 = poses[sc_name]
    chains, radii = [], []
    for app in robot.description.appendages:
        pts = [poses[link.name][0] for link in app.links] + [ees[app.end_effector][0]]
        chains.append(np.array(pts))
        radii.append(float(np.linalg.norm(pts[0] - center)))
    return {"center": np.asarray(center), "x_axis": np.asarray(R0)[:, 0], "radius": float(np.mean(radii)),
            "chains": chains}


def outline_bounds(outlines) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) covering every outline (with the spacecraft circle)."""
    xs, ys = [], []
    for o in outlines:
        c, r = o["center"], o["radius"]
        xs += [c[0] - r, c[0] + r]
        ys += [c[1] - r, c[1] + r]
        for ch in o["chains"]:
            xs += list(ch[:, 0])
            ys += list(ch[:, 1])
    return min(xs), max(xs), min(ys), max(ys)


class RobotArtist:
    """Matplotlib artists of one posture in the x-y plane, updatable (for animations)."""

    def __init__(self, ax, outline: dict, *, color="C0", alpha=1.0, label=None, zorder=2, fill=True):
        self.ax = ax
        self.body = Circle(outline["center"][:2], outline["radius"], fill=fill, facecolor=color, edgecolor=color,
                           alpha=(0.25 if fill else 0.6) * alpha, lw=1.0, zorder=zorder)
        ax.add_patch(self.body)
        (self.heading,) = ax.plot([], [], color=color, lw=1.0, alpha=alpha, label="_heading", zorder=zorder)
        self.links = []
        for i, _ in enumerate(outline["chains"]):
            (line,) = ax.plot([], [], "-o", color=color, lw=2.0, ms=2.5, alpha=alpha, zorder=zorder + 1,
                              label=label if (label and i == 0) else "_link")
            self.links.append(line)
        self.mounts = []
        for _ in outline["chains"]:
            (line,) = ax.plot([], [], color=color, lw=0.8, alpha=0.6 * alpha, label="_mount", zorder=zorder)
            self.mounts.append(line)
        self.update(outline)

    def update(self, outline: dict) -> list:
        c, r, xa = outline["center"], outline["radius"], outline["x_axis"]
        self.body.set_center((c[0], c[1]))
        self.heading.set_data([c[0], c[0] + r * xa[0]], [c[1], c[1] + r * xa[1]])
        for line, mount, ch in zip(self.links, self.mounts, outline["chains"]):
            line.set_data(ch[:, 0], ch[:, 1])
            mount.set_data([c[0], ch[0, 0]], [c[1], ch[0, 1]])
        return [self.body, self.heading, *self.links, *self.mounts]


def draw_snapshots(ax, robot, qs, times, *, cmap="viridis", labels=None) -> list[dict]:
    """Postures ``qs`` (at ``times``, s) overlaid, early light to late dark (spacecraft circles
    unfilled so that overlaps stay readable); returns the outlines."""
    import matplotlib

    colors = matplotlib.colormaps[cmap](np.linspace(0.15, 0.9, len(qs)))
    outlines = []
    for k, (q, t) in enumerate(zip(qs, times)):
        o = robot_outline(robot, q)
        outlines.append(o)
        RobotArtist(ax, o, color=colors[k], alpha=0.35 + 0.65 * (k + 1) / len(qs), fill=False,
                    label=labels[k] if labels else f"t = {t:.1f} s")
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.05)
    ax.relim()
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return outlines
