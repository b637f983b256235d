"""The robot drawn to scale in the x-y plane from :meth:`Robot.body_poses`: links as lines
joint to joint (to the end effector), the spacecraft as its body -- the uniform box with the
spacecraft's mass and principal inertias (:func:`equivalent_box`; the papers give no outline,
Table I of U&Y and Table II of P&M give mass and inertia) projected on the x-y plane -- with a
tick along its x axis."""
from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon

__all__ = ["robot_outline", "RobotArtist", "draw_snapshots", "outline_bounds", "equivalent_box"]


def equivalent_box(mass: float, inertia) -> np.ndarray:
    """Edge lengths (a, b, c) m of the uniform box with this mass and principal inertias (kg m^2):
    ``I_x = m (b² + c²) / 12`` etc., so ``a² = 6 (I_y + I_z − I_x) / m``. A planar robot gives only
    I_z: a square of side ``sqrt(6 I_z / m)`` (thickness drawn as that side too)."""
    I = np.asarray(inertia, float)
    d = np.diag(I) if I.ndim == 2 else np.atleast_1d(I)
    if d.size == 1 or np.allclose(d[:2], 0.0):
        side = float(np.sqrt(6.0 * d[-1] / mass))
        return np.array([side, side, side])
    sq = 6.0 * np.array([d[1] + d[2] - d[0], d[0] + d[2] - d[1], d[0] + d[1] - d[2]]) / mass
    return np.sqrt(np.maximum(sq, 0.0))


def _hull_2d(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise) of (n, 2) points, monotone chain."""
    pts = sorted(map(tuple, np.round(points, 12)))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def robot_outline(robot, q) -> dict:
    """Points (inertial x, y, z; m) of one posture.

    Returns ``{"center": (3,), "x_axis": (3,) unit, "radius": float, "body": (m, 2), "chains": [(k, 3), ...]}``:
    the spacecraft CM, its x axis, ``body`` (the x-y hull of its equivalent box, :func:`equivalent_box`),
    ``radius`` (half the box's x edge), and per appendage the points
    mount (joint 1), joint 2, ..., end effector."""
    poses = robot.body_poses(q)
    ees = robot.end_effector_poses(q)
    sc_name = robot.body_names[0]
    center, R0 = poses[sc_name]
    chains = []
    for app in robot.description.appendages:
        pts = [poses[link.name][0] for link in app.links] + [ees[app.end_effector][0]]
        chains.append(np.array(pts))
    sc = robot.description.spacecraft
    half = 0.5 * equivalent_box(sc.mass, sc.inertia)
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    corners = np.asarray(center) + (signs * half) @ np.asarray(R0).T
    return {"center": np.asarray(center), "x_axis": np.asarray(R0)[:, 0], "radius": float(half[0]),
            "body": _hull_2d(corners[:, :2]), "chains": chains}


def outline_bounds(outlines) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) covering every outline (with the spacecraft body)."""
    xs, ys = [], []
    for o in outlines:
        xs += list(o["body"][:, 0])
        ys += list(o["body"][:, 1])
        for ch in o["chains"]:
            xs += list(ch[:, 0])
            ys += list(ch[:, 1])
    return min(xs), max(xs), min(ys), max(ys)


class RobotArtist:
    """Matplotlib artists of one posture in the x-y plane, updatable (for animations)."""

    def __init__(self, ax, outline: dict, *, color="C0", alpha=1.0, label=None, zorder=2, fill=True):
        self.ax = ax
        self.body = Polygon(outline["body"], closed=True, fill=fill, facecolor=color, edgecolor=color,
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
        self.body.set_xy(outline["body"])
        self.heading.set_data([c[0], c[0] + r * xa[0]], [c[1], c[1] + r * xa[1]])
        for line, mount, ch in zip(self.links, self.mounts, outline["chains"]):
            line.set_data(ch[:, 0], ch[:, 1])
            mount.set_data([c[0], ch[0, 0]], [c[1], ch[0, 1]])
        return [self.body, self.heading, *self.links, *self.mounts]


def draw_snapshots(ax, robot, qs, times, *, cmap="viridis", labels=None) -> list[dict]:
    """Postures ``qs`` (at ``times``, s) overlaid, early light to late dark (spacecraft bodies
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
