"""One function per figure of the two papers, each ``fig_*(df, extras=None) -> Figure`` built
from the results DataFrame (and, for Table I and J*, the extra JSON files).

Figures are plain :class:`matplotlib.figure.Figure` objects on the Agg canvas (no pyplot, no
global backend switch). Each carries the paper's figure number in its suptitle and its id as
its label; a figure whose runs are not in the dataset raises :class:`NotInDataset`.
Data lines have labels; helper lines (markers, limits) have labels starting with "_".
"""
from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .data import (PM_PAPER_RUN, NotInDataset, capture_start, configurations, monte_carlo_table,
                   robot_for, select_run, table1_costs)
from .drawing import draw_snapshots
from .io import write_bytes_atomic

__all__ = ["FigureSpec", "FIGURES", "new_figure", "save_figure",
           "fig_pm2_singularity", "fig_pm4a_joint_angles", "fig_pm4b_snapshots", "fig_pm5_grasp_torque",
           "fig_pm6_decel_ratio", "fig_pm7_mb1_vs_tj", "fig_pm_table1_cost", "fig_mc_uncertainty",
           "fig_uy3_deploy", "fig_uy4_cyclic", "fig_uy5_capture", "fig_uy6_capture_3axis", "fig_uy7_capture_2axis",
           "fig_uy_jstar"]

DEG = 180.0 / np.pi
MM = 1e3
CTRL_LABEL = {"mb1": "MB1", "mb2": "MB2", "tj": "TJ"}


def new_figure(fig_id: str, caption: str, nrows: int = 1, ncols: int = 1, size=(7.0, 4.0), **kw):
    """A Figure on the Agg canvas with its caption as suptitle and ``fig_id`` as label."""
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    fig.set_label(fig_id)
    fig.suptitle(caption, fontsize=10)
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes.ravel()


def save_figure(fig: Figure, out_dir, name: str, formats=("png", "svg"), dpi: int = 110) -> dict[str, Path]:
    """Write ``out_dir/name.<fmt>`` for each format, atomically; returns {fmt: path}."""
    out = {}
    for fmt in formats:
        buf = io.BytesIO()
        meta = {"Date": None} if fmt == "svg" else {"Software": None}
        with matplotlib.rc_context({"svg.hashsalt": "freeflyer"}):
            fig.savefig(buf, format=fmt, dpi=dpi, metadata=meta)
        path = Path(out_dir) / f"{name}.{fmt}"
        write_bytes_atomic(path, buf.getvalue())
        out[fmt] = path
    return out


def _mark_capture(ax, run, label="_capture start"):
    t = capture_start(run)
    if t is not None:
        ax.axvline(t, color="0.5", ls=":", lw=1.0, label=label)
    return t


def _pm_run(df, what, **keys):
    return select_run(df, {**PM_PAPER_RUN, **keys}, what)


def _tag(run, text):
    """Legend text, with the run's status when it did not end ok."""
    status = run.attrs.get("status", "ok")
    return text if status == "ok" else f"{text} ({status})"


def _t(run):
    return run["t"].to_numpy(float)


def _col(run, name):
    if name not in run.columns:
        raise NotInDataset(f"run {run.attrs.get('run')}: no column {name}")
    return run[name].to_numpy(float)


