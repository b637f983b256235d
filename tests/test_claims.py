"""Every claim can fail on any one of its conditions: one synthetic dataset on which every rule
holds, and per claim and per condition of its rule a doctoring of that dataset -- a plausible
wrong result violating that condition only -- that must make the claim not hold.

The synthetic runs are inputs of the rules (shapes chosen to sit inside each rule's band), not
results: the claims are reproduced by the main job; here only the rules are tested.
"""
from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from freeflyer.report import CLAIMS, claims

T = np.linspace(0.0, 20.0, 401)
T_CAP = 11.5
PM_KEYS = {"scenario.name": "pm_capture", "uncertainty.level": 0.1, "planner.decel_ratio": 0.2,
           "planner.grasp_misalignment_deg": 0.0, "uncertainty.bodies": "all", "robot.name": "pm_planar_3arm"}
PM_JOINTS = ("arm1_joint1", "arm1_joint2", "arm2_joint1", "arm2_joint2", "antenna_joint")


def _run(name, keys, cols, status="ok", message=""):
    n = len(next(iter(cols.values())))
    data = {"run": [name] * n, "status": [status] * n, "message": [message] * n}
    data.update({k.replace(".", "_"): [v] * n for k, v in keys.items()})   # the dataset's column names
    data.update(cols)
    return pd.DataFrame(data)


def _bump(t, t0, width, peak, floor):
    """A capture-like error: floor before t0, a bump of ``peak`` after it, decaying to ~0 at the end."""
    e = np.full_like(t, floor)
    after = t >= t0
    x = (t[after] - t0) / width
    e[after] = floor + peak * x * np.exp(1.0 - x)
    e[-1] = floor * 1e-3
    return e


def _pm_capture_run(name, ctrl, seed, level=0.1, err_scale=1.0, **extra_keys):
    mb = ctrl != "tj"
    peak = (1e-4 if mb else 4e-3) * err_scale
    e1 = _bump(T, T_CAP, 1.0, peak, 1e-7 if mb else 4e-6)
    thrust = np.where(T < 5.0, 20.0, np.where(T < 12.0, 0.0, -4.0))
    cols = {"t": T, "phase": np.where(T < T_CAP, "chase", "capture"), "ee_pos_err_arm1_ee": e1,
            "ee_pos_err_arm2_ee": 0.8 * e1, "u_f_x": thrust, "u_f_y": 0.5 * thrust,
            "u_n_z": np.where((T > 11.0) & (T < 15.0), 0.5, 0.1), "sc_att_err": 1e-5 * np.ones_like(T)}
    for j in PM_JOINTS:
        cols[f"u_{j}"] = np.full_like(T, 0.5 if mb else 0.8) * np.sin(T)
        cols[f"q_{j}"] = np.full_like(T, 0.7) + np.where(T < T_CAP, 1e-8, 0.1) * np.sin(T)   # held in the chase
    keys = {**PM_KEYS, "uncertainty.level": level, "uncertainty.seed": seed, "controller.name": ctrl, **extra_keys}
    return _run(name, keys, cols)


