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


# The Fig. 2 runs (conf/paper.yaml): the paper's (exact model, 100 Hz, kp = kd = 4), then the
# conditions under which MB1's Euler-angle inversion hurts -- the sample rate (20 Hz), with 10 % model
# error, and stiff gains (mb1_stiff) -- and the paper's remedy under the last (mb1_switch).
_FIG2 = {"scenario.name": "pm_3d_singularity"}
_FIG2_VARIANTS = {  # tag -> selection keys
    "mb1_20hz": {"controller.name": "mb1", "sim.control_rate": 20.0, "uncertainty.level": 0.0},
    "mb1_20hz_me10": {"controller.name": "mb1", "sim.control_rate": 20.0, "uncertainty.level": 0.1},
    "mb1_stiff_20hz_me10": {"controller.name": "mb1_stiff"},
    "mb1_switch_stiff_20hz_me10": {"controller.name": "mb1_switch"},
}


def _fig2_runs(df):
    return [select_run(df, {**_FIG2, "controller.name": "mb1", "sim.control_rate": 100.0, "uncertainty.level": 0.0},
                       "Fig. 2"),
            select_run(df, {**_FIG2, "controller.name": "mb2"}, "Fig. 2")]


def _failure_time(run):
    msg = run.attrs.get("message", "")
    try:
        return float(msg.split("t = ", 1)[1].split(" s", 1)[0])
    except (IndexError, ValueError):
        return float(_arr(run, "t")[-1])


def fig2_singularity_measures(run) -> dict:
    """What an MB1 run of pm_3d_singularity does round the beta = 90 deg crossing at 4.75 s: status,
    the peak attitude error (deg) for t <= 3 s, in the 0.5 s before the crossing and after it (to t_f),
    the peak command over its limit (before clipping, ``u_cmd_peak_ratio``) before and within
    0.25 s of the crossing, the control steps that clipped an actuator, the peak cond S0 at the
    samples, and the samples with a non-finite value."""
    t, e = _arr(run, "t"), _arr(run, "sc_att_err") / DEG
    num = run.select_dtypes("number")
    m = {"status": run.attrs["status"], "message": run.attrs.get("message", ""), "t_end_s": float(t[-1])}

    def peak(x, mask):   # None where the run has no such samples (NaN would not compare equal to itself)
        x = x[mask]
        return float(np.nanmax(x)) if x.size and not np.all(np.isnan(x)) else None

    m["att_err_peak_t_le_3s_deg"] = peak(e, t <= 3.0)
    m["att_err_peak_approach_deg"] = peak(e, (t > _T_SING - 0.5) & (t < _T_SING))
    m["att_err_peak_after_deg"] = peak(e, (t > _T_SING) & (t <= 2 * _T_SING))
    if "u_cmd_peak_ratio" in run.columns:
        r = _arr(run, "u_cmd_peak_ratio")
        m["u_cmd_over_limit_peak_before"] = peak(r, t < _T_SING - 0.25)
        m["u_cmd_over_limit_peak_crossing"] = peak(r, np.abs(t - _T_SING) <= 0.25)
        m["saturated_steps"] = int(np.nansum(_arr(run, "saturated_steps")))
    m["S0_cond_peak"] = float(np.nanmax(_arr(run, "S0_cond")))
    vals = num.loc[:, num.notna().any()].to_numpy(float)   # the dataset's other runs' columns are NaN here
    m["nonfinite_samples"] = int((~np.isfinite(vals)).any(axis=1).sum())
    return m


def _g(x) -> str:
    return "n/a" if x is None else f"{x:.3g}"


def _fig2_variants(df) -> dict:
    out = {}
    for tag, keys in _FIG2_VARIANTS.items():
        try:
            out[tag] = fig2_singularity_measures(select_run(df, {**_FIG2, **keys}))
        except NotInDataset:
            continue
    return out


