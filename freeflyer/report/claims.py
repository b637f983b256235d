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
from functools import lru_cache
from typing import Callable

import numpy as np

from .data import (PM_PAPER_RUN, PM_T_F, NotInDataset, capture_start, describe, monte_carlo_table, robot_for,
                   runs_matching, select_run, thrust_magnitude)

__all__ = ["claims", "CLAIMS", "Claim", "fig7_seed_ratios", "first_appendage"]

DEG = np.pi / 180.0
_PM6_LO, _PM6_HI = PM_T_F / 3.0, PM_T_F   # s: after the acceleration segment, up to the grasp at t_f


@dataclass(frozen=True)
class Claim:
    id: str
    paper: str
    claim: str
    paper_value: str   # the paper's words (quoted where it has them)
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


# ----------------------------------------------------------------------------- P&M Fig. 5-7
FIG7_MIN_SEEDS = 20  # Fig. 7a's ratio: a distribution over at least this many model-error seeds
CLAIM_MIN_SEEDS = 10  # every other claim of Fig. 5-7 and the spatial capture: at least this many seeds
# "about forty", "almost half", "almost 50 %": within 25 % of the paper's number -- for "about forty"
# that is 30 ... 50, half-way to the round numbers either side; the same tolerance for every "about".
ABOUT = 0.25
# Which appendage is the paper's first manipulator: Eq. (38) orders q as theta^(1), theta^(2), theta^(3)
# and §IV.2 gives q(0) = (0, 0, -30, 45, 90, 135, -90, 30) deg, so manipulator 1 starts at (45, 90) deg
# (Table II lists it first; Fig. 4a plots it first). Its end effector is the "first end-effector" of
# Fig. 6c and 7a and its joints the "first manipulator" of Fig. 7c.
PM_FIRST_HOME_DEG = (45.0, 90.0)


def _about(x, value):
    return _in(value * (1.0 - ABOUT), x, value * (1.0 + ABOUT))


def _pm10_keys(df):
    """pm_capture at 10 % model error with the nominal planner, any seed (every body perturbed)."""
    keys = {k: v for k, v in PM_PAPER_RUN.items() if k != "uncertainty.seed"}
    if "uncertainty.bodies" in df.columns or "uncertainty_bodies" in df.columns:
        keys["uncertainty.bodies"] = "all"
    return keys


def _by_seed(df, keys, what, min_seeds=CLAIM_MIN_SEEDS) -> dict:
    """``{seed: run}`` of the runs matching ``keys`` (any ``uncertainty.seed``) that ended ok;
    NotInDataset when fewer than ``min_seeds`` did."""
    out = {}
    names = runs_matching(df, keys)
    # one pass over the matching rows (select_run per seed re-masks the whole dataset): per seed the run
    # select_run would pick -- with samples, status ok preferred, then the first by name
    sub = df[df["run"].isin(names) & df["t"].notna()]
    for name, run in sub.groupby("run", sort=True):
        seed = int(run["uncertainty_seed"].iloc[0])
        if seed in out or str(run["status"].iloc[0]) != "ok":
            continue
        run = run.sort_values("t", kind="stable").reset_index(drop=True)
        run.attrs.update(run=name, status="ok", message=str(run["message"].iloc[0] or ""))
        out[seed] = run
    if len(out) < min_seeds:
        raise NotInDataset(f"{what}: {len(out)} seeds ended ok ({describe(keys)}), need {min_seeds}")
    return dict(sorted(out.items()))


def _paired(df, keys_a, keys_b, what, min_seeds=CLAIM_MIN_SEEDS) -> dict:
    """``{seed: (run_a, run_b)}`` for the seeds where both ended ok (at least ``min_seeds``)."""
    a = _by_seed(df, keys_a, what, 0)
    b = _by_seed(df, keys_b, what, 0)
    both = {k: (a[k], b[k]) for k in sorted(set(a) & set(b))}
    if len(both) < min_seeds:
        other = {k: v for k, v in keys_b.items() if keys_a.get(k) != v}
        raise NotInDataset(f"{what}: {len(both)} seeds with both runs ok, need {min_seeds} ({len(a)} ok with "
                           f"{describe(keys_a)}; {len(b)} with {describe(other)} instead)")
    return both


def _quartiles(x):
    q1, med, q3 = np.nanpercentile(np.asarray(x, float), [25, 50, 75])
    return float(q1), float(med), float(q3)


def _dist(m, name, values):
    """Median and quartiles of ``values`` into ``m`` as ``<name>_median``, ``_q1``, ``_q3``; returns the median."""
    m[f"{name}_q1"], m[f"{name}_median"], m[f"{name}_q3"] = _quartiles(values)
    return m[f"{name}_median"]


@lru_cache(maxsize=None)
def _builtin_description(name: str):
    from freeflyer.model.robot import builtin_robot_names, describe_robot

    if name not in builtin_robot_names():
        raise NotInDataset(f"robot {name!r} is not one of the papers' robots ({', '.join(builtin_robot_names())})")
    return describe_robot(name)


def first_appendage(run):
    """The paper's first manipulator on the run's (built-in) robot: the appendage whose home joint
    angles are §IV.2's theta^(1) = (45°, 90°) (:data:`PM_FIRST_HOME_DEG`); NotInDataset when none is."""
    d = _builtin_description(str(run["robot_name"].iloc[0]))
    for app in d.appendages:
        home = tuple(np.degrees([link.home for link in app.links]))
        if len(home) == len(PM_FIRST_HOME_DEG) and np.allclose(home, PM_FIRST_HOME_DEG, atol=1e-6):
            return app
    raise NotInDataset(f"robot {d.name}: no appendage starts at P&M's theta^(1) = {PM_FIRST_HOME_DEG} deg")


def _first_ee(run):
    return first_appendage(run).end_effector


def _peaks_by_phase(run, col=None):
    """Peak of ``col`` (default: the first end effector's ``ee_pos_err``) over the whole run, the chase
    and the capture phase (NaN when a phase is absent)."""
    e, ph = _arr(run, col or f"ee_pos_err_{_first_ee(run)}"), run["phase"].to_numpy()
    out = {"whole": float(np.nanmax(e))}
    for phase in ("chase", "capture"):
        sel = ph == phase
        out[phase] = float(np.nanmax(e[sel])) if sel.any() else np.nan
    return out


