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
                   robot_for, select_run)
from .drawing import draw_snapshots, robot_outline
from .io import write_bytes_atomic

__all__ = ["FigureSpec", "FIGURES", "new_figure", "save_figure",
           "fig_pm2_singularity", "fig_pm4a_joint_angles", "fig_pm4b_snapshots", "fig_pm5_grasp_torque",
           "fig_pm6_decel_ratio", "fig_pm7_mb1_vs_tj", "fig_pm7_seeds", "fig_pm_spatial_capture", "fig_pm_spatial_6dof",
           "fig_pm_table1_cost", "fig_mc_uncertainty", "fig_pm_measurement",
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
    """Write ``out_dir/name.<fmt>`` for each format, atomically; returns {fmt: path}.

    The layout is computed once, for the first format, and kept for the others (the constrained
    layout is about half of a figure's drawing time)."""
    out = {}
    for k, fmt in enumerate(formats):
        if k == 1:
            fig.set_layout_engine("none")   # keep the positions just computed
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
_FIG2_LABELS = {"mb1_20hz": "MB1 20 Hz", "mb1_20hz_me10": "MB1 20 Hz, 10 %",
                "mb1_stiff_20hz_me10": "MB1 stiff, 20 Hz, 10 %", "mb1_switch_stiff_20hz_me10": "MB1 switching sets, stiff, 20 Hz, 10 %"}


def fig_pm2_singularity(df, extras=None) -> Figure:
    """P&M Fig. 2 on pm_spatial_2arm: (a) attitude error of MB1 and MB2, and of the MB1 runs at 20 Hz,
    10 % model error, stiff gains and switching Euler-angle sets when present, (b) actual pitch beta
    (continued Euler angles) and the desired beta, (c) the condition number of S0(delta), (d) MB1's
    largest command over its limit (before clipping) per output interval."""
    from .claims import _FIG2, _FIG2_VARIANTS, _fig2_runs

    mb1, mb2 = _fig2_runs(df)
    runs = {"mb1": mb1, "mb2": mb2}
    for tag, keys in _FIG2_VARIANTS.items():
        try:
            runs[tag] = select_run(df, {**_FIG2, **keys})
        except NotInDataset:
            continue
    fig, (ax, axb, axc, axd) = new_figure("pm_fig2", "P&M Fig. 2 — through the Euler-angle singularity (β = 90° at 4.75 s), "
                                          "pm_spatial_2arm", 4, 1, size=(7.0, 9.0), sharex=True)
    styles = {"mb1": dict(color="C0", lw=2.2), "mb2": dict(color="C1", lw=1.2, ls="--"),
              "mb1_20hz": dict(color="C2", lw=1.0), "mb1_20hz_me10": dict(color="C4", lw=1.0),
              "mb1_stiff_20hz_me10": dict(color="C3", lw=1.0), "mb1_switch_stiff_20hz_me10": dict(color="C5", lw=1.0, ls="-.")}
    label = {"mb1": CTRL_LABEL["mb1"], "mb2": CTRL_LABEL["mb2"], **_FIG2_LABELS}
    for c, run in runs.items():
        ax.semilogy(_t(run), np.maximum(_col(run, "sc_att_err") * DEG, 1e-9), label=_tag(run, label[c]), **styles[c])
        if c in ("mb1", "mb2"):
            axb.plot(_t(run), _col(run, "beta") * DEG, label=f"{_tag(run, label[c])}: β actual", **styles[c])
            axc.semilogy(_t(run), _col(run, "S0_cond"), label=_tag(run, label[c]), **styles[c])
        if c != "mb2" and "u_cmd_peak_ratio" in run.columns:
            axd.semilogy(_t(run), np.maximum(_col(run, "u_cmd_peak_ratio"), 1e-6), label=_tag(run, label[c]), **styles[c])
        if run.attrs.get("status", "ok") != "ok":  # where the run stopped
            t_end = float(_t(run)[-1])
            for a in (ax, axb, axc):
                a.axvline(t_end, color=styles[c]["color"], ls="-.", lw=0.8, label="_stop")
    for a in (ax, axb, axc, axd):
        a.axvline(4.75, color="0.5", ls=":", lw=1.0, label="_singularity")
    ax.set_ylabel("attitude error (deg)")
    ax.set_title("(a) spacecraft attitude error angle (log scale)", fontsize=9)
    ax.legend(fontsize=7)
    run = runs["mb2"]
    axb.plot(_t(run), _col(run, "beta_des") * DEG, color="k", lw=0.8, ls=":", label="β desired")
    axb.axhline(90.0, color="r", ls="--", lw=0.8, label="_beta 90")
    axb.set_ylabel("pitch β (deg)")
    axb.set_title("(b) pitch angle, actual and desired (T0 = Rz(γ) Ry(β) Rx(α))", fontsize=9)
    axb.legend(fontsize=8)
    axc.set_ylabel("cond S0(δ) (-)")
    axc.set_title("(c) conditioning of S0(δ), Eq. (15), at the actual attitude (nothing imposed)", fontsize=9)
    axc.legend(fontsize=8)
    axd.axhline(1.0, color="r", ls="--", lw=0.8, label="_limit")
    axd.set_ylabel("peak |u_cmd| / limit (-)")
    axd.set_xlabel("t (s)")
    axd.set_title("(d) MB1's largest actuator command over its limit, before clipping", fontsize=9)
    if axd.lines[:-1]:
        axd.legend(fontsize=7)
    return fig


_MEASUREMENT_RUNS = (("mb1", "inertial (every update)", dict(color="C0", lw=2.0)),
                     ("mb1_estimated", "estimated (model integrated from t = 0)", dict(color="C3", lw=1.2)),
                     ("mb1_mixed", "mixed (inertial from 10 s)", dict(color="C2", lw=1.2, ls="--")))


def fig_pm_measurement(df, extras=None) -> Figure:
    """P&M §III.1 measurement strategies on pm_capture (MB1, 10 % model error, seed 0): the first end
    effector's error with inertial feedback, with the state estimated by integrating the controller's
    model in real time, and mixed (inertial feedback in the terminal phase)."""
    keys = {"scenario.name": "pm_capture", "uncertainty.level": 0.1, "uncertainty.seed": 0,
            "planner.decel_ratio": 0.2, "planner.grasp_misalignment_deg": 0.0}
    runs = [(select_run(df, {**keys, "controller.name": c}, "§III.1 measurement"), lab, st) for c, lab, st in _MEASUREMENT_RUNS]
    fig, (ax,) = new_figure("pm_measurement", "P&M §III.1 — where q̂ comes from: MB1 on pm_capture, 10 % model error", 1, 1,
                         size=(7.0, 3.8))
    for run, lab, st in runs:
        ax.semilogy(_t(run), np.maximum(_col(run, "ee_pos_err_arm1_ee") * 1e3, 1e-9), label=_tag(run, lab), **st)
    ax.axvline(10.0, color="0.5", ls=":", lw=1.0, label="_inertial from")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("first end-effector error (mm)")
    ax.legend(fontsize=8)
    return fig


def fig_pm4a_joint_angles(df, extras=None) -> Figure:
    """P&M Fig. 4(a): joint angle histories of the MB1 capture run."""
    run = _pm_run(df, "P&M Fig. 4(a)", **{"controller.name": "mb1"})
    robot = robot_for(run)
    fig, (ax,) = new_figure("pm_fig4a", "P&M Fig. 4(a) — joint angles, MB1, 10 % model error")
    for name in robot.joint_names:
        ax.plot(_t(run), _col(run, f"q_{name}") * DEG, label=name)
    _mark_capture(ax, run, label="capture start")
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
    """P&M Fig. 6: a2 = 0.2 a1 vs a2 = a1 — (a) thruster forces, (b) spacecraft torque, (c) first EE error."""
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
        c.plot(t, _col(run, "ee_pos_err_arm1_ee") * MM, ls, color="C3", label=f"{tag}: arm 1 (first)")
        c.plot(t, _col(run, "ee_pos_err_arm2_ee") * MM, ls, color="C4", lw=0.8, label=f"{tag}: arm 2")
        _mark_capture(c, run, label=f"capture start, {tag}")
    a.set_ylabel("thruster force (N)")
    a.set_title("(a) thruster forces, spacecraft frame", fontsize=9)
    b.set_ylabel("torque n_z (N m)")
    b.set_title("(b) spacecraft torque", fontsize=9)
    c.set_ylabel("EE position error (mm)")
    c.set_title("(c) first end-effector positioning error", fontsize=9)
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
    _mark_capture(a, runs["mb1"], label="capture start")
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


def fig_pm7_seeds(df, extras=None) -> Figure:
    """P&M Fig. 7(a) over seeds: TJ / MB1 peak arm-1 EE error per seed (whole run, chase, capture),
    and MB1's chase and capture peaks; 10 % model error, every body perturbed."""
    from .claims import FIG7_MIN_SEEDS, fig7_seed_ratios

    by_seed = fig7_seed_ratios(df)
    if not by_seed:
        raise NotInDataset("P&M Fig. 7(a) over seeds: no seeds with MB1 and TJ runs at 10 % model error")
    fig, (a, b) = new_figure("pm_fig7_seeds", f"P&M Fig. 7(a) over {len(by_seed)} seeds — TJ / MB1 peak error, "
                             "10 % model error", 1, 2, size=(10.0, 4.2))
    seeds = np.array(list(by_seed), float)
    phases = ("whole", "chase", "capture")
    data = [np.array([r[ph] for r in by_seed.values()], float) for ph in phases]
    a.boxplot(data, positions=[1, 2, 3], widths=0.5, whis=(0, 100))
    for k, d in enumerate(data):
        a.plot(np.full(len(d), k + 1.0) + np.linspace(-0.12, 0.12, len(d)), d, "o", ms=3, alpha=0.6, color=f"C{k}",
               label=f"{phases[k]} run" if k == 0 else phases[k])
    a.axhline(40.0, color="r", ls="--", lw=0.8, label="paper: ≈ 40×")
    a.axhspan(30.0, 50.0, color="r", alpha=0.08, label="_band")
    a.set_xticks([1, 2, 3], ["whole run", "chase", "capture"])
    a.set_yscale("log")
    a.set_ylabel("TJ / MB1 peak EE error (-)")
    a.set_title(f"(a) ratio per seed (box: quartiles, whiskers: range; claim needs ≥ {FIG7_MIN_SEEDS})", fontsize=9)
    a.legend(fontsize=7)
    b.semilogy(seeds, [r["mb1_chase_m"] * MM for r in by_seed.values()], "o", label="MB1 chase peak")
    b.semilogy(seeds, [r["mb1_capture_m"] * MM for r in by_seed.values()], "s", label="MB1 capture peak")
    b.semilogy(seeds, [r["tj_whole_m"] * MM for r in by_seed.values()], "^", label="TJ peak")
    b.set_xlabel("model-error seed (-)")
    b.set_ylabel("peak EE error, arm 1 (mm)")
    b.set_title("(b) peaks per seed", fontsize=9)
    b.legend(fontsize=7)
    return fig


def fig_pm_spatial_capture(df, extras=None) -> Figure:
    """pm_spatial_capture: (a) arm-1 EE error of MB1, MB2, TJ (10 % model error) and MB1 exact,
    (b) 3-D view of the spacecraft, end-effector and target paths (MB1, 10 %)."""
    def run_of(c, level):
        return select_run(df, {"scenario.name": "pm_spatial_capture", "controller.name": c,
                               "uncertainty.level": level}, "pm_spatial_capture")

    runs = {(c, 0.1): run_of(c, 0.1) for c in ("mb1", "mb2", "tj")}
    runs[("mb1", 0.0)] = run_of("mb1", 0.0)
    fig, (a, b) = new_figure("pm_spatial_capture", "P&M in 3-D — pm_spatial_2arm chasing and capturing a tumbling "
                             "target with both arms", 1, 2, size=(11.0, 4.6))
    styles = {("mb1", 0.1): dict(color="C0", lw=2.5, alpha=0.6), ("mb2", 0.1): dict(color="C1", lw=1.0, ls="--"),
              ("tj", 0.1): dict(color="C2", lw=1.2), ("mb1", 0.0): dict(color="k", lw=1.0, ls=":")}
    for (c, lv), run in runs.items():
        a.semilogy(_t(run), np.maximum(_col(run, "ee_pos_err_arm1_ee") * MM, 1e-9),
                   label=_tag(run, f"{CTRL_LABEL[c]}, {lv:.0%} model error"), **styles[(c, lv)])
    _mark_capture(a, runs[("mb1", 0.1)], label="capture start")
    a.set_xlabel("t (s)")
    a.set_ylabel("EE position error, arm 1 (mm)")
    a.set_title("(a) tracking error of end-effector 1 (log scale)", fontsize=9)
    a.legend(fontsize=7)
    pos_b = b.get_subplotspec()
    b.remove()
    b = fig.add_subplot(pos_b, projection="3d")
    run = runs[("mb1", 0.1)]
    robot = robot_for(run)
    qs = configurations(run, robot)
    sc = np.array([robot.body_poses(q)[robot.body_names[0]][0] for q in qs])
    b.plot(sc[:, 0], sc[:, 1], sc[:, 2], "-", color="0.4", label="spacecraft CM")
    for ee, color in zip(robot.end_effector_names[:2], ("C0", "C1")):
        p = np.array([robot.end_effector_poses(q)[ee][0] for q in qs])
        b.plot(p[:, 0], p[:, 1], p[:, 2], "-", color=color, lw=1.0, label=ee)
    b.plot(_col(run, "target_x"), _col(run, "target_y"), _col(run, "target_z"), ":", color="r", label="target")
    b.set_xlabel("x (m)")
    b.set_ylabel("y (m)")
    b.set_zlabel("z (m)")
    b.set_title("(b) paths, MB1 at 10 % model error", fontsize=9)
    b.legend(fontsize=7)
    return fig


def fig_pm_table1_cost(df, extras=None) -> Figure:
    """P&M Table I, counted: (a) multiplications per control step vs DOF N -- the laws with the model
    given (Table I's accounting) and the whole step on the robot's generated graph -- against the
    table's 3N² and 2N³ + 7N²; (b) wall time per step (secondary, machine-dependent)."""
    ops = ((extras or {}).get("table1") or {}).get("operations")
    if not ops:
        raise NotInDataset("P&M Table I: table1.json has no operation counts")
    fig, (ax, axw) = new_figure("pm_table1", "P&M Table I — operations per control step vs N (counted from the "
                                "expression graphs)", 1, 2, size=(10.0, 4.2))
    for fam, marker in (("planar", "o"), ("spatial", "^")):
        R = sorted((r for r in ops if r["family"] == fam), key=lambda r: r["N"])
        if not R:
            continue
        N = np.array([r["N"] for r in R], float)
        for c, color in (("tj", "C0"), ("mb1", "C1")):
            ax.loglog(N, [r[f"law_{c}_mul"] for r in R], marker + "-", color=color, label=f"{c.upper()} law, {fam}")
            ax.loglog(N, [r[f"step_{c}_mul"] for r in R], marker + ":", color=color, mfc="none",
                      label=f"{c.upper()} whole step, {fam}")
        if "law_mb1_eq23_mul" in R[0]:
            ax.loglog(N, [r["law_mb1_eq23_mul"] for r in R], marker + "-.", color="C3", mfc="none",
                      label=f"MB1 law, Eq. 23 formed, {fam}")
    Nall = np.array(sorted({r["N"] for r in ops}), float)
    ax.loglog(Nall, 3 * Nall ** 2, "--", color="C0", lw=0.8, label="Table I: 3N²")
    ax.loglog(Nall, 2 * Nall ** 3 + 7 * Nall ** 2, "--", color="C1", lw=0.8, label="Table I: 2N³ + 7N²")
    ax.set_xlabel("N (degrees of freedom)")
    ax.set_ylabel("multiplications per step (-)")
    ax.set_title("(a) multiplications: law graphs (model given) and whole step", fontsize=9)
    ax.legend(fontsize=7)
    wall = sorted((extras["table1"].get("rows") or []), key=lambda r: r["N"])
    if wall:
        Nw = [r["N"] for r in wall]
        axw.loglog(Nw, [r["tj_us"] for r in wall], "o-", color="C0", label="TJ")
        axw.loglog(Nw, [r["mb1_us"] for r in wall], "s-", color="C1", label="MB1")
        axw.legend(fontsize=8)
    axw.set_xlabel("N (degrees of freedom)")
    axw.set_ylabel("wall time per step (µs)")
    axw.set_title("(b) wall time, planar (secondary: Python overhead, this machine)", fontsize=9)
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
            # MB2 coincides with MB1 on the planar robot: drawn thin with crosses over MB1's thick line
            st = (dict(lw=3.5, alpha=0.45, marker="o", ms=7) if ctrl == "mb1" else
                  dict(lw=1.0, marker="x", ms=7, zorder=3) if ctrl == "mb2" else dict(lw=1.5, marker="s", ms=4))
            ax.plot(x, grp[f"{m}_median"].to_numpy(float) * scale, "-", color=f"C{k}", label=f"{lab} median", **st)
            ax.plot(x, grp[f"{m}_p95"].to_numpy(float) * scale, "--", color=f"C{k}", label=f"{lab} 95th pct", **st)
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
    """U&Y Fig. 3 (A1, deployment): (a) initial posture, (b) joint rates, (c) base rotation,
    (d) base translation, (e) postural change in the x-y plane."""
    run = _uy_run(df, "uy_deploy", "U&Y Fig. 3")
    robot = robot_for(run)
    fig, (a, b, c, d, e, spare) = new_figure("uy_fig3", "U&Y Fig. 3 — simulation A1, deployment", 2, 3,
                                             size=(13.0, 7.5))
    spare.set_axis_off()
    draw_snapshots(a, robot, configurations(run, robot)[:1], _t(run)[:1], labels=["initial posture (folded)"])
    a.set_title("(a) initial posture (x-y plane)", fontsize=9)
    a.legend(fontsize=7)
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
    """U&Y Fig. 5 (B, capture with a free base): (a) line and initial posture in 3-D, (b) EE speed, (c) joint rates,
    (d) base rotation, (e) base translation, (f) postural change."""
    run = _uy_run(df, "uy_capture", "U&Y Fig. 5")
    robot = robot_for(run)
    fig, (a, b, c, d, e, f) = new_figure("uy_fig5", "U&Y Fig. 5 — simulation B, capture without attitude control",
                                         2, 3, size=(13.0, 7.5))
    t = _t(run)
    # (a) in 3-D: the line rises out of the x-y plane (target_offset has a z component)
    pos_a = a.get_subplotspec()
    a.remove()
    a = fig.add_subplot(pos_a, projection="3d")
    a.plot(_col(run, "ee_des_x"), _col(run, "ee_des_y"), _col(run, "ee_des_z"), "-", color="k", lw=3, alpha=0.3,
           label="prescribed line")
    a.plot(_col(run, "ee_x"), _col(run, "ee_y"), _col(run, "ee_z"), "-", color="C3", label="end effector")
    o = robot_outline(robot, configurations(run, robot)[0])
    for k, ch in enumerate(o["chains"]):
        pts = np.vstack([o["center"], ch])
        a.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color="C0", ms=2.5, label="initial posture" if k == 0 else "_arm")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_zlabel("z (m)")
    a.set_title("(a) initial posture and prescribed trajectory (3-D)", fontsize=9)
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