def _baseline():
    runs = []
    for seed in range(20):
        for ctrl in ("mb1", "tj"):
            runs.append(_pm_capture_run(f"pm/{ctrl}/{seed}", ctrl, seed))
    for seed in range(10):   # the claims of Fig. 5-7 judge >= 10 seeds
        mb2 = _pm_capture_run(f"pm/mb2/{seed}", "mb2", seed)
        mb2["ee_pos_err_arm1_ee"] *= 1.0 + 1e-6   # its own law: close, not identical
        runs.append(mb2)
    for ctrl, scale in (("mb1", 0.1), ("tj", 1.0)):          # Monte-Carlo levels 0 and 0.2
        runs.append(_pm_capture_run(f"pm/{ctrl}/l0", ctrl, 0, level=0.0, err_scale=scale))
    runs.append(_pm_capture_run("pm/mb1/l2", "mb1", 0, level=0.2, err_scale=30.0))
    runs.append(_pm_capture_run("pm/tj/l2", "tj", 0, level=0.2))
    for seed in range(10):
        fig5 = _pm_capture_run(f"pm/fig5/{seed}", "mb1", seed, **{"planner.grasp_misalignment_deg": 5.0})
        fig5["u_n_z"] *= 2.0
        runs.append(fig5)
        fig6 = _pm_capture_run(f"pm/fig6/{seed}", "mb1", seed, **{"planner.decel_ratio": 1.0})
        fig6["u_f_x"] = np.where(T < 5.0, 20.0, np.where(T < 12.0, 0.0, -20.0))
        fig6["u_n_z"] *= 2.0
        fig6["ee_pos_err_arm1_ee"] *= 2.0
        fig6["ee_pos_err_arm2_ee"] *= 2.0
        runs.append(fig6)
    # Fig. 2: MB1 stops at S0 at 4.74 s with its error grown, MB2 tracks to 105 deg
    t1 = T[T <= 4.74]
    sing = {"scenario.name": "pm_3d_singularity", "robot.name": "pm_spatial_2arm", "sim.control_rate": 100.0,
            "uncertainty.level": 0.0}
    runs.append(_run("sing/mb1", {**sing, "controller.name": "mb1"},
                     {"t": t1, "phase": ["slew"] * len(t1), "sc_att_err": 1e-5 * np.exp(t1),
                      "beta": np.radians(75 + 30 * t1 / 9.5), "S0_cond": 1.0 / np.abs(np.cos(np.radians(
                          75 + 30 * t1 / 9.5)))}, status="failed",
                     message="t = 4.740 s: MB1: S0(delta) of Eq. (15) is singular at beta = 90.000000 deg"))
    t2 = T[T <= 12.0]
    runs.append(_run("sing/mb2", {**sing, "controller.name": "mb2"},
                     {"t": t2, "phase": ["slew"] * len(t2), "sc_att_err": 1e-5 * np.ones_like(t2),
                      "beta": np.radians(75 + 30 * np.minimum(t2, 9.5) / 9.5), "S0_cond": np.ones_like(t2)}))
    # Fig. 2's remedy: MB1 switching Euler-angle sets (stiff gains, 20 Hz, 10 %) tracks to 105 deg
    runs.append(_run("sing/mb1_switch", {**sing, "controller.name": "mb1_switch", "sim.control_rate": 20.0,
                                         "uncertainty.level": 0.1},
                     {"t": t2, "phase": ["slew"] * len(t2), "sc_att_err": 2e-5 * np.ones_like(t2),
                      "beta": np.radians(75 + 30 * np.minimum(t2, 9.5) / 9.5), "S0_cond": np.ones_like(t2),
                      "u_cmd_peak_ratio": 0.1 * np.ones_like(t2), "saturated_steps": np.zeros_like(t2)}))
    # §III.1: the state estimated from the controller's model drifts; mixed recovers by the end
    est = _pm_capture_run("pm/mb1_estimated/0", "mb1_estimated", 0, err_scale=1000.0)
    est.loc[est.index[-1], "ee_pos_err_arm1_ee"] = 5e-4
    runs.append(est)
    mixed = _pm_capture_run("pm/mb1_mixed/0", "mb1_mixed", 0, err_scale=1000.0)
    mixed.loc[mixed.index[-1], "ee_pos_err_arm1_ee"] = 1e-6
    runs.append(mixed)
    # pm_spatial_capture
    sp = {"scenario.name": "pm_spatial_capture", "robot.name": "pm_spatial_2arm"}
    for ctrl, level, peak, seeds in (("mb1", 0.0, 5e-5, 1), ("mb2", 0.0, 5e-5, 1), ("mb1", 0.1, 1e-4, 10),
                                     ("tj", 0.1, 4e-3, 10)):
        e = _bump(T, T_CAP, 1.0, peak, 1e-8)
        for seed in range(seeds):
            runs.append(_run(f"sp/{ctrl}/{level}/{seed}", {**sp, "controller.name": ctrl, "uncertainty.level": level,
                                                           "uncertainty.seed": seed},
                             {"t": T, "phase": np.where(T < T_CAP, "chase", "capture"), "ee_pos_err_arm1_ee": e,
                              "ee_pos_err_arm2_ee": e}))
    # pm_spatial_6dof_capture: hands' position and orientation (MB1, MB2 exact; TJ reported)
    sp6 = {"scenario.name": "pm_spatial_6dof_capture", "robot.name": "pm_spatial_6dof", "uncertainty.level": 0.0}
    for ctrl, peak in (("mb1", 5e-5), ("mb2", 5e-5), ("tj", 2e-2)):
        e = _bump(T, T_CAP, 1.0, peak, 1e-8)
        runs.append(_run(f"sp6/{ctrl}", {**sp6, "controller.name": ctrl},
                         {"t": T, "phase": np.where(T < T_CAP, "chase", "capture"),
                          **{f"ee_pos_err_{h}": e for h in ("arm1_ee", "arm2_ee")},
                          **{f"ee_att_err_{h}": 2 * e for h in ("arm1_ee", "arm2_ee")}}))
    # U&Y
    uy = {"robot.name": "uy_3dof"}
    ramp = np.minimum(T / 10.0, 1.0)
    w = np.gradient(ramp, T)
    deploy = {"t": T, "phase": ["joints"] * len(T), "base_rotation": 0.5 * ramp,
              "p_x": np.zeros_like(T), "p_y": np.zeros_like(T), "p_z": np.zeros_like(T),
              "L_x": np.zeros_like(T), "L_y": np.zeros_like(T), "L_z": 1e-14 * np.ones_like(T),
              "base_x": 0.01 * ramp, "base_y": np.zeros_like(T), "base_z": np.zeros_like(T),
              "v_omega0_x": np.zeros_like(T), "v_omega0_y": np.zeros_like(T), "v_omega0_z": 0.5 * w}
    runs.append(_run("uy/deploy", {**uy, "scenario.name": "uy_deploy"}, deploy))
    cyc = {"t": T, "phase": ["joints"] * len(T), "base_rotation": 0.02 * ramp,
           **{f"q_joint{k}": np.sin(np.pi * T / 20.0) ** 2 for k in (1, 2, 3)}}
    runs.append(_run("uy/cyclic", {**uy, "scenario.name": "uy_cyclic"}, cyc))
    line = {"t": T, "phase": ["line"] * len(T), "ee_pos_err_hand": 1e-12 * np.ones_like(T),
            "base_rotation": 0.05 * ramp, "base_x": 0.02 * ramp, "base_y": np.zeros_like(T), "base_z": np.zeros_like(T)}
    runs.append(_run("uy/line", {**uy, "scenario.name": "uy_capture"}, line))
    lc = np.stack([10 * np.sin(np.pi * T / 20.0), 5 * np.sin(np.pi * T / 20.0), 20 * np.sin(np.pi * T / 20.0)])
    c1 = {"t": T, "phase": ["line"] * len(T), "ee_pos_err_hand": 1e-12 * np.ones_like(T),
          "base_rotation": np.zeros_like(T), **{f"lc_{a}": lc[k] for k, a in enumerate("xyz")},
          **{f"L_{a}": -lc[k] for k, a in enumerate("xyz")}}
    runs.append(_run("uy/c1", {**uy, "scenario.name": "uy_capture_3axis"}, c1))
    c2 = {"t": T, "phase": ["line"] * len(T), "base_gamma": 0.05 * ramp, "base_alpha": np.zeros_like(T),
          "base_beta": np.zeros_like(T), "lc_x": lc[0], "lc_y": lc[1], "lc_z": np.zeros_like(T),
          "L_x": -lc[0], "L_y": -lc[1], "L_z": np.zeros_like(T)}
    runs.append(_run("uy/c2", {**uy, "scenario.name": "uy_capture_2axis"}, c2))
    df = pd.concat(runs, ignore_index=True)
    ops = []
    for fam, Ns in (("planar", (5, 7, 9, 11, 13)), ("spatial", (9, 12, 15))):
        for N in Ns:
            ops.append({"N": N, "family": fam, "arms": 0, "table_tj_mul": 3 * N ** 2, "table_tj_add": 3 * N ** 2 - 2 * N,
                        "table_mb1_mul": 2 * N ** 3 + 7 * N ** 2, "table_mb1_add": 2 * N ** 3 + 5 * N ** 2 - 4 * N,
                        "law_tj_mul": 2 * N ** 2 + 2 * N, "law_tj_add": 2 * N ** 2, "law_mb1_mul": 2 * N ** 3 + 5 * N ** 2,
                        "law_mb1_add": 2 * N ** 3 + 4 * N ** 2, "law_mb1_eq23_mul": 2 * N ** 3,
                        "law_mb1_eq23_add": 2 * N ** 3, "step_tj_mul": 3 * N ** 2 + 20 * N, "step_tj_add": 3 * N ** 2,
                        "step_tj_other": 0, "step_mb1_mul": 4 * N ** 3, "step_mb1_add": 4 * N ** 3,
                        "step_mb1_other": 0})
    extras = {"table1": {"rows": [{"N": 5, "tj_us": 1.0, "mb1_us": 2.0}], "operations": ops},
              "jstar_convergence": {"robot": "uy_3dof", "scales": [1.0, 10.0, 100.0, 1000.0],
                                    "gaps": [0.4 / s for s in (1.0, 10.0, 100.0, 1000.0)]}}
    return df, extras