def fig7_seed_ratios(df) -> dict:
    """Per seed, TJ's peak first-EE error over MB1's (whole run, chase, capture), pm_capture at 10 %
    model error with the nominal planner, every body perturbed: ``{seed: {phase: ratio}}`` plus the
    MB1 and TJ peaks (``mb1_<phase>_m``, ``tj_<phase>_m``). Only seeds with both runs ok count."""
    keys = _pm10_keys(df)
    try:
        pairs = _paired(df, {**keys, "controller.name": "mb1"}, {**keys, "controller.name": "tj"}, "Fig. 7a", 0)
    except NotInDataset:
        return {}
    out = {}
    for seed, (mb1, tj) in pairs.items():
        p1, pt = _peaks_by_phase(mb1), _peaks_by_phase(tj)
        out[seed] = {**{ph: pt[ph] / p1[ph] for ph in p1}, **{f"mb1_{ph}_m": p1[ph] for ph in p1},
                     **{f"tj_{ph}_m": pt[ph] for ph in pt}}
    return dict(sorted(out.items()))


def _fig7_pairs(df):
    keys = _pm10_keys(df)
    return _paired(df, {**keys, "controller.name": "mb1"}, {**keys, "controller.name": "tj"}, "Fig. 7")


def _pm7_ee_ratio(df, extras):
    by_seed = fig7_seed_ratios(df)
    if len(by_seed) < FIG7_MIN_SEEDS:
        raise NotInDataset(f"Fig. 7a: {len(by_seed)} seeds with both MB1 and TJ ok at 10 %, need {FIG7_MIN_SEEDS}")
    m = {"seeds": len(by_seed)}
    for ph in ("whole", "chase", "capture"):
        _dist(m, f"{ph}_ratio", [r[ph] for r in by_seed.values()])
    for c in ("mb1", "tj"):
        for ph in ("whole", "chase", "capture"):
            m[f"{c}_{ph}_peak_median_m"] = _quartiles([r[f"{c}_{ph}_m"] for r in by_seed.values()])[1]
    m["tj_peak_in_chase_seeds"] = int(sum(r["tj_chase_m"] >= r["tj_whole_m"] for r in by_seed.values()))
    m["mb1_peak_in_chase_seeds"] = int(sum(r["mb1_chase_m"] >= r["mb1_whole_m"] for r in by_seed.values()))
    holds = _about(m["whole_ratio_median"], 40.0)
    where = (f"TJ's peak falls in the chase in {m['tj_peak_in_chase_seeds']} of {len(by_seed)} seeds, MB1's in "
             f"{m['mb1_peak_in_chase_seeds']}; in the capture phase alone the median ratio is "
             f"{m['capture_ratio_median']:.3g}× (quartiles {m['capture_ratio_q1']:.3g}–{m['capture_ratio_q3']:.3g}), "
             f"in the chase {m['chase_ratio_median']:.3g}×")
    if holds:
        return m, holds, f"The median is {m['whole_ratio_median']:.3g}×; {where}."
    expl = (f"The median over {len(by_seed)} seeds is {m['whole_ratio_median']:.3g}× (quartiles "
            f"{m['whole_ratio_q1']:.3g}–{m['whole_ratio_q3']:.3g}); {where}. The chase error is measured against "
            "the home posture on the spacecraft's desired pose (what Fig. 7a's chase implies), so it is the "
            "spacecraft's tracking error: TJ, with no model and no feedforward, lets the spacecraft lag its plan "
            "by up to m a / kp (69 kg · 0.28 m/s² / 100 N/m ≈ 0.2 m) while the thrusters accelerate it (TJ's "
            f"chase peak: median {m['tj_chase_peak_median_m']:.3g} m), MB1 follows it to its model error "
            f"(median {m['mb1_chase_peak_median_m']:.2g} m).")
    return m, holds, expl


def _home_deviation(run, phase="chase"):
    """rad: the largest |theta - theta(0)| of any joint of a capturing arm in ``phase`` (the arms start at home)."""
    arms = [a for a in _builtin_description(str(run["robot_name"].iloc[0])).appendages if len(a.links) >= 2]
    cols = [f"q_{link.joint}" for a in arms for link in a.links]
    q = np.stack([_arr(run, c) for c in cols], axis=1)
    sel = run["phase"].to_numpy() == phase
    return float(np.max(np.abs(q[sel] - q[0]))) if sel.any() else np.nan


def _pm7_mb1_chase(df, extras):
    by_seed = fig7_seed_ratios(df)
    if len(by_seed) < FIG7_MIN_SEEDS:
        raise NotInDataset(f"Fig. 7a: {len(by_seed)} seeds with both MB1 and TJ ok at 10 %, need {FIG7_MIN_SEEDS}")
    m = {"seeds": len(by_seed)}
    med = _dist(m, "mb1_chase_over_capture", [r["mb1_chase_m"] / r["mb1_capture_m"] for r in by_seed.values()])
    m["mb1_chase_peak_median_m"] = _quartiles([r["mb1_chase_m"] for r in by_seed.values()])[1]
    m["mb1_capture_peak_median_m"] = _quartiles([r["mb1_capture_m"] for r in by_seed.values()])[1]
    mb1_runs = _by_seed(df, {**_pm10_keys(df), "controller.name": "mb1"}, "Fig. 7a", FIG7_MIN_SEEDS)
    m["arm_joints_max_deviation_from_home_in_chase_rad"] = max(_home_deviation(r) for r in mb1_runs.values())
    holds = med <= 0.1
    return m, holds, None if holds else (
        f"The arms stay at home (every arm joint within {m['arm_joints_max_deviation_from_home_in_chase_rad']:.1g} "
        "rad of it through the chase), so MB1's chase error is its spacecraft's tracking error with the model's "
        "masses off by up to 10 % (the feedback linearization of Eq. 24 is inexact while the thrusters accelerate "
        "the spacecraft); the chase is measured against the spacecraft's desired pose, and that error is "
        f"{med:.2g} of the capture-phase error (median), not almost zero.")