def fig_pm_spatial_6dof(df, extras=None) -> Figure:
    """pm_spatial_6dof_capture (6n+6 outputs, exact model): (a) both hands' position error and
    (b) their orientation error, MB1, MB2 and TJ."""
    runs = {c: select_run(df, {"scenario.name": "pm_spatial_6dof_capture", "controller.name": c,
                               "uncertainty.level": 0.0}, "pm_spatial_6dof_capture") for c in ("mb1", "mb2", "tj")}
    fig, (a, b) = new_figure("pm_spatial_6dof", "P&M with 6-DOF arms — pm_spatial_6dof capturing a tumbling target "
                             "with both hands' position and orientation controlled (exact model)", 1, 2,
                             size=(11.0, 4.2))
    styles = {"mb1": dict(color="C0", lw=2.5, alpha=0.6), "mb2": dict(color="C1", lw=1.0, ls="--"),
              "tj": dict(color="C2", lw=1.2)}
    for c, run in runs.items():
        for hand, ls in (("arm1_ee", None), ("arm2_ee", ":")):
            style = {**styles[c], **({"ls": ls} if ls else {})}
            label = _tag(run, f"{CTRL_LABEL[c]}, {hand}")
            a.semilogy(_t(run), np.maximum(_col(run, f"ee_pos_err_{hand}") * MM, 1e-9), label=label, **style)
            b.semilogy(_t(run), np.maximum(_col(run, f"ee_att_err_{hand}"), 1e-12), label=label, **style)
    for ax, ylabel, title in ((a, "hand position error (mm)", "(a) position of each hand"),
                              (b, "hand orientation error (rad)", "(b) orientation of each hand")):
        _mark_capture(ax, runs["mb1"], label="capture start")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(title + " (log scale)", fontsize=9)
        ax.legend(fontsize=6)
    return fig