@pytest.fixture(scope="module")
def baseline():
    return _baseline()


def _rows(df, **keys):
    m = np.ones(len(df), bool)
    for k, v in keys.items():
        m &= (df[k.replace("__", "_")] == v).to_numpy()
    return m


def _scale(col, factor, **keys):
    def f(df, extras):
        df.loc[_rows(df, **keys), col] *= factor
    return f


def _set(col, value, **keys):
    def f(df, extras):
        df.loc[_rows(df, **keys), col] = value
    return f


def _each_run(doctor, **keys):
    """``doctor(run=name)`` applied to every run matching ``keys``: a claim judged on the median over
    seeds must see the violation in every seed (one doctored seed barely moves a median)."""
    def f(df, extras):
        for name in sorted(df.loc[_rows(df, **keys), "run"].unique()):
            doctor(run=name)(df, extras)
    return f


_PM_TJ10 = dict(scenario__name="pm_capture", controller__name="tj", uncertainty__level=0.1,
                planner__decel_ratio=0.2, planner__grasp_misalignment_deg=0.0)
_PM_MB1_10 = {**_PM_TJ10, "controller__name": "mb1"}
_FIG5 = dict(planner__grasp_misalignment_deg=5.0)
_FIG6 = dict(planner__decel_ratio=1.0)
_SP_TJ = dict(scenario__name="pm_spatial_capture", controller__name="tj")