def _pm7_thrusters(df, extras):
    peak, effort = [], []
    pairs = _fig7_pairs(df)
    for mb1, tj in pairs.values():
        f_mb1, f_tj = thrust_magnitude(mb1), thrust_magnitude(tj)
        peak.append(float(np.nanmax(f_tj) / np.nanmax(f_mb1)))
        effort.append(_trapz(f_tj, _arr(tj, "t")) / _trapz(f_mb1, _arr(mb1, "t")))
    m = {"seeds": len(pairs)}
    p, e = _dist(m, "peak_ratio", peak), _dist(m, "effort_ratio", effort)
    holds = _in(0.8, p, 1.25) and _in(0.8, e, 1.25)
    return m, holds, None if holds else ("The force peaks are set by the planner's acceleration a1 and the 20 N "
                                         "thruster limit, so a difference means one controller saturates longer; "
                                         "see Fig. 7(b).")


def _joint_peak(run):
    app = first_appendage(run)
    return float(np.nanmax(np.abs(np.stack([_arr(run, f"u_{link.joint}") for link in app.links]))))


def _pm7_torques(df, extras):
    pairs = _fig7_pairs(df)
    ratios = [_joint_peak(mb1) / _joint_peak(tj) for mb1, tj in pairs.values()]
    m = {"seeds": len(pairs), "seeds_mb1_lower": int(sum(r < 1.0 for r in ratios))}
    med = _dist(m, "ratio_mb1_over_tj", ratios)
    holds = med < 1.0
    return m, holds, None if holds else (
        f"MB1's peak torque on the first manipulator is below TJ's in {m['seeds_mb1_lower']} of {len(pairs)} seeds: "
        "TJ's torques are the response of its (heuristic) springs and dampers to the error and need not exceed "
        "MB1's model-based torques.")


def _pm7_vanish(df, extras):
    pairs = _fig7_pairs(df)
    m, ok = {"seeds": len(pairs)}, True
    for k, c in enumerate(("mb1", "tj")):
        rel = []
        for runs in pairs.values():
            e = _arr(runs[k], f"ee_pos_err_{_first_ee(runs[k])}")
            rel.append(float(e[-1] / np.nanmax(e)))
        m[f"{c}_final_over_peak_max"] = float(np.max(rel))
        m[f"{c}_t_end_s"] = float(pairs[next(iter(pairs))][k]["t"].iloc[-1])
        ok &= bool(m[f"{c}_final_over_peak_max"] < 0.01)
    return m, ok, None if ok else ("The run ends before the errors have decayed (t_end_s); the paper's runs "
                                   "continue after the grasp at t_f = 15 s.")


def _pm_mb1_mb2(df, extras):
    keys = _pm10_keys(df)
    pairs = _paired(df, {**keys, "controller.name": "mb1"}, {**keys, "controller.name": "mb2"}, "MB1 vs MB2")
    rel, diffs, att = [], [], []
    for mb1, mb2 in pairs.values():
        n = min(len(mb1), len(mb2))
        col = f"ee_pos_err_{_first_ee(mb1)}"
        e1, e2 = _arr(mb1, col)[:n], _arr(mb2, col)[:n]
        diffs.append(float(np.nanmax(np.abs(e1 - e2))))
        rel.append(diffs[-1] / float(np.nanmax(e1)))
        att.append(float(np.nanmax(_arr(mb1, "sc_att_err"))))
    m = {"seeds": len(pairs), "max_abs_difference_m": max(diffs), "min_abs_difference_m": min(diffs),
         "relative_to_mb1_peak_max": max(rel), "mb1_peak_attitude_error_rad_max": max(att)}
    holds = min(diffs) > 0.0 and max(rel) <= 0.01
    if min(diffs) == 0.0:
        expl = "In some seed the two runs are identical: MB2 did not run its own law (Eq. 29-37)."
    elif holds:
        expl = (f"Identical to {max(rel):.1g} of MB1's peak in every seed: Eq. (37) about z differs from Eq. (26) "
                "only by 2 tan(e/2) − e ≈ e³/12 and ω_e²/4, negligible at these attitude errors "
                f"(≤ {m['mb1_peak_attitude_error_rad_max']:.2g} rad).")
    else:
        expl = (f"The first end effector's error histories differ by up to {max(rel):.2g} of MB1's peak, more than "
                "the 1 % of “almost identical”: at attitude errors this large Eq. (37)'s 2 tan(e/2) and ω_e²/4 "
                f"depart from Eq. (26) (peak attitude error {m['mb1_peak_attitude_error_rad_max']:.2g} rad).")
    return m, holds, expl


def _pm5_grasp(df, extras):
    keys = {**_pm10_keys(df), "controller.name": "mb1"}
    pairs = _paired(df, keys, {**keys, "planner.grasp_misalignment_deg": 5.0}, "Fig. 5")
    ratios, sym, mis = [], [], []
    for runs in pairs.values():
        peaks = []
        for run in runs:
            t = _arr(run, "t")
            w = (t > 11.0) & (t < 15.0)
            if not w.any():
                raise NotInDataset(f"Fig. 5: run {run.attrs['run']} has no samples in 11 < t < 15 s")
            peaks.append(float(np.nanmax(np.abs(_arr(run, "u_n_z")[w]))))
        sym.append(peaks[0]); mis.append(peaks[1]); ratios.append(peaks[0] / peaks[1])
    m = {"seeds": len(pairs), "symmetric_peak_median_Nm": _quartiles(sym)[1],
         "misaligned_5deg_peak_median_Nm": _quartiles(mis)[1]}
    med = _dist(m, "ratio", ratios)
    holds = _about(med, 0.5)
    return m, holds, None if holds else (
        f"The median ratio is {med:.2g}: the paper gives neither its grasp points nor the standoff (ours: "
        "planner.grasp_half_width, planner.standoff), and the capture torque is the reaction to the arms' motion "
        "toward those points, so the size of the misalignment's effect depends on them.")


def _pm6_pairs(df):
    keys = {**_pm10_keys(df), "controller.name": "mb1"}
    return _paired(df, keys, {**keys, "planner.decel_ratio": 1.0}, "Fig. 6")