def _pm2(df, extras):
    mb1, mb2 = _fig2_runs(df)
    t_fail = _failure_time(mb1) if mb1.attrs["status"] != "ok" else None
    m = {"mb1_status": mb1.attrs["status"], "mb1_message": mb1.attrs.get("message", ""),
         "mb1_stop_t_s": t_fail, "mb1_peak_beta_deg": float(np.nanmax(_arr(mb1, "beta")) / DEG),
         "mb1_final_beta_deg": float(_arr(mb1, "beta")[-1] / DEG),
         "mb1": fig2_singularity_measures(mb1), "mb2_status": mb2.attrs["status"],
         "mb2_peak_att_err_deg": float(np.nanmax(_arr(mb2, "sc_att_err")) / DEG),
         "mb2_final_beta_deg": float(_arr(mb2, "beta")[-1] / DEG), "mb2_t_end_s": float(_arr(mb2, "t")[-1])}
    m.update(_fig2_variants(df))
    msg = m["mb1_message"]
    mb1_fails = (mb1.attrs["status"] in ("failed", "diverged") and ("S0" in msg or "not finite" in msg)
                 and t_fail is not None and _in(_T_SING - 0.25, t_fail, _T_SING + 0.25))
    mb2_tracks = (mb2.attrs["status"] == "ok" and m["mb2_peak_att_err_deg"] <= 0.1 and m["mb2_final_beta_deg"] > 90.0)
    holds = mb1_fails and mb2_tracks
    expl = None
    if not mb2_tracks:
        expl = "MB2 did not track through β = 90° within 0.1°; see Fig. 2."
    elif not holds:
        a = m["mb1"]
        parts = [f"MB1 runs Eq. (15)/(19) as written and passes β = 90° ({mb1.attrs['status']}, β {m['mb1_final_beta_deg']:.1f}° "
                 f"at the end): cond S0 reaches {a['S0_cond_peak']:.3g} at the samples, no value is non-finite, "
                 f"its commands stay at {_g(a.get('u_cmd_over_limit_peak_crossing'))} of the limits at the "
                 f"crossing and its error peaks at {_g(a['att_err_peak_after_deg'])}° after it — in exact arithmetic "
                 "S0 is singular only on a set the sampled attitude never hits exactly, so nothing fails computationally"]
        variants = {k: v for k, v in m.items() if k in _FIG2_VARIANTS and not k.startswith("mb1_switch")}
        if variants:
            failed = [k for k, v in variants.items() if v["status"] != "ok" or v["nonfinite_samples"]]
            parts.append("none of the 20 Hz / 10 % / stiff-gain runs fails computationally either" if not failed else
                         f"{', '.join(failed)} ended {', '.join(variants[k]['status'] for k in failed)}")
        v = m.get("mb1_stiff_20hz_me10")
        if v:
            parts.append(f"what does appear, with stiff gains, 20 Hz and 10 % model error, is a command of "
                         f"{_g(v.get('u_cmd_over_limit_peak_crossing'))}× its limit at the crossing "
                         f"({v.get('saturated_steps', 0)} clipped steps) and an error jumping from "
                         f"{_g(v['att_err_peak_approach_deg'])}° before to {_g(v['att_err_peak_after_deg'])}° after it, "
                         "still finite (at 20 Hz and 10 % alone: "
                         f"{_g(m.get('mb1_20hz_me10', {}).get('att_err_peak_after_deg'))}°)")
        expl = "; ".join(parts) + "."
    return m, holds, expl