def _drop_seeds(df):
    drop = (_rows(df, scenario__name="pm_capture", controller__name="mb1") & (df["uncertainty_seed"] >= 5)
            & (df["uncertainty_level"] == 0.1))
    return df[~drop]


def _mb2_is_mb1(df, extras):   # one seed is enough: the rule asks MB2 to differ in every seed
    mb1 = df.loc[_rows(df, run="pm/mb1/3"), "ee_pos_err_arm1_ee"].to_numpy()
    df.loc[_rows(df, run="pm/mb2/3"), "ee_pos_err_arm1_ee"] = mb1


def _mb1_sing_ok(df, extras):
    m = _rows(df, run="sing/mb1")
    df.loc[m, "status"] = "ok"
    df.loc[m, "message"] = ""


def _no_error_growth(df, extras):
    m = _rows(df, run="sing/mb1")
    df.loc[m, "sc_att_err"] = 1e-5


def _l_drift(df, extras):
    m = _rows(df, run="uy/deploy")
    df.loc[m, "L_z"] = 1e-3 * T


def _c1_unbalanced(df, extras):
    m = _rows(df, run="uy/c1")
    df.loc[m, "L_z"] *= 0.5


def _jstar_slow(df, extras):
    extras["jstar_convergence"]["gaps"] = [0.4 / np.sqrt(s) for s in (1.0, 10.0, 100.0, 1000.0)]