def _pm6_peak(run, values):
    t = _arr(run, "t")
    w = (t >= _PM6_LO) & (t <= _PM6_HI)
    if not w.any():
        raise NotInDataset(f"Fig. 6: run {run.attrs['run']} has no samples in {_PM6_LO:g} ≤ t ≤ {_PM6_HI:g} s")
    return float(np.nanmax(np.abs(values[w])))


def _pm6_lower(df, values, unit):
    pairs = _pm6_pairs(df)
    lo = [_pm6_peak(runs[0], values(runs[0])) for runs in pairs.values()]
    hi = [_pm6_peak(runs[1], values(runs[1])) for runs in pairs.values()]
    m = {"seeds": len(pairs), f"a2_0.2a1_peak_median_{unit}": _quartiles(lo)[1],
         f"a2_a1_peak_median_{unit}": _quartiles(hi)[1], "seeds_lower": int(sum(a < b for a, b in zip(lo, hi)))}
    med = _dist(m, "ratio", [a / b for a, b in zip(lo, hi)])
    return m, med < 1.0


def _pm6_thrusters(df, extras):
    m, holds = _pm6_lower(df, thrust_magnitude, "N")
    return m, holds, None if holds else ("The deceleration segment is where the two plans differ; when the "
                                         "feedback on a disturbance sets the peak there instead, the planned "
                                         "deceleration does not show.")


def _pm6_torque(df, extras):
    m, holds = _pm6_lower(df, lambda run: _arr(run, "u_n_z"), "Nm")
    return m, holds, None if holds else ("In our plan the rotation and the arms' motion overlap differently, so "
                                         "the coupling torque need not add up as in the paper.")


def _pm6_ee(df, extras):
    pairs = _pm6_pairs(df)
    m = {"seeds": len(pairs)}
    first = _first_ee(next(iter(pairs.values()))[0])
    ees = [first] + [ee for ee in ("arm1_ee", "arm2_ee") if ee != first]
    for ee in ees:
        ratios = []
        for lo, hi in pairs.values():
            peaks = []
            for run in (lo, hi):
                cap = run["phase"].to_numpy() == "capture"
                if not cap.any():
                    raise NotInDataset(f"Fig. 6: run {run.attrs['run']} never reaches the capture phase")
                peaks.append(float(np.nanmax(_arr(run, f"ee_pos_err_{ee}")[cap])))
            ratios.append(peaks[0] / peaks[1])
        _dist(m, f"ratio_{ee}", ratios)
    m["first_end_effector"] = first
    m["a2_0.2a1_capture_start_s"] = capture_start(next(iter(pairs.values()))[0])
    m["a2_a1_capture_start_s"] = capture_start(next(iter(pairs.values()))[1])
    med = m[f"ratio_{first}_median"]
    holds = _about(med, 0.5)
    return m, holds, None if holds else (
        f"For the first end effector ({first}: the manipulator that starts at θ^(1) = (45°, 90°), §IV.2) the "
        f"median reduction is {1 - med:.0%}, not ≈ 50 % (the other arm's: "
        f"{1 - m[f'ratio_{ees[1]}_median']:.0%}): the capture duration behind the claim (capture_start_s) follows "
        "from our reach test and standoff, which the paper does not give.")


# ----------------------------------------------------------------------------- P&M Fig. 2, Table I, MC
_T_SING = 4.75  # s, the slew's beta = 90 deg crossing (Fig. 2)


def _fig2_runs(df):
    return [select_run(df, {"scenario.name": "pm_3d_singularity", "controller.name": c}, "Fig. 2")
            for c in ("mb1", "mb2")]


def _failure_time(run):
    msg = run.attrs.get("message", "")
    try:
        return float(msg.split("t = ", 1)[1].split(" s", 1)[0])
    except (IndexError, ValueError):
        return float(_arr(run, "t")[-1])


def _pm2(df, extras):
    mb1, mb2 = _fig2_runs(df)
    t_fail = _failure_time(mb1) if mb1.attrs["status"] != "ok" else None
    m = {"mb1_status": mb1.attrs["status"], "mb1_message": mb1.attrs.get("message", ""),
         "mb1_stop_t_s": t_fail, "mb1_peak_beta_deg": float(np.nanmax(_arr(mb1, "beta")) / DEG),
         "mb1_peak_S0_cond": float(np.nanmax(_arr(mb1, "S0_cond"))), "mb2_status": mb2.attrs["status"],
         "mb2_peak_att_err_deg": float(np.nanmax(_arr(mb2, "sc_att_err")) / DEG),
         "mb2_final_beta_deg": float(_arr(mb2, "beta")[-1] / DEG), "mb2_t_end_s": float(_arr(mb2, "t")[-1])}
    mb1_fails_at_S0 = (mb1.attrs["status"] in ("failed", "diverged") and "S0" in m["mb1_message"]
                       and t_fail is not None and _in(_T_SING - 0.25, t_fail, _T_SING + 0.25))
    mb2_tracks = (mb2.attrs["status"] == "ok" and m["mb2_peak_att_err_deg"] <= 0.1 and m["mb2_final_beta_deg"] > 90.0)
    holds = mb1_fails_at_S0 and mb2_tracks
    expl = None
    if not holds:
        expl = ("MB1 did not stop at S0 within 0.25 s of 4.75 s" if not mb1_fails_at_S0 else
                "MB2 did not track through β = 90° within 0.1°") + "; see Fig. 2 (b)-(c)."
    return m, holds, expl


def _pm2_growth(df, extras):
    mb1, _ = _fig2_runs(df)
    t, e = _arr(mb1, "t"), _arr(mb1, "sc_att_err")
    t_end = _failure_time(mb1) if mb1.attrs["status"] != "ok" else _T_SING
    early, late = e[t <= 3.0], e[(t > t_end - 0.5) & (t <= t_end)]
    if not len(early) or not len(late):
        raise NotInDataset("Fig. 2: the MB1 run has no samples before 3 s or in the 0.5 s before it stops")
    growth = float(np.nanmax(late) / max(float(np.nanmax(early)), 1e-300))
    m = {"mb1_peak_t_le_3s_rad": float(np.nanmax(early)), "mb1_peak_last_0.5s_rad": float(np.nanmax(late)),
         "growth": growth, "cond_S0_at_3s": float(np.interp(3.0, t, _arr(mb1, "S0_cond")))}
    holds = growth >= 2.0
    return m, holds, None if holds else (
        f"MB1's attitude error changes by {growth:.2g}× as S0 becomes ill-conditioned: with exact measurements and "
        "an exact model MB1's feedback linearization keeps its Euler-angle error dynamics (Eq. 25-26) linear "
        "wherever S0 can be inverted, so nothing makes the error grow before the conditioning limit stops MB1; "
        "the paper does not say what made its error grow (its plant may have been integrated in Euler angles).")


