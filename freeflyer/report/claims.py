"""The papers' claims, each measured on the dataset and judged by a stated rule.

:func:`claims` returns one dict per claim::

    {id, paper, claim, paper_value, measured, holds, note, explanation}

``measured`` is a dict of the numbers the verdict rests on (named with their unit); ``holds``
is True/False by the rule written in ``note``, or None when the runs it needs are not in the
dataset (``note`` then also says what is missing); ``explanation`` is one sentence where our
result differs from the paper's (None otherwise). Nothing here is a copied result: every
number comes from the runs or from the extra JSON files of the results root.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .data import (PM_PAPER_RUN, PM_T_F, NotInDataset, capture_start, monte_carlo_table, robot_for, select_run,
                   table1_costs, thrust_magnitude)

__all__ = ["claims", "CLAIMS", "Claim"]

DEG = np.pi / 180.0
_PM6_LO, _PM6_HI = PM_T_F / 3.0, PM_T_F   # s: after the acceleration segment, up to the grasp at t_f


@dataclass(frozen=True)
class Claim:
    id: str
    paper: str
    claim: str
    paper_value: str
    rule: str
    measure: Callable   # (df, extras) -> (measured: dict, holds: bool, explanation: str | None)


def _ok(run):
    """A claim is judged on runs that ended ok; a run that failed or diverged is reported."""
    if run.attrs["status"] != "ok":
        raise NotInDataset(f"run {run.attrs['run']} ended {run.attrs['status']}: {run.attrs['message']}")
    return run


def _pm(df, what, **keys):
    return _ok(select_run(df, {**PM_PAPER_RUN, **keys}, what))


def _arr(run, col):
    if col not in run.columns:
        raise NotInDataset(f"run {run.attrs.get('run')}: no column {col}")
    return run[col].to_numpy(float)


def _trapz(y, t):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


def _in(lo, x, hi):
    return lo <= x <= hi


# ----------------------------------------------------------------------------- P&M Fig. 7
def _fig7(df):
    return _pm(df, "Fig. 7", **{"controller.name": "mb1"}), _pm(df, "Fig. 7", **{"controller.name": "tj"})


def _pm7_ee_ratio(df, extras):
    mb1, tj = _fig7(df)
    e_mb1, e_tj = _arr(mb1, "ee_pos_err_arm1_ee"), _arr(tj, "ee_pos_err_arm1_ee")
    ratio = float(np.nanmax(e_tj) / np.nanmax(e_mb1))
    c_mb1, c_tj = mb1["phase"].to_numpy() == "capture", tj["phase"].to_numpy() == "capture"
    cap_ratio = (float(np.nanmax(e_tj[c_tj]) / np.nanmax(e_mb1[c_mb1])) if c_tj.any() and c_mb1.any() else None)
    k = int(np.nanargmax(e_mb1))
    m = {"tj_peak_m": float(np.nanmax(e_tj)), "mb1_peak_m": float(np.nanmax(e_mb1)), "ratio": ratio,
         "capture_phase_ratio": cap_ratio, "mb1_peak_t_s": float(mb1["t"].iloc[k]),
         "mb1_peak_phase": str(mb1["phase"].iloc[k])}
    expl = None
    if not _in(30.0, ratio, 50.0):
        expl = (f"Our MB1 peak ({m['mb1_peak_m'] * 1e3:.3g} mm at t = {m['mb1_peak_t_s']:.2f} s, "
                f"{m['mb1_peak_phase']} phase) depends on the model-error draw, and the paper gives neither which "
                "masses it perturbed nor how, so the ratio follows our uniform ±10 % draw (seed 0; the Monte-Carlo "
                "study shows the spread).")
    return m, _in(10.0, ratio, 160.0), expl


def _pm7_thrusters(df, extras):
    mb1, tj = _fig7(df)
    f_mb1, f_tj = thrust_magnitude(mb1), thrust_magnitude(tj)
    ratio = float(np.nanmax(f_tj) / np.nanmax(f_mb1))
    m = {"tj_peak_N": float(np.nanmax(f_tj)), "mb1_peak_N": float(np.nanmax(f_mb1)), "peak_ratio": ratio,
         "effort_ratio": _trapz(f_tj, _arr(tj, "t")) / _trapz(f_mb1, _arr(mb1, "t"))}
    holds = _in(1 / 1.5, ratio, 1.5)
    return m, holds, None if holds else ("The force peaks are set by the planner's acceleration a1 and the 20 N "
                                         "thruster limit, so a difference means one controller saturates longer; "
                                         "see Fig. 7(b).")


def _pm7_torques(df, extras):
    mb1, tj = _fig7(df)
    cols = ["u_arm1_joint1", "u_arm1_joint2"]
    p_mb1 = float(np.nanmax(np.abs(np.stack([_arr(mb1, c) for c in cols]))))
    p_tj = float(np.nanmax(np.abs(np.stack([_arr(tj, c) for c in cols]))))
    holds = p_mb1 < p_tj
    return ({"mb1_peak_Nm": p_mb1, "tj_peak_Nm": p_tj, "ratio_mb1_over_tj": p_mb1 / p_tj}, holds,
            None if holds else "TJ's torques are the response of its (heuristic) springs and dampers to the error; "
            "with our smaller TJ/MB1 error ratio they need not exceed MB1's model-based torques.")


def _pm7_vanish(df, extras):
    m, ok = {}, True
    for c, run in zip(("mb1", "tj"), _fig7(df)):
        e = _arr(run, "ee_pos_err_arm1_ee")
        m[f"{c}_peak_m"], m[f"{c}_final_m"] = float(np.nanmax(e)), float(e[-1])
        m[f"{c}_t_end_s"] = float(run["t"].iloc[-1])
        ok &= bool(e[-1] < 0.01 * np.nanmax(e))
    return m, ok, None if ok else ("The run ends before the errors have decayed (t_end_s); the paper's runs "
                                   "continue after the grasp at t_f = 15 s.")


def _pm_mb1_mb2(df, extras):
    mb1 = _pm(df, "MB1 vs MB2", **{"controller.name": "mb1"})
    mb2 = _pm(df, "MB1 vs MB2", **{"controller.name": "mb2"})
    n = min(len(mb1), len(mb2))
    e1, e2 = _arr(mb1, "ee_pos_err_arm1_ee")[:n], _arr(mb2, "ee_pos_err_arm1_ee")[:n]
    diff = float(np.nanmax(np.abs(e1 - e2)))
    rel = diff / float(np.nanmax(e1))
    holds = rel <= 0.1
    return ({"max_abs_difference_m": diff, "relative_to_mb1_peak": rel}, holds,
            None if holds else "Planar attitude has no Euler-angle singularity, so a difference comes from the two "
            "laws' different treatment of the attitude row.")


# ----------------------------------------------------------------------------- P&M Fig. 5, 6
def _pm5_grasp(df, extras):
    peaks = []
    for g in (0.0, 5.0):
        run = _pm(df, "Fig. 5", **{"controller.name": "mb1", "planner.grasp_misalignment_deg": g})
        t = _arr(run, "t")
        w = (t > 11.0) & (t < 15.0)
        if not w.any():
            raise NotInDataset(f"Fig. 5: run {run.attrs['run']} has no samples in 11 < t < 15 s")
        peaks.append(float(np.nanmax(np.abs(_arr(run, "u_n_z")[w]))))
    ratio = peaks[0] / peaks[1]
    expl = None
    if not _in(0.4, ratio, 0.6):
        expl = ("The paper gives neither its grasp points nor the standoff (ours: planner.grasp_half_width, "
                "planner.standoff), and the capture torque is the reaction to the arms' motion toward those points, "
                "so the size of the misalignment's effect depends on them.")
    return ({"symmetric_peak_Nm": peaks[0], "misaligned_5deg_peak_Nm": peaks[1], "ratio": ratio},
            _in(0.3, ratio, 0.7), expl)


def _pm6_runs(df):
    return [(tag, _pm(df, "Fig. 6", **{"controller.name": "mb1", "planner.decel_ratio": r}))
            for tag, r in (("a2_0.2a1", 0.2), ("a2_a1", 1.0))]


def _pm6_peak(run, values):
    t = _arr(run, "t")
    w = (t >= _PM6_LO) & (t <= _PM6_HI)
    if not w.any():
        raise NotInDataset(f"Fig. 6: run {run.attrs['run']} has no samples in {_PM6_LO:g} ≤ t ≤ {_PM6_HI:g} s")
    return float(np.nanmax(np.abs(values[w])))


def _pm6_thrusters(df, extras):
    p = {tag: _pm6_peak(run, thrust_magnitude(run)) for tag, run in _pm6_runs(df)}
    holds = p["a2_0.2a1"] < p["a2_a1"]
    return ({"a2_0.2a1_peak_N": p["a2_0.2a1"], "a2_a1_peak_N": p["a2_a1"], "ratio": p["a2_0.2a1"] / p["a2_a1"]},
            holds, None if holds else "The deceleration segment is where the two plans differ; when the feedback "
            "on a disturbance sets the peak there instead, the planned deceleration does not show.")


def _pm6_torque(df, extras):
    p = {tag: _pm6_peak(run, _arr(run, "u_n_z")) for tag, run in _pm6_runs(df)}
    holds = p["a2_0.2a1"] < p["a2_a1"]
    return ({"a2_0.2a1_peak_Nm": p["a2_0.2a1"], "a2_a1_peak_Nm": p["a2_a1"], "ratio": p["a2_0.2a1"] / p["a2_a1"]},
            holds, None if holds else "In our plan the rotation and the arms' motion overlap differently, so the "
            "coupling torque need not add up as in the paper.")


def _pm6_ee(df, extras):
    m = {}
    for tag, run in _pm6_runs(df):
        cap = run["phase"].to_numpy() == "capture"
        if not cap.any():
            raise NotInDataset(f"Fig. 6: run {run.attrs['run']} never reaches the capture phase")
        e1, e2 = _arr(run, "ee_pos_err_arm1_ee")[cap], _arr(run, "ee_pos_err_arm2_ee")[cap]
        m[f"{tag}_capture_peak_both_arms_m"] = float(max(np.nanmax(e1), np.nanmax(e2)))
        m[f"{tag}_capture_peak_arm1_m"] = float(np.nanmax(e1))
        m[f"{tag}_capture_start_s"] = capture_start(run)
    ratio = m["a2_0.2a1_capture_peak_both_arms_m"] / m["a2_a1_capture_peak_both_arms_m"]
    m["ratio_both_arms"] = ratio
    m["ratio_arm1_only"] = m["a2_0.2a1_capture_peak_arm1_m"] / m["a2_a1_capture_peak_arm1_m"]
    expl = None
    if not _in(0.4, ratio, 0.6):
        expl = ("The capture duration behind the claim (capture_start_s) follows from our reach test and standoff, "
                "which the paper does not give, and the error also depends on the model-error draw.")
    return m, _in(0.3, ratio, 0.7), expl


# ----------------------------------------------------------------------------- P&M Fig. 2, Table I, MC
def _pm2(df, extras):
    mb1 = select_run(df, {"scenario.name": "pm_3d_singularity", "controller.name": "mb1"}, "Fig. 2")
    mb2 = select_run(df, {"scenario.name": "pm_3d_singularity", "controller.name": "mb2"}, "Fig. 2")
    # MB1 may fail at the singularity (part of the claim); MB2 failing is judged below, not skipped
    t1, e1 = _arr(mb1, "t"), _arr(mb1, "sc_att_err")
    before, after = e1[t1 < 4.75], e1[t1 >= 4.75]
    mb1_failed = mb1.attrs["status"] != "ok"
    if not len(after) and not mb1_failed:
        raise NotInDataset("Fig. 2: the MB1 run ends before t = 4.75 s")
    growth = (float(np.nanmax(after) / max(np.nanmax(before), 1e-300)) if len(after) and len(before) else None)
    e2 = _arr(mb2, "sc_att_err")
    m = {"mb1_status": mb1.attrs["status"], "mb1_peak_before_4.75s_rad": float(np.nanmax(before)) if len(before)
         else None, "mb1_peak_after_4.75s_rad": float(np.nanmax(after)) if len(after) else None,
         "mb1_growth": growth, "mb1_t_end_s": float(t1[-1]), "mb2_status": mb2.attrs["status"],
         "mb2_peak_rad": float(np.nanmax(e2)), "mb2_t_end_s": float(_arr(mb2, "t")[-1])}
    holds = ((mb1_failed or (growth is not None and growth >= 10.0)) and mb2.attrs["status"] == "ok"
             and m["mb2_peak_rad"] <= 1.0 * DEG)
    return m, holds, None if holds else ("The paper gives neither robot nor maneuver for Fig. 2; ours slews "
                                         "uy_3dof through β = 90°, and its gains and speed set how much the error "
                                         "grows.")


def _pm_table1(df, extras):
    N, tj, mb1 = table1_costs(extras, "")
    m = {"N": N.tolist(), "ratio_mb1_over_tj": (mb1 / tj).tolist(),
         "table_I_ratio": ((2 * N ** 3 + 7 * N ** 2) / (3 * N ** 2)).tolist()}
    holds = bool(np.all(mb1 > tj))
    if len(N) >= 2 and np.ptp(np.log(N)) > 0:
        m["tj_exponent"] = float(np.polyfit(np.log(N), np.log(tj), 1)[0])
        m["mb1_exponent"] = float(np.polyfit(np.log(N), np.log(mb1), 1)[0])
        holds = holds and m["mb1_exponent"] > m["tj_exponent"]
    expl = None
    if not holds or not (_in(1.6, m.get("tj_exponent", 2.0), 2.4) and _in(2.6, m.get("mb1_exponent", 3.0), 3.4)):
        expl = ("Wall time per step includes a fixed per-call overhead (Python, function calls) and vectorised "
                "linear algebra, so the fitted exponents differ from Table I's operation-count exponents 2 and 3.")
    return m, holds, expl


def _pm_mc(df, extras):
    table = monte_carlo_table(df)
    m, holds = {}, None
    for ctrl in ("mb1", "mb2", "tj"):
        grp = table[table["controller"] == ctrl].sort_values("level")
        if len(grp) >= 2:
            lo, hi = grp.iloc[0], grp.iloc[-1]
            m[f"{ctrl}_median_peak_ee_err_m_at_level_{lo['level']:g}"] = float(lo["peak_ee_err_median"])
            m[f"{ctrl}_median_peak_ee_err_m_at_level_{hi['level']:g}"] = float(hi["peak_ee_err_median"])
            if ctrl == "mb1":
                holds = bool(hi["peak_ee_err_median"] > lo["peak_ee_err_median"])
    if holds is None:
        raise NotInDataset("Monte-Carlo study: no MB1 runs at two or more uncertainty levels")
    return m, holds, None if holds else ("At these levels the PD feedback dominates MB1's error, so the model "
                                         "error does not show in the peak.")


# ----------------------------------------------------------------------------- U&Y
def _uy(df, scenario, what):
    return _ok(select_run(df, {"scenario.name": scenario}, what))


def _uy_a1_attitude(df, extras):
    rot = _arr(_uy(df, "uy_deploy", "A1"), "base_rotation")
    peak = float(np.nanmax(rot))
    holds = peak >= 1.0 * DEG
    return ({"peak_base_rotation_rad": peak, "peak_base_rotation_deg": peak / DEG,
             "final_base_rotation_deg": float(rot[-1] / DEG)}, holds,
            None if holds else "Part of our arm geometry (mount direction, link inertias) is our choice, so the "
            "reaction can be smaller than in the paper.")


def _momentum_scale(run, robot):
    """Largest momentum (linear, angular) the satellite body itself carries during the run,
    m0 |r0_dot| and |I0 omega0|: what the arm's motion exchanges with the base, the scale
    against which the drift of the total momentum is relative."""
    sc = robot.description.spacecraft
    t = _arr(run, "t")
    r0 = np.stack([_arr(run, f"base_{w}") for w in "xyz"], axis=1)
    v0 = np.gradient(r0, t, axis=0) if len(t) > 1 else np.zeros_like(r0)
    w0 = np.stack([_arr(run, f"v_omega0_{w}") for w in "xyz"], axis=1)   # spacecraft frame
    I0 = np.asarray(sc.inertia, float).reshape(3, 3)
    return (float(sc.mass * np.max(np.linalg.norm(v0, axis=1))),
            float(np.max(np.linalg.norm(w0 @ I0.T, axis=1))))


def _uy_a1_momentum(df, extras):
    run = _uy(df, "uy_deploy", "A1")
    robot = robot_for(run)
    p = np.stack([_arr(run, f"p_{w}") for w in "xyz"], axis=1)
    L = np.stack([_arr(run, f"L_{w}") for w in "xyz"], axis=1)
    p_ref, L_ref = _momentum_scale(run, robot)
    dp = float(np.max(np.linalg.norm(p - p[0], axis=1)))
    dL = float(np.max(np.linalg.norm(L - L[0], axis=1)))
    rel_p = dp / max(p_ref, float(np.linalg.norm(p[0])), 1e-300)
    rel_L = dL / max(L_ref, float(np.linalg.norm(L[0])), 1e-300)
    holds = rel_p <= 1e-9 and rel_L <= 1e-9
    return ({"linear_drift_Ns": dp, "angular_drift_Nms": dL, "linear_scale_Ns": p_ref, "angular_scale_Nms": L_ref,
             "linear_relative": rel_p, "angular_relative": rel_L}, holds,
            None if holds else "The integrator's tolerance bounds the drift of the rate-level model; a looser "
            "tolerance shows here.")


def _uy_a2(df, extras):
    run = _uy(df, "uy_cyclic", "A2")
    robot = robot_for(run)
    th = np.stack([_arr(run, f"q_{n}") for n in robot.joint_names], axis=1)
    closure = float(np.max(np.abs(th[-1] - th[0])))
    rot = _arr(run, "base_rotation")
    holds = closure <= 1e-9 and rot[-1] >= 0.1 * DEG
    return ({"joint_closure_rad": closure, "net_attitude_change_rad": float(rot[-1]),
             "net_attitude_change_deg": float(rot[-1] / DEG), "t_end_s": float(run["t"].iloc[-1])}, holds,
            None if holds else "If the run ends before the joint sequence closes (t_end_s), the joints are not "
            "back yet.")


def _uy_b(df, extras):
    run = _uy(df, "uy_capture", "B")
    err, rot = _arr(run, "ee_pos_err_hand"), _arr(run, "base_rotation")
    d = np.stack([_arr(run, f"base_{w}") for w in "xyz"], axis=1)
    trans = float(np.max(np.linalg.norm(d - d[0], axis=1)))
    m = {"max_line_error_m": float(np.nanmax(err)), "peak_base_rotation_rad": float(np.nanmax(rot)),
         "peak_base_translation_m": trans}
    holds = m["max_line_error_m"] <= 1e-6 and (m["peak_base_rotation_rad"] > 1e-3 or trans > 1e-3)
    return m, holds, None if holds else ("Near a singularity of J* the damped least-squares inverse trades "
                                         "tracking for bounded joint rates.")


def _uy_c1(df, extras):
    run = _uy(df, "uy_capture_3axis", "C1")
    m = {"max_attitude_change_rad": float(np.nanmax(_arr(run, "base_rotation"))),
         "max_line_error_m": float(np.nanmax(_arr(run, "ee_pos_err_hand")))}
    holds = m["max_attitude_change_rad"] <= 1e-9
    return m, holds, None if holds else ("The counter momentum acts through the rate-level model's integration, "
                                         "whose tolerance bounds how well the attitude is held.")


def _uy_c2_roll(df, extras):
    run = _uy(df, "uy_capture_2axis", "C2")
    a, b, g = (float(np.nanmax(np.abs(_arr(run, f"base_{w}")))) for w in ("alpha", "beta", "gamma"))
    holds = max(a, b) <= 1e-9 and g > 1e-3
    return ({"max_abs_alpha_rad": a, "max_abs_beta_rad": b, "max_abs_roll_gamma_rad": g,
             "max_abs_lc_roll_Nms": float(np.nanmax(np.abs(_arr(run, "lc_z"))))}, holds,
            None if holds else "A line that moves the arm mostly out of the x-y plane leaves little roll reaction.")


def _lc_measures(run):
    t = _arr(run, "t")
    mag = np.sqrt(sum(_arr(run, f"lc_{w}") ** 2 for w in "xyz"))
    return _trapz(mag, t), float(np.nanmax(mag))


def _uy_c2_momentum(df, extras):
    i1, p1 = _lc_measures(_uy(df, "uy_capture_3axis", "C1"))
    i2, p2 = _lc_measures(_uy(df, "uy_capture_2axis", "C2"))
    holds = i2 < i1 and p2 < p1
    return ({"c1_integral_Nms_s": i1, "c2_integral_Nms_s": i2, "c1_peak_Nms": p1, "c2_peak_Nms": p2,
             "integral_ratio_c2_over_c1": i2 / i1 if i1 else None, "peak_ratio_c2_over_c1": p2 / p1 if p1 else None},
            holds, None if holds else "Freeing the roll axis removes the roll component of L_c but changes the "
            "joint motion, which can raise the other two components.")


def _uy_jstar(df, extras):
    data = (extras or {}).get("jstar_convergence")
    if not data:
        raise NotInDataset("jstar_convergence.json is not in this dataset")
    s, g = np.asarray(data["scales"], float), np.asarray(data["gaps"], float)
    order = np.argsort(s)
    s, g = s[order], g[order]
    holds = bool(np.all(np.diff(g) < 0))
    return ({"robot": data.get("robot"), "scales": s.tolist(), "gaps": g.tolist()}, holds,
            None if holds else "Round-off stops the decrease once the gap reaches machine precision.")


CLAIMS: tuple[Claim, ...] = (
    Claim("pm_fig7_ee_error_ratio", "P&M", "With 10 % model error, TJ's peak end-effector error is about 40 times "
          "MB1's (Fig. 7a).", "≈ 40×",
          "Rule: holds if the peak of ee_pos_err_arm1_ee over the whole run, TJ / MB1, is within a factor of 4 of 40 "
          "(10 ≤ ratio ≤ 160). Runs: pm_capture, uncertainty.level 0.1, seed 0, nominal planner.", _pm7_ee_ratio),
    Claim("pm_fig7_thrusters_same", "P&M", "The spacecraft thruster forces are about the same for MB1 and TJ "
          "(Fig. 7b).", "about the same",
          "Rule: holds if TJ's peak thrust magnitude hypot(f_x, f_y) is within ±50 % of MB1's (2/3 ≤ ratio ≤ 1.5); "
          "effort_ratio (∫|f| dt) is for information.", _pm7_thrusters),
    Claim("pm_fig7_joint_torques_lower", "P&M", "The required joint torques are lower with MB1 than with TJ "
          "(Fig. 7c).", "lower with MB1",
          "Rule: holds if MB1's peak |torque| over the two joints of manipulator 1 is below TJ's.", _pm7_torques),
    Claim("pm_fig7_errors_vanish", "P&M", "The tracking errors decrease with time and eventually vanish, for MB1 and "
          "TJ (Fig. 7a).", "vanish",
          "Rule: holds if, for each controller, the arm-1 EE error at the last sample is below 1 % of its peak.",
          _pm7_vanish),
    Claim("pm_mb1_mb2_identical", "P&M", "On the planar robot the two model-based laws MB1 and MB2 yield almost "
          "identical results (§IV.2).", "almost identical",
          "Rule: holds if the largest difference of the arm-1 EE error histories is ≤ 10 % of MB1's peak "
          "(runs at 10 % model error, seed 0).", _pm_mb1_mb2),
    Claim("pm_fig5_symmetric_grasp", "P&M", "During capture (11 < t < 15 s) the spacecraft torque peak with a "
          "symmetric grasp is almost half of that with a 5° misalignment (Fig. 5).", "≈ 0.5 (almost half)",
          "Rule: holds if peak |n_z| in 11 < t < 15 s, symmetric / 5° misaligned, is 0.5 ± 0.2 "
          "(0.3 ≤ ratio ≤ 0.7). MB1, 10 % model error, seed 0, a2 = 0.2 a1.", _pm5_grasp),
    Claim("pm_fig6_lower_thrust", "P&M", "a2 = 0.2 a1 results in lower thruster forces before the grasp than "
          "a2 = a1 (Fig. 6a).", "lower",
          f"Rule: holds if the peak |f| = hypot(f_x, f_y) for {_PM6_LO:g} ≤ t ≤ {_PM6_HI:g} s (after the acceleration "
          "segment, the same for both since a1 is, up to the grasp at t_f) is lower with a2 = 0.2 a1. MB1, 10 % "
          "model error, seed 0.", _pm6_thrusters),
    Claim("pm_fig6_lower_torque", "P&M", "a2 = 0.2 a1 also requires a lower torque on the spacecraft (Fig. 6b).",
          "lower", f"Rule: holds if the peak |n_z| for {_PM6_LO:g} ≤ t ≤ {_PM6_HI:g} s is lower with a2 = 0.2 a1.",
          _pm6_torque),
    Claim("pm_fig6_less_ee_error", "P&M", "a2 = 0.2 a1 reduces the tracking errors almost 50 % with respect to "
          "a2 = a1, the manipulators having longer to catch the object (Fig. 6c).", "≈ 0.5 (−50 %)",
          "Rule: holds if the capture-phase peak EE error over both manipulators (max of ee_pos_err_arm1_ee and "
          "ee_pos_err_arm2_ee), a2 = 0.2 a1 over a2 = a1, is 0.5 ± 0.2; ratio_arm1_only is for information.",
          _pm6_ee),
    Claim("pm_fig2_singularity", "P&M", "As the attitude passes through the Euler-angle singularity MB1's attitude "
          "error grows (or MB1 fails computationally), while MB2 (Euler parameters) tracks (Fig. 2).",
          "MB1 grows or fails; MB2 tracks",
          "Rule: holds if MB1 failed or its peak attitude error after t = 4.75 s is ≥ 10× its peak before, and MB2 "
          "ended ok with its attitude error ≤ 1° throughout.", _pm2),
    Claim("pm_table1_cost_growth", "P&M", "TJ needs far fewer operations per step than MB1, and the gap grows with "
          "the number of DOF N (Table I: TJ 3N², MB1 2N³ + 7N² multiplications).", "exponents 2 (TJ), 3 (MB1)",
          "Rule: holds if MB1's measured cost per step exceeds TJ's at every N and its fitted exponent "
          "d log t / d log N is larger than TJ's (table1.json).", _pm_table1),
    Claim("pm_mc_model_error", "P&M", "The performance of the model-based algorithm deteriorates in the presence of "
          "larger model uncertainties (§IV.2); measured by the Monte-Carlo study.", "deteriorates",
          "Rule: holds if MB1's median peak EE error (arm 1, over seeds) at the largest level run exceeds its median "
          "at the smallest level.", _pm_mc),
    Claim("uy_a1_attitude_change", "U&Y", "In the deployment (A1) the reaction on the satellite attitude is too "
          "serious to be neglected (Fig. 3c).", "large (no number given)",
          "Rule: holds if the satellite's rotation from its initial attitude reaches 1° or more (a satellite's "
          "pointing budget is usually well below 1°).", _uy_a1_attitude),
    Claim("uy_a1_momentum_conserved", "U&Y", "Linear and angular momentum stay at their initial values through the "
          "free-floating deployment (Eq. 2-3, 19).", "conserved (≤ 1e-9 relative)",
          "Rule: holds if max |P(t) − P(0)| and max |L(t) − L(0)| are ≤ 1e-9 of the largest momentum the satellite "
          "body itself takes up by reaction, m0 |ṙ0| and |I0 ω0| (the initial momentum is zero).",
          _uy_a1_momentum),
    Claim("uy_a2_cyclic_attitude_change", "U&Y", "A cyclic joint motion (A2) returns the joints exactly to their "
          "start while the satellite attitude changes (Fig. 4): the non-holonomic effect.",
          "joints back, attitude changed",
          "Rule: holds if the joints end within 1e-9 rad of their start and the satellite's net rotation is ≥ 0.1°.",
          _uy_a2),
    Claim("uy_b_line_tracking", "U&Y", "With RMRC and J* (Eq. 22) the end effector follows the straight capture line "
          "while the base moves (B, Fig. 5).", "follows the line",
          "Rule: holds if the EE distance from the desired point stays ≤ 1e-6 m and the base rotates by more than "
          "1e-3 rad or translates by more than 1 mm.", _uy_b),
    Claim("uy_c1_attitude_held", "U&Y", "Under 3-axis control by counter momentum (Eq. 28-31) the satellite "
          "attitude is held during the capture (C1, Fig. 6).", "held (≤ 1e-9 rad)",
          "Rule: holds if the satellite's rotation from its initial attitude stays ≤ 1e-9 rad.", _uy_c1),
    Claim("uy_c2_roll_free", "U&Y", "Under 2-axis control (α = β = 0, L_c(roll) = 0) the roll axis is free and the "
          "satellite rolls (C2, Fig. 7b).", "α, β held; roll free",
          "Rule: holds if |α| and |β| stay ≤ 1e-9 rad while the roll γ changes by more than 1e-3 rad (roll is our "
          "satellite's z axis, about which joints 2 and 3 turn).", _uy_c2_roll),
    Claim("uy_c2_less_counter_momentum", "U&Y", "2-axis control requires less counter momentum in total than 3-axis "
          "control (Fig. 6a vs 7a).", "lower",
          "Rule: holds if C2 is below C1 by both measures: ∫|L_c| dt over the run (N m s · s) and the peak |L_c| "
          "(N m s).", _uy_c2_momentum),
    Claim("uy_jstar_fixed_base_limit", "U&Y", "The generalized Jacobian J* tends to the conventional fixed-base "
          "Jacobian as the satellite's mass and inertia grow (§III).", "‖J* − J_fixed‖ → 0",
          "Rule: holds if ‖J* − J_fixed‖ decreases strictly with every step of the base mass/inertia scale "
          "(jstar_convergence.json).", _uy_jstar),
)


def claims(df, extras=None) -> list[dict]:
    """Every claim of both papers measured on ``df`` and on ``extras`` (the parsed
    ``table1`` and ``jstar_convergence`` JSON files, or None). A claim whose runs are missing
    is listed with ``holds`` None and a note naming what is missing."""
    out = []
    for c in CLAIMS:
        entry = {"id": c.id, "paper": c.paper, "claim": c.claim, "paper_value": c.paper_value}
        try:
            measured, holds, explanation = c.measure(df, extras or {})
        except NotInDataset as exc:
            entry.update(measured=None, holds=None, note=f"{c.rule} Not in this dataset: {exc}.", explanation=None)
        else:
            entry.update(measured=measured, holds=bool(holds), note=c.rule, explanation=explanation)
        out.append(entry)
    return out