# ----------------------------------------------------------------------------- P&M
def fig_pm2_singularity(df, extras=None) -> Figure:
    """P&M Fig. 2 on pm_spatial_2arm: (a) attitude error of MB1 and MB2, (b) actual pitch beta of
    both (continued Euler angles) and the desired beta, (c) the condition number of S0(delta)."""
    runs = {c: select_run(df, {"scenario.name": "pm_3d_singularity", "controller.name": c}, "P&M Fig. 2")
            for c in ("mb1", "mb2")}
    fig, (ax, axb, axc) = new_figure("pm_fig2", "P&M Fig. 2 — attitude error through the Euler-angle singularity "
                                     "(β = 90° at t = 4.75 s), pm_spatial_2arm", 3, 1, size=(7.0, 7.0), sharex=True)
    styles = {"mb1": dict(color="C0", lw=2.2), "mb2": dict(color="C1", lw=1.2, ls="--")}
    for c, run in runs.items():
        ax.semilogy(_t(run), np.maximum(_col(run, "sc_att_err") * DEG, 1e-9), label=_tag(run, CTRL_LABEL[c]),
                    **styles[c])
        axb.plot(_t(run), _col(run, "beta") * DEG, label=f"{_tag(run, CTRL_LABEL[c])}: β actual", **styles[c])
        axc.semilogy(_t(run), _col(run, "S0_cond"), label=_tag(run, CTRL_LABEL[c]), **styles[c])
        if run.attrs.get("status", "ok") != "ok":  # where the run stopped
            t_end = float(_t(run)[-1])
            for a in (ax, axb, axc):
                a.axvline(t_end, color=styles[c]["color"], ls="-.", lw=0.8, label="_stop")
    for a in (ax, axb, axc):
        a.axvline(4.75, color="0.5", ls=":", lw=1.0, label="_singularity")
    ax.set_ylabel("attitude error (deg)")
    ax.set_title("(a) spacecraft attitude error angle (log scale)", fontsize=9)
    ax.legend(fontsize=8)
    run = runs["mb2"]
    axb.plot(_t(run), _col(run, "beta_des") * DEG, color="k", lw=0.8, ls=":", label="β desired")
    axb.axhline(90.0, color="r", ls="--", lw=0.8, label="_beta 90")
    axb.set_ylabel("pitch β (deg)")
    axb.set_title("(b) pitch angle, actual and desired (T0 = Rz(γ) Ry(β) Rx(α))", fontsize=9)
    axb.legend(fontsize=8)
    from freeflyer.control.mb1 import S0_COND_LIMIT

    axc.axhline(S0_COND_LIMIT, color="r", ls="--", lw=0.8, label="MB1 limit")
    axc.set_ylabel("cond S0(δ) (-)")
    axc.set_xlabel("t (s)")
    axc.set_title("(c) conditioning of S0(δ), Eq. (15), at the actual attitude", fontsize=9)
    axc.legend(fontsize=8)
    return fig


def fig_pm4a_joint_angles(df, extras=None) -> Figure:
    """P&M Fig. 4(a): joint angle histories of the MB1 capture run."""
    run = _pm_run(df, "P&M Fig. 4(a)", **{"controller.name": "mb1"})
    robot = robot_for(run)
    fig, (ax,) = new_figure("pm_fig4a", "P&M Fig. 4(a) — joint angles, MB1, 10 % model error")
    for name in robot.joint_names:
        ax.plot(_t(run), _col(run, f"q_{name}") * DEG, label=name)
    _mark_capture(ax, run)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint angle (deg)")
    ax.legend(fontsize=8, ncols=2)
    return fig


def pm4b_frames(df):
    """(run, robot, q (n, nq)) of the MB1 capture run: the data of Fig. 4(b)."""
    run = _pm_run(df, "P&M Fig. 4(b)", **{"controller.name": "mb1"})
    robot = robot_for(run)
    return run, robot, configurations(run, robot)


def fig_pm4b_snapshots(df, extras=None, n_snapshots: int = 6) -> Figure:
    """P&M Fig. 4(b), still: postures of the MB1 capture run at evenly spaced times, the
    target's path and its position at each snapshot (the animated view is the GIF)."""
    run, robot, qs = pm4b_frames(df)
    fig, (ax,) = new_figure("pm_fig4b", "P&M Fig. 4(b) — view of the maneuver (snapshots; animation: GIF)",
                            size=(6.5, 6.0))
    idx = np.unique(np.linspace(0, len(run) - 1, n_snapshots).round().astype(int))
    t = _t(run)
    draw_snapshots(ax, robot, qs[idx], t[idx])
    tx, ty = _col(run, "target_x"), _col(run, "target_y")
    ax.plot(tx, ty, ":", color="r", lw=1.0, label="target path")
    ax.plot(tx[idx], ty[idx], "x", color="r", ms=7, label="_target")
    x0, y0 = _col(run, "q_x_cm"), _col(run, "q_y_cm")
    ax.plot(x0, y0, "--", color="0.4", lw=0.8, label="system CM")
    ax.legend(fontsize=7, loc="best")
    ax.relim()
    ax.autoscale_view()
    return fig