def _pm2_growth(df, extras):
    mb1, _ = _fig2_runs(df)
    t, e = _arr(mb1, "t"), _arr(mb1, "sc_att_err")
    t_end = _failure_time(mb1) if mb1.attrs["status"] != "ok" else _T_SING
    early, late = e[t <= 3.0], e[(t > t_end - 0.5) & (t < t_end)]
    if not len(early) or not len(late):
        raise NotInDataset("Fig. 2: the MB1 run has no samples before 3 s or in the 0.5 s before the crossing")
    growth = float(np.nanmax(late) / max(float(np.nanmax(early)), 1e-300))
    m = {"mb1_peak_t_le_3s_rad": float(np.nanmax(early)), "mb1_peak_last_0.5s_rad": float(np.nanmax(late)),
         "growth": growth, "cond_S0_at_3s": float(np.interp(3.0, t, _arr(mb1, "S0_cond")))}
    after = e[(t > _T_SING) & (t <= 2 * _T_SING)]
    if len(after):
        m["growth_after_crossing"] = float(np.nanmax(after) / max(float(np.nanmax(early)), 1e-300))
    for tag, v in _fig2_variants(df).items():
        if v["att_err_peak_t_le_3s_deg"] is None:
            continue
        base = max(v["att_err_peak_t_le_3s_deg"], 1e-300)
        for k, key in (("approach", "att_err_peak_approach_deg"), ("after_crossing", "att_err_peak_after_deg")):
            if v[key] is not None:
                m[f"{tag}_growth_{k}"] = v[key] / base
    holds = growth >= 2.0
    expl = None
    if not holds:
        worst = max((m[k] for k in m if k.endswith("_growth_approach") and not k.startswith("mb1_switch")),
                    default=growth)
        after = ", ".join(f"{k[:-len('_growth_after_crossing')]} {m[k]:.3g}×" for k in m
                          if k.endswith("_growth_after_crossing") and not k.startswith("mb1_switch"))
        expl = (f"MB1's attitude error changes by {growth:.2g}× on the approach (no stop imposed; at most "
                f"{worst:.2g}× in the sample-rate / model-error / stiff-gain runs): the feedback linearization keeps "
                "the Euler-angle error dynamics (Eq. 25-26) linear wherever S0 can be inverted, so the error does not "
                "grow before β = 90°. It grows after the crossing instead (peak after it over peak for t ≤ 3 s: "
                f"{after or 'n/a'}), with the sample rate and model error, and most where stiff gains saturate the "
                "commands.")
    return m, holds, expl


def _pm2_switch(df, extras):
    run = select_run(df, {**_FIG2, **_FIG2_VARIANTS["mb1_switch_stiff_20hz_me10"]}, "Fig. 2 (Euler-set switching)")
    m = {"switch": fig2_singularity_measures(run), "final_beta_deg": float(_arr(run, "beta")[-1] / DEG)}
    plain = _fig2_variants(df).get("mb1_stiff_20hz_me10")
    if plain:
        m["without_switching"] = plain
    sw = m["switch"]
    peaks = [sw["att_err_peak_approach_deg"], sw["att_err_peak_after_deg"]]
    holds = (sw["status"] == "ok" and all(x is not None and x <= 0.1 for x in peaks)
             and m["final_beta_deg"] > 90.0 and sw["nonfinite_samples"] == 0)
    expl = None
    if not holds:
        expl = (f"MB1 with Euler-set switching ended {sw['status']} with peak attitude errors of "
                f"{_g(peaks[0])}° / {_g(peaks[1])}° before / after the crossing, {sw['nonfinite_samples']} "
                "non-finite samples.")
    return m, holds, expl


def _pm_measurement(df, extras):
    keys = {"scenario.name": "pm_capture", "uncertainty.level": 0.1, "uncertainty.seed": 0,
            "planner.decel_ratio": 0.2, "planner.grasp_misalignment_deg": 0.0}
    m = {}
    for tag in ("mb1", "mb1_estimated", "mb1_mixed"):
        run = select_run(df, {**keys, "controller.name": tag}, "§III.1 measurement")
        e = _arr(run, "ee_pos_err_arm1_ee")
        m[f"{tag}_status"] = run.attrs["status"]
        m[f"{tag}_peak_arm1_m"], m[f"{tag}_final_arm1_m"] = float(np.nanmax(e)), float(e[-1])
        cap = run["phase"].to_numpy() == "capture"
        m[f"{tag}_capture_peak_arm1_m"] = float(np.nanmax(e[cap])) if cap.any() else float("nan")
    m["estimated_over_inertial_peak"] = m["mb1_estimated_peak_arm1_m"] / m["mb1_peak_arm1_m"]
    m["mixed_final_over_estimated_final"] = m["mb1_mixed_final_arm1_m"] / m["mb1_estimated_final_arm1_m"]
    holds = m["estimated_over_inertial_peak"] >= 10.0 and m["mixed_final_over_estimated_final"] <= 0.1
    expl = None
    if not holds:
        expl = ("The estimated feedback did not drift by 10× the inertial run's error, or the mixed strategy did not "
                "recover a tenth of it by the end.")
    return m, holds, expl