def _set_where(col, value, when, **keys):
    """``col`` = value on the rows of ``keys`` where ``when(t)`` (a time window of the run)."""
    def f(df, extras):
        m = _rows(df, **keys) & when(df["t"].to_numpy())
        df.loc[m, col] = value
    return f


def _at_sample(col, value, index, **keys):
    """``col`` = value at one sample (``index`` into the run's rows) of the run of ``keys``."""
    def f(df, extras):
        df.loc[df.index[_rows(df, **keys)][index], col] = value
    return f


def _all(*doctorings):
    def f(df, extras):
        for d in doctorings:
            d(df, extras)
    return f


def _scaled_after(col, factor, t0, **keys):
    def f(df, extras):
        m = _rows(df, **keys) & (df["t"].to_numpy() >= t0)
        df.loc[m, col] *= factor
    return f


def _sing_message(text):
    def f(df, extras):
        df.loc[_rows(df, run="sing/mb1"), "message"] = text
    return f


def _ops_planar(key, fn):
    """Operation counts of the planar family only: the rule must hold for every family."""
    def f(df, extras):
        for r in extras["table1"]["operations"]:
            if r["family"] == "planar":
                r[key] = fn(r)
    return f


def _mb2_status(status):
    def f(df, extras):
        df.loc[_rows(df, run="sing/mb2"), "status"] = status
    return f


def _jstar(gaps):
    def f(df, extras):
        extras["jstar_convergence"]["gaps"] = gaps
    return f


def _c1_no_counter_momentum(df, extras):
    m = _rows(df, run="uy/c1")
    for a in "xyz":
        df.loc[m, f"lc_{a}"] = 0.0
        df.loc[m, f"L_{a}"] = 0.0


_PM_MB1 = dict(scenario__name="pm_capture", controller__name="mb1")
_EARLY, _LATE = (lambda t: t < 5.0), (lambda t: t >= 12.0)
_SCALES = (1.0, 10.0, 100.0, 1000.0)