def fig_pm5_grasp_torque(df, extras=None) -> Figure:
    """P&M Fig. 5: spacecraft torque, (a) symmetric grasp vs (b) 5° misalignment."""
    runs = [(_pm_run(df, "P&M Fig. 5", **{"controller.name": "mb1", "planner.grasp_misalignment_deg": g}), g)
            for g in (0.0, 5.0)]
    fig, axes = new_figure("pm_fig5", "P&M Fig. 5 — spacecraft torque, (a) symmetric grasp, (b) 5° misalignment",
                           2, 1, size=(7.0, 5.0), sharex=True, sharey=True)
    for ax, (run, g), tag in zip(axes, runs, "ab"):
        t, n = _t(run), _col(run, "u_n_z")
        ax.plot(t, n, label=_tag(run, "symmetric grasp" if g == 0 else f"{g:g}° misalignment"))
        ax.axvspan(11.0, 15.0, color="0.9", label="_capture window")
        w = (t > 11.0) & (t < 15.0)
        if w.any():
            k = np.flatnonzero(w)[np.argmax(np.abs(n[w]))]
            ax.plot([t[k]], [n[k]], "o", color="r", ms=4, label="_peak")
            ax.annotate(f"capture peak {abs(n[k]):.2f} N m", (t[k], n[k]), fontsize=8, xytext=(5, 5),
                        textcoords="offset points")
        _mark_capture(ax, run)
        ax.set_ylabel("torque n_z (N m)")
        ax.set_title(f"({tag}) " + ("symmetric grasp" if g == 0 else f"misalignment {g:g}°"), fontsize=9)
        ax.legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("t (s)")
    return fig


def fig_pm6_decel_ratio(df, extras=None) -> Figure:
    """P&M Fig. 6: a2 = 0.2 a1 vs a2 = a1 — (a) thruster forces, (b) spacecraft torque, (c) EE errors."""
    runs = [(_pm_run(df, "P&M Fig. 6", **{"controller.name": "mb1", "planner.decel_ratio": r}), r)
            for r in (0.2, 1.0)]
    fig, (a, b, c) = new_figure("pm_fig6", "P&M Fig. 6 — deceleration a2 = 0.2 a1 vs a2 = a1 (MB1)", 3, 1,
                                size=(7.0, 7.5), sharex=True)
    for run, r in runs:
        tag = _tag(run, "a2 = 0.2 a1" if r == 0.2 else "a2 = a1")
        ls = "-" if r == 0.2 else "--"
        t = _t(run)
        a.plot(t, _col(run, "u_f_x"), ls, color="C0", label=f"{tag}: f_x")
        a.plot(t, _col(run, "u_f_y"), ls, color="C1", label=f"{tag}: f_y")
        b.plot(t, _col(run, "u_n_z"), ls, color="C2", label=tag)
        c.plot(t, _col(run, "ee_pos_err_arm1_ee") * MM, ls, color="C3", label=f"{tag}: arm 1")
        c.plot(t, _col(run, "ee_pos_err_arm2_ee") * MM, ls, color="C4", label=f"{tag}: arm 2")
        _mark_capture(c, run)
    a.set_ylabel("thruster force (N)")
    a.set_title("(a) thruster forces, spacecraft frame", fontsize=9)
    b.set_ylabel("torque n_z (N m)")
    b.set_title("(b) spacecraft torque", fontsize=9)
    c.set_ylabel("EE position error (mm)")
    c.set_title("(c) end-effector tracking errors", fontsize=9)
    c.set_xlabel("t (s)")
    for ax in (a, b, c):
        ax.legend(fontsize=7, ncols=2)
    return fig