def _table1_ops(extras):
    data = (extras or {}).get("table1") or {}
    rows = data.get("operations")
    if not rows:
        raise NotInDataset("table1.json has no operation counts ('operations')")
    return rows


def _fit(N, y):
    return float(np.polyfit(np.log(np.asarray(N, float)), np.log(np.asarray(y, float)), 1)[0])


def _pm_table1(df, extras):
    rows = _table1_ops(extras)
    m, holds = {}, True
    for fam in sorted({r["family"] for r in rows}):
        R = sorted((r for r in rows if r["family"] == fam), key=lambda r: r["N"])
        N = [r["N"] for r in R]
        if len(N) < 2:
            continue
        law = {c: _fit(N, [r[f"law_{c}_mul"] for r in R]) for c in ("tj", "mb1")}
        table = {c: _fit(N, [r[f"table_{c}_mul"] for r in R]) for c in ("tj", "mb1")}
        step_ratio = [r["step_mb1_mul"] / r["step_tj_mul"] for r in R]
        m[f"{fam}_N"] = N
        m[f"{fam}_law_exponent_tj"], m[f"{fam}_law_exponent_mb1"] = law["tj"], law["mb1"]
        m[f"{fam}_table_exponent_tj"], m[f"{fam}_table_exponent_mb1"] = table["tj"], table["mb1"]
        m[f"{fam}_law_mb1_mults_over_table"] = [r["law_mb1_mul"] / r["table_mb1_mul"] for r in R]
        m[f"{fam}_law_tj_mults_over_table"] = [r["law_tj_mul"] / r["table_tj_mul"] for r in R]
        m[f"{fam}_step_exponent_tj"] = _fit(N, [r["step_tj_mul"] for r in R])
        m[f"{fam}_step_exponent_mb1"] = _fit(N, [r["step_mb1_mul"] for r in R])
        m[f"{fam}_step_mb1_over_tj"] = step_ratio
        holds &= all(abs(law[c] - table[c]) <= 0.2 for c in ("tj", "mb1"))
        holds &= all(x > 1 for x in step_ratio) and bool(np.all(np.diff(step_ratio) > 0))
    if not m:
        raise NotInDataset("table1.json: fewer than two sizes per family")
    expl = ("The counted operations do not grow as Table I's formulas do (exponents above), or the whole step "
            "does not cost MB1 increasingly more than TJ.")
    if holds:
        expl = ("TJ's law counts 2N² + 2N multiplications (J q̇ and J^T(...)), a third fewer than Table I's 3N²; "
                "MB1's 2N³ + 5N² + ... is within a few % of 2N³ + 7N². The whole step adds the model (H, C, the "
                "Jacobian), which the paper assumes given.")
    return m, bool(holds), expl


def _mc_levels(df, ctrl):
    table = monte_carlo_table(df)
    return table[table["controller"] == ctrl].sort_values("level")


def _pm_mc(df, extras):
    grp = _mc_levels(df, "mb1")
    if len(grp) < 2:
        raise NotInDataset("Monte-Carlo study: no MB1 runs at two or more uncertainty levels")
    lv, med = grp["level"].to_numpy(float), grp["peak_ee_err_median"].to_numpy(float)
    m = {"levels": lv.tolist(), "mb1_median_peak_ee_err_m": med.tolist(), "factor_largest_over_exact": med[-1] / med[0]}
    holds = bool(np.all(np.diff(med) > 0)) and m["factor_largest_over_exact"] >= 2.0
    return m, holds, None if holds else ("At these levels the PD feedback dominates MB1's error, so the model "
                                         "error does not show in the peak.")


def _pm_tj_comparable(df, extras):
    mb1, tj = _mc_levels(df, "mb1"), _mc_levels(df, "tj")
    if not len(mb1) or not len(tj):
        raise NotInDataset("Monte-Carlo study: no MB1 or TJ runs")
    level = float(min(mb1["level"].max(), tj["level"].max()))
    e1 = float(mb1.loc[np.isclose(mb1["level"], level), "peak_ee_err_median"].iloc[0])
    et = float(tj.loc[np.isclose(tj["level"], level), "peak_ee_err_median"].iloc[0])
    ratio = et / e1
    m = {"level": level, "mb1_median_peak_m": e1, "tj_median_peak_m": et, "tj_over_mb1": ratio}
    holds = ratio <= 2.0
    return m, holds, None if holds else (
        f"At {level:.0%} model error TJ's median peak error is still {ratio:.2g}× MB1's: our MB1 degrades "
        "gracefully (its error grows roughly in proportion to the model error) and TJ's heuristic gains leave it "
        "far behind, so the paper's conclusion needs larger model errors than the study runs.")


def _spatial_runs(df, ctrl, level):
    return _ok(select_run(df, {"scenario.name": "pm_spatial_capture", "controller.name": ctrl,
                               "uncertainty.level": level}, "pm_spatial_capture"))


def _pm_spatial_exact(df, extras):
    m = {}
    for c in ("mb1", "mb2"):
        run = _spatial_runs(df, c, 0.0)
        m[f"{c}_peak_ee_err_m"] = float(max(np.nanmax(_arr(run, "ee_pos_err_arm1_ee")),
                                            np.nanmax(_arr(run, "ee_pos_err_arm2_ee"))))
        m[f"{c}_capture_start_s"] = capture_start(run)
    holds = all(m[f"{c}_peak_ee_err_m"] <= 1e-4 for c in ("mb1", "mb2"))
    return m, holds, None if holds else ("The capture's quintic starts with zero acceleration while the "
                                         "end effector is accelerating with the spacecraft; the jump shows under "
                                         "the 100 Hz zero-order hold.")