# claim id -> {condition of its rule: a doctoring of the baseline that violates that condition
# and, as far as the data allow, no other}. Each must make the claim not hold: a rule that
# dropped (or widened) any one of its conditions would let that doctoring pass.
CONDITIONS = {
    "pm_fig7_ee_error_ratio": {"median >= 30": _scale("ee_pos_err_arm1_ee", 1.34, **_PM_MB1),
                               "median <= 50": _scale("ee_pos_err_arm1_ee", 0.79, **_PM_MB1)},
    "pm_fig7_mb1_chase_error_small": {"chase/capture <= 0.1": lambda df, ex: df.__setitem__(
        "ee_pos_err_arm1_ee", np.where(_rows(df, **_PM_MB1) & (df["phase"] == "chase").to_numpy(), 1e-4,
                                       df["ee_pos_err_arm1_ee"]))},
    "pm_fig7_thrusters_same": {
        "peak ratio <= 1.25": _each_run(lambda run: _at_sample("u_f_x", 30.0, 40, run=run), **_PM_TJ10),
        "peak ratio >= 0.8": _each_run(lambda run: _all(_set_where("u_f_x", 14.0, _EARLY, run=run),
                                                        _set_where("u_f_y", 7.0, _EARLY, run=run),
                                                        _set_where("u_f_x", -8.0, _LATE, run=run),
                                                        _set_where("u_f_y", -4.0, _LATE, run=run)), **_PM_TJ10),
        "effort ratio <= 1.25": _each_run(lambda run: _all(_set_where("u_f_x", -15.0, _LATE, run=run),
                                                           _set_where("u_f_y", -7.5, _LATE, run=run)), **_PM_TJ10),
        "effort ratio >= 0.8": _each_run(lambda run: _all(_set_where("u_f_x", 0.0, _LATE, run=run),
                                                          _set_where("u_f_y", 0.0, _LATE, run=run)), **_PM_TJ10)},
    "pm_fig7_joint_torques_lower": {"MB1 peak < TJ peak (median)": _scale("u_arm1_joint2", 3.0, **_PM_MB1_10)},
    "pm_fig7_errors_vanish": {"TJ final < 1 % of peak": _at_sample("ee_pos_err_arm1_ee", 1e-3, -1, run="pm/tj/4"),
                              "MB1 final < 1 % of peak": _at_sample("ee_pos_err_arm1_ee", 1e-5, -1, run="pm/mb1/4")},
    "pm_mb1_mb2_identical": {"differ by more than 0": _mb2_is_mb1,
                             "differ by at most 1 %": _scale("ee_pos_err_arm1_ee", 1.015, run="pm/mb2/7")},
    "pm_fig5_symmetric_grasp": {"ratio >= 0.375": _scale("u_n_z", 1.45, **_FIG5),
                                "ratio <= 0.625": _scale("u_n_z", 0.77, **_FIG5)},
    "pm_fig6_lower_thrust": {"0.2 a1 below a1": _set("u_f_x", 1.0, **_FIG6)},
    "pm_fig6_lower_torque": {"0.2 a1 below a1": _scale("u_n_z", 0.1, **_FIG6)},
    "pm_fig6_less_ee_error": {"ratio >= 0.375": _scale("ee_pos_err_arm1_ee", 1.45, **_FIG6),
                              "ratio <= 0.625": _scale("ee_pos_err_arm1_ee", 0.77, **_FIG6)},
    "pm_fig2_singularity": {
        "MB1 failed or diverged": lambda df, ex: df.loc.__setitem__((_rows(df, run="sing/mb1"), "status"), "error"),
        "MB1 ok is not failing": _mb1_sing_ok,
        "MB1 message names S0": _sing_message("t = 4.740 s: MB1: output Jacobian J_q_hat is singular (Eq. 21)"),
        "MB1 stops no earlier than 4.5 s": _sing_message("t = 4.400 s: MB1: S0(delta) of Eq. (15) is singular"),
        "MB1 stops no later than 5.0 s": _sing_message("t = 5.100 s: MB1: S0(delta) of Eq. (15) is singular"),
        "MB2 ok": _mb2_status("missed"),
        "MB2 attitude error <= 0.1 deg": _at_sample("sc_att_err", np.radians(0.2), 100, run="sing/mb2"),
        "MB2 beta past 90 deg at the end": _at_sample("beta", np.radians(89.0), -1, run="sing/mb2")},
    "pm_fig2_error_grows": {"growth >= 2": _no_error_growth},
    "pm_fig2_euler_switching": {
        "ends ok": lambda df, ex: df.loc.__setitem__((_rows(df, run="sing/mb1_switch"), "status"), "missed"),
        "error <= 0.1 deg before the crossing": _set_where("sc_att_err", np.radians(0.2), lambda t: (t > 4.3) & (t < 4.7),
                                                          run="sing/mb1_switch"),
        "error <= 0.1 deg after the crossing": _at_sample("sc_att_err", np.radians(0.2), 120, run="sing/mb1_switch"),
        "beta past 90 deg at the end": _at_sample("beta", np.radians(89.0), -1, run="sing/mb1_switch"),
        "nothing non-finite": _at_sample("u_cmd_peak_ratio", np.inf, 95, run="sing/mb1_switch")},
    "pm_measurement_strategies": {
        "estimated >= 10x inertial": _set_where("ee_pos_err_arm1_ee", 5e-4, lambda t: t < 19.9,
                                                run="pm/mb1_estimated/0"),   # 5x the inertial peak
        "mixed final <= 1/10 estimated final": _at_sample("ee_pos_err_arm1_ee", 1e-4, -1, run="pm/mb1_mixed/0")},
    "pm_table1_cost_growth": {
        "TJ law multiplications exponent within 0.2": _ops_planar("law_tj_mul", lambda r: r["N"] ** 3),
        "MB1 law multiplications exponent within 0.2": _ops_planar("law_mb1_mul", lambda r: 20 * r["N"] ** 2),
        "TJ law additions exponent within 0.2": _ops_planar("law_tj_add", lambda r: r["N"] ** 3),
        "MB1 law additions exponent within 0.2": _ops_planar("law_mb1_add", lambda r: 20 * r["N"] ** 2),
        # Table I's exponent kept (N^2.7), but below TJ's law at every N
        "MB1 law costlier than TJ's": _ops_planar("law_mb1_mul", lambda r: 0.3 * r["N"] ** 2.7)},
    "pm_table1_tj_cheaper": {
        "step multiplications MB1 / TJ >= 2": _ops_planar("step_mb1_mul", lambda r: r["step_tj_mul"] * (1 + r["N"] / 20)),
        "step additions MB1 / TJ >= 2": _ops_planar("step_mb1_add", lambda r: r["step_tj_add"] * (1 + r["N"] / 20)),
        "step multiplications ratio grows with N": _ops_planar("step_mb1_mul", lambda r: 3 * r["step_tj_mul"]),
        "step additions ratio grows with N": _ops_planar("step_mb1_add", lambda r: 3 * r["step_tj_add"])},
    "pm_mc_model_error": {
        "increases with every level": _scale("ee_pos_err_arm1_ee", 50.0, uncertainty__level=0.1, **_PM_MB1),
        "at least 2x exact at the largest level": _all(_scale("ee_pos_err_arm1_ee", 8.0, run="pm/mb1/l0"),
                                                       _scale("ee_pos_err_arm1_ee", 0.05, run="pm/mb1/l2"))},
    "pm_tj_comparable_under_uncertainty": {"TJ <= 2x MB1": _scale("ee_pos_err_arm1_ee", 0.05, run="pm/mb1/l2")},
    "pm_spatial_exact_tracking": {f"{c} {arm} <= 0.1 mm": _scale(f"ee_pos_err_{arm}_ee", 10.0, run=f"sp/{c}/0.0/0")
                                  for c in ("mb1", "mb2") for arm in ("arm1", "arm2")},
    "pm_spatial_tj_vs_mb1": {"ratio >= 30": _scale("ee_pos_err_arm1_ee", 0.74, **_SP_TJ),
                             "ratio <= 50": _scale("ee_pos_err_arm1_ee", 1.26, **_SP_TJ)},
    "pm_spatial_6dof_exact_tracking": {
        **{f"{c} {h} position <= 0.1 mm": _scale(f"ee_pos_err_{h}", 3.0, run=f"sp6/{c}")
           for c in ("mb1", "mb2") for h in ("arm1_ee", "arm2_ee")},
        **{f"{c} {h} orientation <= 1 mrad": _scale(f"ee_att_err_{h}", 11.0, run=f"sp6/{c}")
           for c in ("mb1", "mb2") for h in ("arm1_ee", "arm2_ee")}},
    "uy_a1_attitude_change": {"rotation >= 1 deg": _scale("base_rotation", 0.01, run="uy/deploy")},
    "uy_a1_momentum_conserved": {"drift <= 1e-9": _l_drift},
    "uy_a2_cyclic_attitude_change": {"net rotation >= 0.1 deg": _scale("base_rotation", 0.01, run="uy/cyclic")},
    "uy_b_line_tracking": {"line error <= 1e-6 m": _set("ee_pos_err_hand", 1e-3, run="uy/line"),
                           "the base moves": _all(_scale("base_rotation", 0.01, run="uy/line"),
                                                  _scale("base_x", 0.01, run="uy/line"))},
    "uy_c1_attitude_held": {"L + L_c <= 1e-9 peak L_c": _c1_unbalanced, "L_c not zero": _c1_no_counter_momentum},
    "uy_c2_roll_free": {"roll > 1e-3 rad": _set("base_gamma", 0.0, run="uy/c2"),
                        "L + L_c <= 1e-9 peak L_c": _scale("L_x", 0.5, run="uy/c2")},
    "uy_c2_less_counter_momentum": {
        "integral C2 < C1": _set("lc_x", 20.0, run="uy/c2"),   # peak |(20, 5, 0)| stays below C1's 22.9
        "peak C2 < C1": _at_sample("lc_x", 30.0, 200, run="uy/c2")},   # one sample: the integral barely moves
    "uy_jstar_fixed_base_limit": {
        "gap falls at every step": _jstar([0.01, 0.04, 0.004, 0.0004]),   # the last three still fall as 1/scale
        "slope >= -1.15": _jstar([0.4 / s ** 1.5 for s in _SCALES]),
        "slope <= -0.85": _jstar_slow},
}
DOCTORINGS = [(cid, cond) for cid, conds in sorted(CONDITIONS.items()) for cond in conds]