def _table1_ops(extras):
    data = (extras or {}).get("table1") or {}
    rows = data.get("operations")
    if not rows:
        raise NotInDataset("table1.json has no operation counts ('operations')")
    return rows


def _table1_families(rows):
    """(family, its rows sorted by N, the N) of every robot family with at least two sizes
    (fewer cannot give a growth exponent)."""
    for fam in sorted({r["family"] for r in rows}):
        R = sorted((r for r in rows if r["family"] == fam), key=lambda r: r["N"])
        if len(R) >= 2:
            yield fam, R, [r["N"] for r in R]


def _fit(N, y):
    return float(np.polyfit(np.log(np.asarray(N, float)), np.log(np.asarray(y, float)), 1)[0])


def _pm_table1(df, extras):
    rows = _table1_ops(extras)
    m, holds, off = {}, True, []
    for fam, R, N in _table1_families(rows):
        m[f"{fam}_N"] = N
        for k in ("mul", "add"):
            for c in ("tj", "mb1"):
                law = _fit(N, [r[f"law_{c}_{k}"] for r in R])
                table = _fit(N, [r[f"table_{c}_{k}"] for r in R])
                m[f"{fam}_law_exponent_{c}_{k}"], m[f"{fam}_table_exponent_{c}_{k}"] = law, table
                m[f"{fam}_law_{c}_{k}_over_table"] = [r[f"law_{c}_{k}"] / r[f"table_{c}_{k}"] for r in R]
                if abs(law - table) > 0.2:
                    holds = False
                    off.append(f"{fam} {c.upper()} {'multiplications' if k == 'mul' else 'additions'} N^{law:.2f} "
                               f"(Table I N^{table:.2f})")
            holds &= all(r[f"law_mb1_{k}"] > r[f"law_tj_{k}"] for r in R)
            if "law_mb1_eq23_mul" in R[0]:
                m[f"{fam}_law_exponent_mb1_eq23_{k}"] = _fit(N, [r[f"law_mb1_eq23_{k}"] for r in R])
        m[f"{fam}_step_exponent_tj"] = _fit(N, [r["step_tj_mul"] for r in R])
        m[f"{fam}_step_exponent_mb1"] = _fit(N, [r["step_mb1_mul"] for r in R])
        m[f"{fam}_step_mb1_over_tj"] = [r["step_mb1_mul"] / r["step_tj_mul"] for r in R]
        m[f"{fam}_step_mb1_over_tj_add"] = [r["step_mb1_add"] / r["step_tj_add"] for r in R]
    if not m:
        raise NotInDataset("table1.json: fewer than two sizes per family")
    expl = None
    if not holds:
        fam = sorted(k[:-2] for k in m if k.endswith("_N"))[0]
        expl = ("The generated control-law graphs do not grow as Table I's formulas: " + "; ".join(off or
                ["MB1's law is not costlier than TJ's at every N"]) + ". Table I's N³ is the two N×N products of "
                "H_hat = J^-T H J^-1 (Eq. 23); MB1 as evaluated applies J^-1 and H to vectors (Eq. 24 with Eq. 23 "
                "substituted, N²), and even Eq. 23 formed literally grows as N^"
                f"{m.get(f'{fam}_law_exponent_mb1_eq23_mul', float('nan')):.2f} on this robot's sparse J^-1 "
                f"({fam}). The whole step (model included) costs MB1 "
                f"{min(m[f'{fam}_step_mb1_over_tj']):.2g}–{max(m[f'{fam}_step_mb1_over_tj']):.2g}× TJ's "
                f"multiplications, exponent {m[f'{fam}_step_exponent_mb1']:.2f} against Table I's "
                f"{m[f'{fam}_table_exponent_mb1_mul']:.2f} (pm_table1_tj_cheaper).")
    return m, bool(holds), expl