def _pm_spatial_tj_vs_mb1(df, extras):
    keys = {"scenario.name": "pm_spatial_capture", "uncertainty.level": 0.1}
    pairs = _paired(df, {**keys, "controller.name": "mb1"}, {**keys, "controller.name": "tj"}, "pm_spatial_capture")
    p1 = [float(np.nanmax(_arr(mb1, "ee_pos_err_arm1_ee"))) for mb1, _ in pairs.values()]
    pt = [float(np.nanmax(_arr(tj, "ee_pos_err_arm1_ee"))) for _, tj in pairs.values()]
    m = {"seeds": len(pairs), "mb1_peak_median_m": _quartiles(p1)[1], "tj_peak_median_m": _quartiles(pt)[1]}
    med = _dist(m, "ratio", [b / a for a, b in zip(p1, pt)])
    holds = _about(med, 40.0)
    return m, holds, None if holds else (
        f"In 3-D TJ's error is {med:.3g}× MB1's (median over {len(pairs)} seeds, quartiles {m['ratio_q1']:.3g}–"
        f"{m['ratio_q3']:.3g}): MB1's error follows the model-error draw, and our out-of-plane gains and target are "
        "not the paper's (it shows the planar robot only).")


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
    holds = rel_L <= 1e-9  # the linear momentum is zero by construction (CM velocity fixed), not judged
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
    holds = rot[-1] >= 0.1 * DEG  # the closure is guaranteed by the waypoints: reported, not judged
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


def _momentum_balance(run):
    """max |L(t) + L_c(t)| (N m s): the robot's angular momentum from the dynamics' momentum function
    plus the counter momentum of Eq. (28), which conservation (L0 = 0) requires to cancel; and the
    peak |L_c| as its scale."""
    L = np.stack([_arr(run, f"L_{w}") for w in "xyz"], axis=1)
    Lc = np.stack([_arr(run, f"lc_{w}") for w in "xyz"], axis=1)
    return float(np.max(np.linalg.norm(L + Lc, axis=1))), float(np.max(np.linalg.norm(Lc, axis=1)))


def _uy_c1(df, extras):
    run = _uy(df, "uy_capture_3axis", "C1")
    imbalance, scale = _momentum_balance(run)
    m = {"momentum_imbalance_Nms": imbalance, "peak_counter_momentum_Nms": scale,
         "relative_imbalance": imbalance / max(scale, 1e-300),
         "max_attitude_change_rad": float(np.nanmax(_arr(run, "base_rotation"))),
         "max_line_error_m": float(np.nanmax(_arr(run, "ee_pos_err_hand")))}
    holds = m["relative_imbalance"] <= 1e-9 and scale > 0
    return m, holds, None if holds else ("The counter momentum of Eq. (28) does not cancel the arm's momentum "
                                         "as computed by the dynamics: the satellite could not be held.")