def fig_pm7_mb1_vs_tj(df, extras=None) -> Figure:
    """P&M Fig. 7: MB1 vs TJ with 10 % model error — (a) EE error of arm 1, (b) thruster
    forces, (c) arm-1 joint torques."""
    runs = {c: _pm_run(df, "P&M Fig. 7", **{"controller.name": c}) for c in ("mb1", "tj")}
    fig, (a, b, c) = new_figure("pm_fig7", "P&M Fig. 7 — MB1 vs TJ, 10 % model error", 3, 1, size=(7.0, 7.5),
                                sharex=True)
    for ctrl, run in runs.items():
        ls = "-" if ctrl == "mb1" else "--"
        lab = _tag(run, CTRL_LABEL[ctrl])
        t = _t(run)
        a.plot(t, _col(run, "ee_pos_err_arm1_ee") * MM, ls, label=lab)
        b.plot(t, _col(run, "u_f_x"), ls, color="C0", label=f"{lab}: f_x")
        b.plot(t, _col(run, "u_f_y"), ls, color="C1", label=f"{lab}: f_y")
        c.plot(t, _col(run, "u_arm1_joint1"), ls, color="C2", label=f"{lab}: arm1_joint1")
        c.plot(t, _col(run, "u_arm1_joint2"), ls, color="C3", label=f"{lab}: arm1_joint2")
    _mark_capture(a, runs["mb1"])
    a.set_yscale("log")
    peak = max(np.nanmax(_col(r, "ee_pos_err_arm1_ee")) for r in runs.values()) * MM
    if np.isfinite(peak) and peak > 0:
        a.set_ylim(peak * 1e-5, peak * 2)
    a.set_ylabel("EE position error (mm)")
    a.set_title("(a) tracking error of end-effector 1 (log scale)", fontsize=9)
    b.set_ylabel("thruster force (N)")
    b.set_title("(b) spacecraft thruster forces", fontsize=9)
    c.set_ylabel("joint torque (N m)")
    c.set_title("(c) joint torques of manipulator 1", fontsize=9)
    c.set_xlabel("t (s)")
    for ax in (a, b, c):
        ax.legend(fontsize=7, ncols=2)
    return fig


def fig_pm_table1_cost(df, extras=None) -> Figure:
    """P&M Table I, measured: controller cost per step vs DOF N, with the table's operation
    counts (TJ 3N², MB1 2N³ + 7N²) scaled to the measured cost at the smallest N."""
    N, tj, mb1 = table1_costs(extras, "P&M Table I: ")
    fig, (ax,) = new_figure("pm_table1", "P&M Table I (measured) — controller cost per step vs N")
    ax.loglog(N, tj, "o-", color="C0", label="TJ measured")
    ax.loglog(N, mb1, "s-", color="C1", label="MB1 measured")
    ops_tj, ops_mb1 = 3 * N ** 2, 2 * N ** 3 + 7 * N ** 2
    ax.loglog(N, ops_tj * tj[0] / ops_tj[0], "--", color="C0", label="TJ 3N² (scaled)")
    ax.loglog(N, ops_mb1 * mb1[0] / ops_mb1[0], "--", color="C1", label="MB1 2N³+7N² (scaled)")
    ax.set_xlabel("N (degrees of freedom)")
    ax.set_ylabel("cost per control step (µs)")
    ax.legend(fontsize=8)
    return fig


_MC_MEASURES = (("peak_ee_err", "peak EE error, arm 1 (mm)", MM, "(a) peak end-effector error"),
                ("effort", "thruster effort ∫|f| dt (N s)", 1.0, "(b) thruster effort"),
                ("torque_peak", "joint-torque peak (N m)", 1.0, "(c) joint-torque peak"))