@dataclass(frozen=True)
class FigureSpec:
    """A paper figure: ``build(df, extras) -> Figure``; ``shows``: the ids of the claims
    (:data:`freeflyer.report.CLAIMS`) it shows, which the report links to it."""

    id: str
    paper: str
    caption: str
    build: Callable
    shows: tuple[str, ...] = ()


FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec("pm_fig2", "P&M", "P&M Fig. 2 on pm_spatial_2arm (both arms in task space, antenna held inertially) — "
               "(a) spacecraft attitude error, (b) actual β of MB1 and MB2 (continued Euler angles) and the desired β, "
               "(c) cond S0(δ), (d) MB1's largest command over its limit. Nothing imposed: MB1 solves Eq. (15)/(19) "
               "however ill-conditioned S0 is and passes β = 90° in exact arithmetic; its error grows after the "
               "crossing, and its commands pass the actuator limits there, with a 20 Hz sample rate, 10 % model error "
               "and stiff gains; switching Euler-angle sets (the paper's remedy) tracks through under the same "
               "conditions, as MB2 does. Scenario pm_3d_singularity.", fig_pm2_singularity,
               shows=("pm_fig2_singularity", "pm_fig2_error_grows", "pm_fig2_euler_switching")),
    FigureSpec("pm_measurement", "P&M", "P&M §III.1 measurement strategies (controller.params.measurement) — the "
               "first end effector's error on pm_capture, MB1 with 10 % model error: inertial feedback; the state "
               "estimated by integrating the controller's own model in real time from the measured initial state "
               "(the model error makes the estimate, and so the robot, drift: nothing corrects it); mixed, inertial "
               "feedback from 10 s (the terminal phase), which brings the capture back to the inertial run's error.",
               fig_pm_measurement, shows=("pm_measurement_strategies",)),
    FigureSpec("pm_fig4a", "P&M", "P&M Fig. 4(a) — joint angles of the MB1 capture run (10 % model error): "
               "arms at home during the chase, smooth motion during capture; the antenna keeps its inertial "
               "attitude.", fig_pm4a_joint_angles),
    FigureSpec("pm_fig4b", "P&M", "P&M Fig. 4(b) — view of the maneuver, robot to scale (spacecraft drawn as the "
               "uniform box of its mass and inertia), target path dotted and marked ×; animated in "
               "figures/pm_fig4b.gif.", fig_pm4b_snapshots),
    FigureSpec("pm_fig5", "P&M", "P&M Fig. 5 — spacecraft torque n_z with (a) a symmetric grasp and (b) a 5° "
               "misalignment (MB1); shaded: the capture window 11 < t < 15 s.", fig_pm5_grasp_torque,
               shows=("pm_fig5_symmetric_grasp",)),
    FigureSpec("pm_fig6", "P&M", "P&M Fig. 6 — deceleration a2 = 0.2 a1 (solid) vs a2 = a1 (dashed), MB1: "
               "(a) thruster forces, (b) spacecraft torque, (c) end-effector positioning errors: the first (arm 1, the "
               "manipulator that starts at θ^(1) = (45°, 90°), §IV.2; pm_fig6_less_ee_error is judged on it over seeds) "
               "and arm 2. Seed 0.", fig_pm6_decel_ratio,
               shows=("pm_fig6_lower_thrust", "pm_fig6_lower_torque", "pm_fig6_less_ee_error")),
    FigureSpec("pm_fig7", "P&M", "P&M Fig. 7 — MB1 (solid) vs TJ (dashed), 10 % model error: (a) tracking error "
               "of end-effector 1, (b) thruster forces, (c) joint torques of manipulator 1.", fig_pm7_mb1_vs_tj,
               shows=("pm_fig7_thrusters_same", "pm_fig7_joint_torques_lower", "pm_fig7_errors_vanish")),
    FigureSpec("pm_fig7_seeds", "P&M", "P&M Fig. 7(a) over seeds — TJ / MB1 peak error of the first end effector "
               "for every model-error seed at 10 % (every body perturbed), whole run and chase and capture phases "
               "separately (chase: against the home posture on the spacecraft's desired pose, arms locked at home by "
               "the brake); (b) MB1's chase and capture peaks and TJ's peak per seed.", fig_pm7_seeds,
               shows=("pm_fig7_ee_error_ratio", "pm_fig7_mb1_chase_error_small")),
    FigureSpec("pm_spatial_capture", "P&M", "P&M in three dimensions — pm_spatial_2arm (two 3-DOF arms, pan/tilt "
               "antenna, 14 outputs) chasing (Eq. 40-43 per axis) and capturing a drifting, tumbling target: "
               "(a) arm-1 EE error of MB1, MB2, TJ at 10 % model error and MB1 exact; (b) paths.",
               fig_pm_spatial_capture,
               shows=("pm_spatial_exact_tracking", "pm_spatial_tj_vs_mb1")),
    FigureSpec("pm_spatial_6dof", "P&M", "P&M with 6-DOF arms (Eq. 20/29: 6n+6 outputs) — pm_spatial_6dof (two "
               "6-DOF arms, pan/tilt antenna, 20 outputs) capturing the tumbling target of pm_spatial_capture, both "
               "hands reaching their grasp points with the grasp orientation, exact model: (a) position and (b) "
               "orientation error of each hand, MB1 (δ_E), MB2 (Eq. 37 per hand) and TJ.", fig_pm_spatial_6dof,
               shows=("pm_spatial_6dof_exact_tracking",)),
    FigureSpec("pm_table1", "P&M", "P&M Table I, counted — (a) multiplications of one MB1 and one TJ step against N, "
               "counted from the CasADi expression graphs: the generated law graphs with the model given on each "
               "robot's sparsity (Table I's accounting; solid: as the controllers evaluate them, dash-dot: MB1 with "
               "H_hat = J^-T H J^-1 formed as Eq. 23 writes it) and the whole step on the robot's model (dotted), "
               "planar (N = 5…13) and spatial (N = 9, 12, 15); dashed: Table I's 3N² and 2N³ + 7N²; (b) wall time "
               "(secondary).", fig_pm_table1_cost,
               shows=("pm_table1_cost_growth", "pm_table1_tj_cheaper")),
    FigureSpec("mc_uncertainty", "P&M", "Monte-Carlo study (beyond P&M §IV, which shows one perturbed model) — "
               "median (solid) and 95th percentile (dashed) over seeds, per controller and model error level; MB2 "
               "(thin, crosses) lies on MB1 (thick): the planar laws differ by ~1e-12 of the error.",
               fig_mc_uncertainty,
               shows=("pm_mc_model_error", "pm_tj_comparable_under_uncertainty", "pm_mb1_mb2_identical")),
    FigureSpec("uy_fig3", "U&Y", "U&Y Fig. 3 — simulation A1, deployment from (0, −135, −90)° to (0, 0, 0): "
               "(a) initial posture, (b) joint rates, (c) satellite rotation, (d) satellite translation, (e) postural change.",
               fig_uy3_deploy,
               shows=("uy_a1_attitude_change", "uy_a1_momentum_conserved")),
    FigureSpec("uy_fig4", "U&Y", "U&Y Fig. 4 — simulation A2, cyclic joint motion: (a) joint rates, (b) postural "
               "change; right: the satellite's net attitude change.", fig_uy4_cyclic,
               shows=("uy_a2_cyclic_attitude_change",)),
    FigureSpec("uy_fig5", "U&Y", "U&Y Fig. 5 — simulation B, capture along a straight line, free base (RMRC with "
               "J*): (a) initial posture and the line in 3-D, (b) end-effector speed, (c) joint rates, (d) satellite rotation, (e) satellite "
               "translation, (f) postural change.", fig_uy5_capture,
               shows=("uy_b_line_tracking",)),
    FigureSpec("uy_fig6", "U&Y", "U&Y Fig. 6 — simulation C1, 3-axis attitude control: (a) required counter "
               "momentum, (b) postural change.", fig_uy6_capture_3axis,
               shows=("uy_c1_attitude_held", "uy_c2_less_counter_momentum")),
    FigureSpec("uy_fig7", "U&Y", "U&Y Fig. 7 — simulation C2, 2-axis attitude control, roll free: (a) required "
               "counter momentum, (b) satellite rotation, (c) postural change.", fig_uy7_capture_2axis,
               shows=("uy_c2_roll_free", "uy_c2_less_counter_momentum")),
    FigureSpec("uy_jstar", "U&Y", "U&Y §III — ‖J* − J_fixed‖ against the satellite mass/inertia scale: the "
               "generalized Jacobian tends to the fixed-base Jacobian.", fig_uy_jstar,
               shows=("uy_jstar_fixed_base_limit",)),
)