def _pm_table1_step(df, extras):
    rows = _table1_ops(extras)
    m, holds = {}, True
    for fam, R, N in _table1_families(rows):
        m[f"{fam}_N"] = N
        for k in ("mul", "add"):
            ratio = [r[f"step_mb1_{k}"] / r[f"step_tj_{k}"] for r in R]
            m[f"{fam}_step_mb1_over_tj_{k}"] = ratio
            m[f"{fam}_step_exponent_tj_{k}"] = _fit(N, [r[f"step_tj_{k}"] for r in R])
            m[f"{fam}_step_exponent_mb1_{k}"] = _fit(N, [r[f"step_mb1_{k}"] for r in R])
            holds &= min(ratio) >= 2.0 and bool(np.all(np.diff(ratio) > 0))
        m[f"{fam}_table_exponent_mb1_mul"] = _fit(N, [r["table_mb1_mul"] for r in R])
    if not m:
        raise NotInDataset("table1.json: fewer than two sizes per family")
    return m, bool(holds), None if holds else (
        "One whole MB1 step is not at least twice a TJ step at every N, or the gap does not grow with N.")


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
    return m, holds, None if holds else ("The braked hands' chase error is the spacecraft's pose error on its "
                                         "desired motion (as Fig. 7a); it comes from the plan's acceleration steps "
                                         "under the 100 Hz zero-order hold.")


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
        f"{m['ratio_q3']:.3g}): TJ's peak (median {m['tj_peak_median_m']:.3g} m) is its chase error -- no model, the "
        "spacecraft lags the plan's acceleration segments and the locked arms are carried with it (the chase error "
        "is against the home posture on the desired pose, as Fig. 7a) -- while MB1's follows the model-error draw; "
        "our out-of-plane gains and target are not the paper's (it shows the planar robot only).")