def _uy_c2_roll(df, extras):
    run = _uy(df, "uy_capture_2axis", "C2")
    g = float(np.nanmax(np.abs(_arr(run, "base_gamma"))))
    imbalance, scale = _momentum_balance(run)
    holds = g > 1e-3 and imbalance <= 1e-9 * max(scale, 1e-300)
    return ({"max_abs_roll_gamma_rad": g, "momentum_imbalance_Nms": imbalance, "peak_counter_momentum_Nms": scale,
             "max_abs_alpha_rad": float(np.nanmax(np.abs(_arr(run, "base_alpha")))),
             "max_abs_beta_rad": float(np.nanmax(np.abs(_arr(run, "base_beta"))))}, holds,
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
    # J* - J_fixed = O(1/scale) as the base grows: the slope of log gap over the last two scale steps
    slope = float(np.polyfit(np.log(s[-3:]), np.log(g[-3:]), 1)[0]) if len(s) >= 3 else np.nan
    holds = bool(np.all(np.diff(g) < 0)) and _in(-1.15, slope, -0.85)
    return ({"robot": data.get("robot"), "scales": s.tolist(), "gaps": g.tolist(), "log_slope_last_decades": slope},
            holds, None if holds else "The gap does not fall as 1/scale: J* does not approach J_fixed at the rate "
            "its first-order expansion in the base's mass and inertia requires.")


CLAIMS: tuple[Claim, ...] = (
    Claim("pm_fig7_ee_error_ratio", "P&M", "With 10 % model error, TJ's peak end-effector error is about 40 times "
          "MB1's (Fig. 7a).", "“the errors occurring with TJ are about forty times larger than the errors with MB1”",
          f"Rule: holds if the median over ≥ {FIG7_MIN_SEEDS} seeds of TJ / MB1, each controller's maximum over the run "
          "of the first end effector's error (the manipulator starting at θ^(1) = (45°, 90°), §IV.2), is 40 ± 25 % "
          "(“about forty”: 30 ≤ median ≤ 50, half-way to the round numbers either side); quartiles and the chase- "
          "and capture-phase ratios are reported. The chase error is against the home posture on the spacecraft's "
          "desired pose; the arms are locked at home by the brake (scenario.brake). Runs: pm_capture, "
          "uncertainty.level 0.1, every body perturbed (uncertainty.bodies=all), nominal planner.",
          _pm7_ee_ratio),
    Claim("pm_fig7_mb1_chase_error_small", "P&M", "During the chase MB1's end-effector error is almost zero, the "
          "manipulators being kept at home; errors appear in the capture (Fig. 7a).",
          "“During the chase phase, this error is almost zero for MB1”",
          "Rule: holds if the median over seeds of MB1's chase-phase peak over its capture-phase peak (first end "
          "effector) is ≤ 0.1 (“almost zero” against the capture error); the arms' largest joint deviation from home "
          "in the chase is reported. Same runs as Fig. 7a.", _pm7_mb1_chase),
    Claim("pm_fig7_thrusters_same", "P&M", "The spacecraft thruster forces are about the same for MB1 and TJ "
          "(Fig. 7b).", "“the required forces are about the same for both algorithms”",
          "Rule: holds if TJ / MB1 is within 0.8 ... 1.25 (“about the same”: ±20 %) for both the peak thrust "
          f"magnitude hypot(f_x, f_y) and the effort ∫|f| dt, each the median over ≥ {CLAIM_MIN_SEEDS} seeds (quartiles "
          "reported). Same runs as Fig. 7a.", _pm7_thrusters),
    Claim("pm_fig7_joint_torques_lower", "P&M", "The required joint torques are lower with MB1 than with TJ "
          "(Fig. 7c).", "“The required joint torques are lower in MB1”",
          "Rule: holds if the median over ≥ 10 seeds of MB1 / TJ peak |torque| over the joints of the first "
          "manipulator (θ^(1) = (45°, 90°) at home) is below 1; quartiles and the seeds where MB1's is lower are "
          "reported. Same runs as Fig. 7a.",
          _pm7_torques),
    Claim("pm_fig7_errors_vanish", "P&M", "The tracking errors decrease with time and eventually vanish, for MB1 and "
          "TJ (Fig. 7a).", "“These errors decrease with time and eventually vanish, in both MB and TJ algorithms”",
          "Rule: holds if, for each controller and every seed (≥ 10), the first end effector's error at the last "
          "sample is below 1 % of its peak.",
          _pm7_vanish),
    Claim("pm_mb1_mb2_identical", "P&M", "On the planar robot the two model-based laws MB1 and MB2 (Eq. 29-37, "
          "Euler parameters about z) yield almost identical results (§IV.2).",
          "“the two model-based control algorithms (MB1, MB2) yield almost identical results”",
          "Rule: holds if the arm-1 EE error histories differ (by more than 0: MB2 runs its own law) by at most 1 % of "
          "MB1's peak (“almost identical”) in every seed (≥ 10). 10 % model error.", _pm_mb1_mb2),
    Claim("pm_fig5_symmetric_grasp", "P&M", "During capture (11 < t < 15 s) the spacecraft torque peak with a "
          "symmetric grasp is almost half of that with a 5° misalignment (Fig. 5).",
          "“the torque peak for symmetric grasp is almost half of the one for non-symmetric grasp”",
          "Rule: holds if the median over ≥ 10 seeds of peak |n_z| in 11 < t < 15 s, symmetric / 5° misaligned, is "
          "0.5 ± 25 % (“almost half”, the tolerance of every “about”: 0.375 ≤ median ≤ 0.625; quartiles reported). "
          "MB1, 10 % model error, a2 = 0.2 a1.", _pm5_grasp),
    Claim("pm_fig6_lower_thrust", "P&M", "a2 = 0.2 a1 results in lower thruster forces before the grasp than "
          "a2 = a1 (Fig. 6a).", "“the former results in lower thruster forces before the grasp”",
          f"Rule: holds if the peak |f| = hypot(f_x, f_y) for {_PM6_LO:g} ≤ t ≤ {_PM6_HI:g} s (after the acceleration "
          "segment, the same for both since a1 is, up to the grasp at t_f) is lower with a2 = 0.2 a1. MB1, 10 % "
          "model error; the median over ≥ 10 seeds of the ratio below 1.", _pm6_thrusters),
    Claim("pm_fig6_lower_torque", "P&M", "a2 = 0.2 a1 also requires a lower torque on the spacecraft (Fig. 6b).",
          "“also requires lower torque on the spacecraft”",
          f"Rule: holds if the peak |n_z| for {_PM6_LO:g} ≤ t ≤ {_PM6_HI:g} s is lower with a2 = 0.2 a1 (median over "
          "≥ 10 seeds of the ratio below 1).",
          _pm6_torque),
    Claim("pm_fig6_less_ee_error", "P&M", "a2 = 0.2 a1 reduces the first end effector's tracking error almost 50 % "
          "with respect to a2 = a1 (Fig. 6c, “First end-effector positioning error”).",
          "“tracking errors are reduced almost 50% with respect to the ones of a2 = a1”",
          "Rule: holds if the median over ≥ 10 seeds of the first end effector's capture-phase peak error, a2 = 0.2 a1 "
          "over a2 = a1, is 0.5 ± 25 % (“almost 50 %”: 0.375 … 0.625). First: the manipulator that starts at "
          "θ^(1) = (45°, 90°) -- Eq. (38) orders q by manipulator and §IV.2's q(0) gives manipulator 1 those angles "
          "(arm1 of pm_planar_3arm); both arms' ratios are reported. MB1, 10 % model error.", _pm6_ee),
    Claim("pm_fig2_singularity", "P&M", "Passing through the Euler-angle singularity MB1 fails computationally, "
          "while MB2 (Euler parameters) tracks (Fig. 2; pm_spatial_2arm, arms and antenna active).",
          "“if it passes through them, the control algorithm fails computationally” / MB2 “overcomes these "
          "non-physical singularities”",
          "Rule: holds if MB1 ended failed or diverged with a message naming S0 within 0.25 s of the β = 90° "
          "crossing at 4.75 s, and MB2 ended ok with its attitude error ≤ 0.1° and β past 90° at the end.", _pm2),
    Claim("pm_fig2_error_grows", "P&M", "As the attitude approaches the singularity MB1's orientation error grows "
          "(Fig. 2).", "“As the system gets closer to these representational singularities, the orientational error "
          "grows”",
          "Rule: holds if MB1's peak attitude error in the 0.5 s before it stops is at least twice its peak in "
          "t ≤ 3 s (cond S0 ≤ 12 there).", _pm2_growth),
    Claim("pm_table1_cost_growth", "P&M", "TJ needs far fewer operations per step than MB1, and the gap grows with "
          "the number of DOF N (Table I: TJ 3N², MB1 2N³ + 7N² multiplications).",
          "“implementation of TJ control significantly reduces the amount of required computations”",
          "Rule: (operation counts from the SX graphs, table1.json) holds if, per family (planar N = 5…13, spatial), "
          "the fitted exponent of the law's multiplications (model quantities given, as Table I assumes) is within "
          "±0.2 of Table I's formula fitted over the same N, and the whole-step MB1 / TJ multiplication ratio is > 1 "
          "and grows with N.", _pm_table1),
    Claim("pm_mc_model_error", "P&M", "The performance of the model-based algorithm deteriorates in the presence of "
          "larger model uncertainties (§IV.2); measured by the Monte-Carlo study.",
          "“a drastic deterioration in the performance of model-based algorithms in the presence of model "
          "uncertainties”",
          "Rule: holds if MB1's median peak EE error (arm 1, over seeds) increases with every model-error level and "
          "is at least 2× its exact-model value at the largest level.", _pm_mc),
    Claim("pm_tj_comparable_under_uncertainty", "P&M", "Under model uncertainty a simple TJ controller yields "
          "results comparable to the model-based one (§V).",
          "“In such cases a simple transposed Jacobian algorithm can yield comparable results”",
          "Rule: holds if at the largest model-error level of the Monte-Carlo study TJ's median peak EE error is "
          "at most 2× MB1's (“comparable”).", _pm_tj_comparable),
    Claim("pm_spatial_exact_tracking", "P&M", "With accurately known dynamic properties the model-based controllers "
          "track well: MB1 and MB2 on pm_spatial_2arm, 3-D chase and two-arm capture of a tumbling target.",
          "“if dynamic properties are accurately known, model-based controllers provide good tracking”",
          "Rule: holds if the peak EE error of both arms is ≤ 0.1 mm for MB1 and MB2 (pm_spatial_capture, exact "
          "model).", _pm_spatial_exact),
    Claim("pm_spatial_tj_vs_mb1", "P&M", "In 3-D too, with 10 % model error TJ's peak end-effector error is about "
          "40 times MB1's.", "“about forty times larger” (shown in the paper for the planar robot)",
          "Rule: holds if the median over ≥ 10 seeds of TJ / MB1 peak arm-1 EE error on pm_spatial_capture (10 % model "
          "error) is 40 ± 25 % (30 … 50, as Fig. 7a); quartiles reported.", _pm_spatial_tj_vs_mb1),
    Claim("uy_a1_attitude_change", "U&Y", "In the deployment (A1) the reaction on the satellite attitude is too "
          "serious to be neglected (Fig. 3c).", "“too serious to be neglected”",
          "Rule: holds if the satellite's rotation from its initial attitude reaches 1° or more (a satellite's "
          "pointing budget is usually well below 1°).", _uy_a1_attitude),
    Claim("uy_a1_momentum_conserved", "U&Y", "Angular momentum stays at its initial value through the "
          "free-floating deployment (Eq. 3, 19).", "momentum conservation (Eq. 2-3)",
          "Rule: holds if max |L(t) − L(0)|, L from the dynamics' momentum function at the integrated state, is ≤ "
          "1e-9 of the largest angular momentum the satellite body takes up, |I0 ω0|. The linear momentum is zero "
          "by construction (the rate model fixes the CM) and only reported.", _uy_a1_momentum),
    Claim("uy_a2_cyclic_attitude_change", "U&Y", "A cyclic joint motion (A2) returns the joints to their start while "
          "the satellite attitude changes (Fig. 4): the non-holonomic effect.", "“non-holonomic” attitude change",
          "Rule: holds if the satellite's net rotation at the end is ≥ 0.1°; the joint closure is guaranteed by the "
          "waypoints and only reported.", _uy_a2),
    Claim("uy_b_line_tracking", "U&Y", "With RMRC and J* (Eq. 22) the end effector follows the straight capture line "
          "while the base moves (B, Fig. 5).", "the hand follows the line",
          "Rule: holds if the EE distance from the desired point stays ≤ 1e-6 m and the base rotates by more than "
          "1e-3 rad or translates by more than 1 mm.", _uy_b),
    Claim("uy_c1_attitude_held", "U&Y", "Under 3-axis control by counter momentum (Eq. 28-31) the satellite "
          "attitude is held during the capture (C1, Fig. 6).", "attitude held by counter momentum",
          "Rule: holds if the counter momentum L_c of Eq. (28) cancels the robot's angular momentum as the dynamics "
          "compute it, |L + L_c| ≤ 1e-9 of peak |L_c| (what holding the attitude requires; the rate model keeps the "
          "attitude fixed by construction, reported only).", _uy_c1),
    Claim("uy_c2_roll_free", "U&Y", "Under 2-axis control (α = β = 0, L_c(roll) = 0) the roll axis is free and the "
          "satellite rolls (C2, Fig. 7b).", "roll axis free",
          "Rule: holds if the roll γ changes by more than 1e-3 rad and the total angular momentum L + L_c stays "
          "within 1e-9 of peak |L_c| of zero (α, β are held by construction, reported only).", _uy_c2_roll),
    Claim("uy_c2_less_counter_momentum", "U&Y", "2-axis control requires less counter momentum in total than 3-axis "
          "control (Fig. 6a vs 7a).", "less counter momentum",
          "Rule: holds if C2 is below C1 by both measures: ∫|L_c| dt over the run (N m s · s) and the peak |L_c| "
          "(N m s).", _uy_c2_momentum),
    Claim("uy_jstar_fixed_base_limit", "U&Y", "The generalized Jacobian J* tends to the conventional fixed-base "
          "Jacobian as the satellite's mass and inertia grow (§III).", "J* → J as the base grows",
          "Rule: holds if ‖J* − J_fixed‖ decreases at every scale step and falls as 1/scale over the last two "
          "decades (log-log slope −1 ± 0.15), jstar_convergence.json.", _uy_jstar),
)


def claims(df, extras=None, ids=None) -> list[dict]:
    """Every claim of both papers measured on ``df`` and on ``extras`` (the parsed
    ``table1`` and ``jstar_convergence`` JSON files, or None). A claim whose runs are missing
    is listed with ``holds`` None and a note naming what is missing. ``ids`` limits the list to those claims."""
    out = []
    for c in CLAIMS:
        if ids is not None and c.id not in ids:
            continue
        entry = {"id": c.id, "paper": c.paper, "claim": c.claim, "paper_value": c.paper_value}
        try:
            measured, holds, explanation = c.measure(df, extras or {})
        except NotInDataset as exc:
            entry.update(measured=None, holds=None, note=f"{c.rule} Not in this dataset: {exc}.", explanation=None)
        else:
            entry.update(measured=measured, holds=bool(holds), note=c.rule, explanation=explanation)
        out.append(entry)
    return out