def _verdicts(df, extras, ids=None):
    return {c["id"]: c for c in claims(df, extras, ids)}


def test_every_claim_has_its_conditions():
    assert set(CONDITIONS) == {c.id for c in CLAIMS} and all(CONDITIONS.values())


def test_every_claim_holds_on_the_baseline(baseline):
    df, extras = baseline
    cl = _verdicts(df, extras)
    not_holding = {k: (c["note"], c["measured"]) for k, c in cl.items() if c["holds"] is not True}
    assert not not_holding


@pytest.mark.parametrize("claim_id, condition", DOCTORINGS, ids=[f"{c}: {k}" for c, k in DOCTORINGS])
def test_claim_fails_when_any_one_condition_is_violated(baseline, claim_id, condition):
    df, extras = baseline
    df, extras = df.copy(), copy.deepcopy(extras)
    CONDITIONS[claim_id][condition](df, extras)
    c = _verdicts(df, extras, {claim_id})[claim_id]
    assert c["holds"] is False, (condition, c["note"], c["measured"])
    assert c["explanation"], "a claim that does not hold says why"


@pytest.mark.parametrize("factor, holds", [(1.009, True), (1.011, False)])
def test_mb1_mb2_band_is_one_percent(baseline, factor, holds):
    """"Almost identical": MB2's error history within 1 % of MB1's peak, not 1.1 %."""
    df, extras = baseline
    df = df.copy()
    _scale("ee_pos_err_arm1_ee", factor, run="pm/mb2/0")(df, extras)
    c = _verdicts(df, extras, {"pm_mb1_mb2_identical"})["pm_mb1_mb2_identical"]
    assert c["holds"] is holds, c["measured"]


def test_fig7_needs_twenty_seeds(baseline):
    df, extras = baseline
    c = _verdicts(_drop_seeds(df), extras, {"pm_fig7_ee_error_ratio"})["pm_fig7_ee_error_ratio"]
    assert c["holds"] is None and "need 20" in c["note"]


def test_verdicts_are_deterministic(baseline):
    df, extras = baseline
    a, b = claims(df, extras), claims(df.copy(), copy.deepcopy(extras))
    assert [(c["id"], c["holds"], c["measured"]) for c in a] == [(c["id"], c["holds"], c["measured"]) for c in b]