def _pm_spatial_6dof_exact(df, extras):
    """pm_spatial_6dof_capture (6n+6 outputs, exact model): both hands' peak position and orientation
    errors for MB1 and MB2; TJ's beside them (reported, not judged)."""
    m, hands = {}, ("arm1_ee", "arm2_ee")
    for c in ("mb1", "mb2", "tj"):
        run = _ok(select_run(df, {"scenario.name": "pm_spatial_6dof_capture", "controller.name": c,
                                  "uncertainty.level": 0.0}, "pm_spatial_6dof_capture"))
        m[f"{c}_peak_pos_err_m"] = float(max(np.nanmax(_arr(run, f"ee_pos_err_{h}")) for h in hands))
        m[f"{c}_peak_att_err_rad"] = float(max(np.nanmax(_arr(run, f"ee_att_err_{h}")) for h in hands))
    holds = all(m[f"{c}_peak_pos_err_m"] <= 1e-4 and m[f"{c}_peak_att_err_rad"] <= 1e-3 for c in ("mb1", "mb2"))
    return m, holds, None if holds else ("The hands' errors come from the 100 Hz zero-order hold (they scale "
                                         "with the control period) and the switch into the capture quintic.")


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
          "Rule: holds if MB1 (nothing imposed: Eq. 15/19 solved as written; exact model, 100 Hz, the paper's run) "
          "ended failed or diverged with a message naming S0 or a non-finite command within 0.25 s of the β = 90° crossing at "
          "4.75 s, and MB2 ended ok with its attitude error ≤ 0.1° and β past 90° at the end. Commands, clipped "
          "steps, errors and non-finite samples of the 20 Hz / 10 % / stiff-gain runs are reported beside it.", _pm2),
    Claim("pm_fig2_error_grows", "P&M", "As the attitude approaches the singularity MB1's orientation error grows "
          "(Fig. 2).", "“As the system gets closer to these representational singularities, the orientational error "
          "grows”",
          "Rule: holds if MB1's peak attitude error in the 0.5 s before the β = 90° crossing (or before it stops) "
          "is at least twice its peak in t ≤ 3 s (cond S0 ≤ 12 there); the paper's run (exact model, 100 Hz). The "
          "growth after the crossing and in the 20 Hz / 10 % / stiff-gain runs is reported beside it.", _pm2_growth),
    Claim("pm_fig2_euler_switching", "P&M", "Switching to a different set of Euler angles near the singularity "
          "lets MB1 pass it (§III).",
          "“To avoid this situation, a different set of Euler angles must be used at such points”",
          "Rule: holds if MB1 with controller.params.euler_switching (switching 10° from β = 90°; stiff gains "
          "kp 100, kd 20, 20 Hz, 10 % model error: the run in which plain MB1 saturates at the crossing) ends ok with β past 90° and its peak "
          "attitude error ≤ 0.1° in the 0.5 s before and after the crossing (MB2's bound), nothing non-finite.",
          _pm2_switch),
    Claim("pm_measurement_strategies", "P&M", "Without inertial measurements the error can be estimated by "
          "integrating the equations of motion in real time, but model errors then enter; a mixed strategy uses "
          "inertial feedback in the terminal phase (§III.1).",
          "“errors due to model uncertainties will be introduced. A mixed strategy can also be employed”",
          "Rule: pm_capture, MB1, 10 % model error, seed 0: holds if the estimated run's peak arm-1 error is ≥ 10× "
          "the inertial run's (the model error enters), and the mixed run (inertial from 10 s) ends with ≤ 1/10 of "
          "the estimated run's final error (inertial feedback recovers in the terminal phase).", _pm_measurement),
    Claim("pm_table1_cost_growth", "P&M", "The operations of the TJ and MB1 control laws grow with the number of "
          "DOF N as Table I says (TJ 3N² multiplications and 3N² - 2N additions, MB1 2N³ + 7N² and 2N³ + 5N² - 4N), "
          "the model quantities given.",
          "Table I; “the inverse of the Jacobian matrix and its time derivative ... are available symbolically”",
          "Rule: (table1.json) holds if, per family (planar N = 5…13, spatial 9…15), the fitted exponents of the "
          "multiplications and of the additions of the generated TJ (Eq. 28) and MB1 (Eq. 24, as the controller "
          "evaluates it) law graphs -- CasADi SX counts with the robot's sparsity of J_q_hat, J_q_hat^-1 and H_delta "
          "as given inputs -- are each within ±0.2 of Table I's formula fitted over the same N, and MB1's law costs "
          "more than TJ's at every N. Eq. 23 formed literally and the whole step are reported beside it.", _pm_table1),
    Claim("pm_table1_tj_cheaper", "P&M", "TJ needs far fewer operations per control step than MB1, and the gap "
          "grows with N (§III.2, Table I).",
          "“implementation of TJ control significantly reduces the amount of required computations”",
          "Rule: (table1.json) holds if, per family, one whole MB1 step (model, Jacobian, solve, Eq. 15/19; counted "
          "from the generated graph) needs at least 2× the multiplications and 2× the additions of a TJ step at every "
          "N (“significantly”), and both ratios grow with N.", _pm_table1_step),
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
          "error) is 40 ± 25 % (30 … 50, as Fig. 7a); quartiles reported. As Fig. 7a, the arms are locked at home "
          "in the chase (scenario.brake) and the chase error is against the home posture on the desired pose.",
          _pm_spatial_tj_vs_mb1),
    Claim("pm_spatial_6dof_exact_tracking", "P&M", "With six-DOF arms (6n+6 outputs, Eq. 20/29) and accurately "
          "known dynamic properties, MB1 (Euler angles δ_E) and MB2 (Euler parameters, Eq. 37 per end effector) "
          "track each end effector's position and orientation: pm_spatial_6dof, two-hand capture of a tumbling "
          "target with the grasp orientation.",
          "“If all manipulators have six DOF, then a system of n manipulators will have 6n+6 DOF”; "
          "“for a perfect model-based control, feedback linearization results in zero tracking errors”",
          "Rule: holds if, for MB1 and MB2 (pm_spatial_6dof_capture, exact model), the peak position error of both "
          "hands is ≤ 0.1 mm and their peak orientation error ≤ 1 mrad; TJ's are reported.", _pm_spatial_6dof_exact),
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