def fig_mc_uncertainty(df, extras=None) -> Figure:
    """Monte-Carlo uncertainty study (beyond P&M §IV): median and 95th percentile over seeds
    of the peak EE error, thruster effort and joint-torque peak per controller and level."""
    table = monte_carlo_table(df)
    fig, axes = new_figure("mc_uncertainty", "Monte-Carlo study (beyond P&M §IV) — pm_capture vs model error",
                           1, 3, size=(11.0, 3.8))
    for ax, (m, ylabel, scale, title) in zip(axes, _MC_MEASURES):
        for k, (ctrl, grp) in enumerate(table.groupby("controller", sort=True)):
            grp = grp.sort_values("level")
            x = grp["level"].to_numpy(float) * 100
            lab = CTRL_LABEL.get(ctrl, ctrl)
            ax.plot(x, grp[f"{m}_median"].to_numpy(float) * scale, "o-", color=f"C{k}", label=f"{lab} median")
            ax.plot(x, grp[f"{m}_p95"].to_numpy(float) * scale, "v--", color=f"C{k}", label=f"{lab} 95th pct")
        ax.set_xlabel("model error level p (%)")
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=9)
        if m == "peak_ee_err":
            ax.set_yscale("log")
    axes[0].legend(fontsize=7)
    return fig


# ----------------------------------------------------------------------------- U&Y
def _uy_run(df, scenario, what):
    return select_run(df, {"scenario.name": scenario}, what)


def _joint_rates(ax, run, robot, title):
    for name in robot.joint_names:
        ax.plot(_t(run), _col(run, f"v_{name}") * DEG, label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint rate (deg/s)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def _base_rotation(ax, run, title, which=("alpha", "beta", "gamma")):
    names = {"alpha": "α (about x)", "beta": "β (about y)", "gamma": "γ (about z)"}
    for w in which:
        ax.plot(_t(run), _col(run, f"base_{w}") * DEG, label=names[w])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("base rotation (deg)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def _base_translation(ax, run, title):
    for w in ("x", "y"):
        v = _col(run, f"base_{w}")
        ax.plot(_t(run), v - v[0], label=f"{w}0 − {w}0(0)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("base displacement (m)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def _snapshots(ax, run, robot, title, n=5):
    qs = configurations(run, robot)
    idx = np.unique(np.linspace(0, len(run) - 1, n).round().astype(int))
    draw_snapshots(ax, robot, qs[idx], _t(run)[idx])
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=6, loc="best")


def _counter_momentum(ax, run, title, axes_=("x", "y", "z")):
    for w in axes_:
        ax.plot(_t(run), _col(run, f"lc_{w}"), label=f"L_c,{w}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("counter momentum (N m s)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def fig_uy3_deploy(df, extras=None) -> Figure:
    """U&Y Fig. 3 (A1, deployment): (b) joint rates, (c) base rotation, (d) base translation,
    (e) postural change in the x-y plane."""
    run = _uy_run(df, "uy_deploy", "U&Y Fig. 3")
    robot = robot_for(run)
    fig, (b, c, d, e) = new_figure("uy_fig3", "U&Y Fig. 3 — simulation A1, deployment", 2, 2, size=(10.0, 7.5))
    _joint_rates(b, run, robot, "(b) given joint rates")
    _base_rotation(c, run, "(c) rotational movement of the satellite")
    _base_translation(d, run, "(d) translational movement of the satellite")
    _snapshots(e, run, robot, "(e) course of postural change (x-y plane)")
    return fig


def fig_uy4_cyclic(df, extras=None) -> Figure:
    """U&Y Fig. 4 (A2, cyclic joint motion): (a) joint rates, (b) postural change, and the
    net attitude change of the satellite."""
    run = _uy_run(df, "uy_cyclic", "U&Y Fig. 4")
    robot = robot_for(run)
    fig, (a, b, c) = new_figure("uy_fig4", "U&Y Fig. 4 — simulation A2, attitude change by a cyclic arm motion",
                                1, 3, size=(12.0, 4.2))
    _joint_rates(a, run, robot, "(a) given joint rates")
    _snapshots(b, run, robot, "(b) course of postural change (x-y plane)")
    _base_rotation(c, run, "net attitude change", which=("gamma",))
    return fig


def fig_uy5_capture(df, extras=None) -> Figure:
    """U&Y Fig. 5 (B, capture with a free base): (a) line, (b) EE speed, (c) joint rates,
    (d) base rotation, (e) base translation, (f) postural change."""
    run = _uy_run(df, "uy_capture", "U&Y Fig. 5")
    robot = robot_for(run)
    fig, (a, b, c, d, e, f) = new_figure("uy_fig5", "U&Y Fig. 5 — simulation B, capture without attitude control",
                                         2, 3, size=(13.0, 7.5))
    t = _t(run)
    a.plot(_col(run, "ee_des_x"), _col(run, "ee_des_y"), "-", color="k", lw=3, alpha=0.3, label="prescribed line")
    a.plot(_col(run, "ee_x"), _col(run, "ee_y"), "-", color="C3", label="end effector")
    draw_snapshots(a, robot, configurations(run, robot)[:1], t[:1], labels=["initial posture"])
    a.set_title("(a) initial posture and prescribed trajectory", fontsize=9)
    a.legend(fontsize=7)
    pos = np.stack([_col(run, f"ee_{w}") for w in "xyz"], axis=1)
    des = np.stack([_col(run, f"ee_des_{w}") for w in "xyz"], axis=1)
    if len(t) > 1:
        b.plot(t, np.linalg.norm(np.gradient(des, t, axis=0), axis=1), color="k", lw=3, alpha=0.3,
               label="prescribed")
        b.plot(t, np.linalg.norm(np.gradient(pos, t, axis=0), axis=1), color="C3", label="end effector")
    b.set_xlabel("t (s)")
    b.set_ylabel("EE speed (m/s)")
    b.set_title("(b) motion rate of the end effector", fontsize=9)
    b.legend(fontsize=7)
    _joint_rates(c, run, robot, "(c) joint rates by RMRC with J* (Eq. 22)")
    _base_rotation(d, run, "(d) rotational movement of the satellite")
    _base_translation(e, run, "(e) translational movement of the satellite")
    _snapshots(f, run, robot, "(f) course of postural change (x-y plane)")
    return fig


def fig_uy6_capture_3axis(df, extras=None) -> Figure:
    """U&Y Fig. 6 (C1, 3-axis attitude control): (a) required counter momentum, (b) postural change."""
    run = _uy_run(df, "uy_capture_3axis", "U&Y Fig. 6")
    robot = robot_for(run)
    fig, (a, b) = new_figure("uy_fig6", "U&Y Fig. 6 — simulation C1, capture under 3-axis attitude control",
                             1, 2, size=(10.0, 4.2))
    _counter_momentum(a, run, "(a) required counter momentum (inertial)")
    _snapshots(b, run, robot, "(b) course of postural change (x-y plane)")
    return fig


def fig_uy7_capture_2axis(df, extras=None) -> Figure:
    """U&Y Fig. 7 (C2, 2-axis attitude control, roll free): (a) counter momentum, (b) roll,
    (c) postural change."""
    run = _uy_run(df, "uy_capture_2axis", "U&Y Fig. 7")
    robot = robot_for(run)
    fig, (a, b, c) = new_figure("uy_fig7", "U&Y Fig. 7 — simulation C2, capture under 2-axis control (roll free)",
                                1, 3, size=(13.0, 4.2))
    _counter_momentum(a, run, "(a) required counter momentum (inertial)")
    _base_rotation(b, run, "(b) rotational movement of the satellite (roll γ free)")
    _snapshots(c, run, robot, "(c) course of postural change (x-y plane)")
    return fig


def fig_uy_jstar(df, extras=None) -> Figure:
    """U&Y §III: the generalized Jacobian J* approaches the fixed-base Jacobian as the
    satellite's mass and inertia grow (jstar_convergence.json)."""
    data = (extras or {}).get("jstar_convergence")
    if not data:
        raise NotInDataset("U&Y J* limit: jstar_convergence.json is not in this dataset")
    s = np.asarray(data["scales"], float)
    g = np.asarray(data["gaps"], float)
    fig, (ax,) = new_figure("uy_jstar", f"U&Y §III — J* → fixed-base Jacobian ({data.get('robot', '?')})")
    ax.loglog(s, g, "o-", label="‖J* − J_fixed‖")
    ax.loglog(s, g[0] * s[0] / s, ":", color="0.5", label="∝ 1/scale")
    ax.set_xlabel("satellite mass and inertia scale (–)")
    ax.set_ylabel("‖J* − J_fixed‖ (m/rad)")
    ax.legend(fontsize=8)
    return fig


@dataclass(frozen=True)
class FigureSpec:
    id: str
    paper: str
    caption: str
    build: Callable


FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec("pm_fig2", "P&M", "P&M Fig. 2 — spacecraft attitude error through the Euler-angle singularity "
               "(β = 90° at t = 4.75 s): MB1's error grows past it, MB2 (Euler parameters) tracks. "
               "Scenario pm_3d_singularity.", fig_pm2_singularity),
    FigureSpec("pm_fig4a", "P&M", "P&M Fig. 4(a) — joint angles of the MB1 capture run (10 % model error): "
               "arms at home during the chase, smooth motion during capture; the antenna keeps its inertial "
               "attitude.", fig_pm4a_joint_angles),
    FigureSpec("pm_fig4b", "P&M", "P&M Fig. 4(b) — view of the maneuver, robot to scale (spacecraft drawn as the "
               "circle through its appendage mounts), target path dotted and marked ×; animated in "
               "figures/pm_fig4b.gif.", fig_pm4b_snapshots),
    FigureSpec("pm_fig5", "P&M", "P&M Fig. 5 — spacecraft torque n_z with (a) a symmetric grasp and (b) a 5° "
               "misalignment (MB1); shaded: the capture window 11 < t < 15 s.", fig_pm5_grasp_torque),
    FigureSpec("pm_fig6", "P&M", "P&M Fig. 6 — deceleration a2 = 0.2 a1 (solid) vs a2 = a1 (dashed), MB1: "
               "(a) thruster forces, (b) spacecraft torque, (c) end-effector errors.", fig_pm6_decel_ratio),
    FigureSpec("pm_fig7", "P&M", "P&M Fig. 7 — MB1 (solid) vs TJ (dashed), 10 % model error: (a) tracking error "
               "of end-effector 1, (b) thruster forces, (c) joint torques of manipulator 1.", fig_pm7_mb1_vs_tj),
    FigureSpec("pm_table1", "P&M", "P&M Table I, measured — controller cost per step against the number of DOF N; "
               "dashed: the table's multiplication counts scaled to the smallest N.", fig_pm_table1_cost),
    FigureSpec("mc_uncertainty", "P&M", "Monte-Carlo study (beyond P&M §IV, which shows one perturbed model) — "
               "median (solid) and 95th percentile (dashed) over seeds, per controller and model error level.",
               fig_mc_uncertainty),
    FigureSpec("uy_fig3", "U&Y", "U&Y Fig. 3 — simulation A1, deployment from (0, −135, −90)° to (0, 0, 0): "
               "(b) joint rates, (c) satellite rotation, (d) satellite translation, (e) postural change.",
               fig_uy3_deploy),
    FigureSpec("uy_fig4", "U&Y", "U&Y Fig. 4 — simulation A2, cyclic joint motion: (a) joint rates, (b) postural "
               "change; right: the satellite's net attitude change.", fig_uy4_cyclic),
    FigureSpec("uy_fig5", "U&Y", "U&Y Fig. 5 — simulation B, capture along a straight line, free base (RMRC with "
               "J*): (a) line, (b) end-effector speed, (c) joint rates, (d) satellite rotation, (e) satellite "
               "translation, (f) postural change.", fig_uy5_capture),
    FigureSpec("uy_fig6", "U&Y", "U&Y Fig. 6 — simulation C1, 3-axis attitude control: (a) required counter "
               "momentum, (b) postural change.", fig_uy6_capture_3axis),
    FigureSpec("uy_fig7", "U&Y", "U&Y Fig. 7 — simulation C2, 2-axis attitude control, roll free: (a) required "
               "counter momentum, (b) satellite rotation, (c) postural change.", fig_uy7_capture_2axis),
    FigureSpec("uy_jstar", "U&Y", "U&Y §III — ‖J* − J_fixed‖ against the satellite mass/inertia scale: the "
               "generalized Jacobian tends to the fixed-base Jacobian.", fig_uy_jstar),
)
