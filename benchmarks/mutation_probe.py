"""Mutation probe: does the test suite notice plausible one-line bugs above the model layer?

Each mutant is one textual change (a sign, a dropped term, an off-by-one index, an inverted
comparison, a wrong constant) to one module of freeflyer/control, planning, scenarios,
model/uncertainty or model/rotations; issue 22's set adds results, report (claim rules), control,
scenarios and the model cache's integrity check, each run against its own test files only.  The probe works in a temporary clone with its own
virtual environment (never in the repository's tracked files): for each mutant it patches
the clone, runs the relevant test files with ``pytest -x`` and restores the file.  A mutant
is *caught* when pytest fails.

    python benchmarks/mutation_probe.py --out /tmp/probe_after.json             # all tests
    python benchmarks/mutation_probe.py --without-behaviour --out /tmp/before.json  # tests/test_behaviour_* left out
    python benchmarks/mutation_probe.py --only mb1_bias_sign,tj_kd_sign          # a few mutants
    python benchmarks/mutation_probe.py --set issue22 --out /tmp/after.json       # issue 22's mutants only
    python benchmarks/mutation_probe.py --set issue22 --tests-rev d1ddeaa --out /tmp/before.json  # older tests
    python benchmarks/mutation_probe.py --files tests/test_fmu.py --only mb1_bias_sign  # one file's catch

``--workdir DIR`` keeps (and reuses) the clone and its venv between invocations.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# Test files by area; a mutant runs the files of its area (behaviour files are added unless
# --without-behaviour).  Model-layer files only for rotations, which the model uses too.
UPPER = ["tests/test_capture.py", "tests/test_planning.py", "tests/test_free_floating.py", "tests/test_fmu.py",
         "tests/test_report.py", "tests/test_sweep.py"]
MODEL = ["tests/test_generalized_jacobian.py", "tests/test_dynamics_physics.py", "tests/test_robot_files.py",
         "tests/test_against_pinocchio.py"]

# (id, file, old text, new text, occurrence (1-based) of old text to replace)
MUTANTS = [
    # control/common.py
    ("common_edot_sign", "freeflyer/control/common.py", "return e, ref.y_dot - y_dot", "return e, y_dot - ref.y_dot", 1),
    ("common_no_clip", "freeflyer/control/common.py", "return np.clip(u, -limits, limits), clipped",
     "return u, clipped", 1),
    ("common_clip_count", "freeflyer/control/common.py", "clipped = np.abs(u) > limits",
     "clipped = np.abs(u) > 2 * limits", 1),
    ("common_cm_sign", "freeflyer/control/common.py",
     "q_m[:nt] += (plant.body_cm_positions(q)[0] - model.body_cm_positions(q)[0])[:nt]",
     "q_m[:nt] -= (plant.body_cm_positions(q)[0] - model.body_cm_positions(q)[0])[:nt]", 1),
    ("common_joint_row_index", "freeflyer/control/common.py", "out[k, n_base + i] = 1.0",
     "out[k, n_base + i - 1] = 1.0", 1),
    # control/mb1.py
    ("mb1_no_feedforward", "freeflyer/control/mb1.py",
     "u_aux = self.kp * e + self.kd * e_dot + self.ki * self._integral + ref.y_ddot",
     "u_aux = self.kp * e + self.kd * e_dot + self.ki * self._integral", 1),
    ("mb1_bias_sign", "freeflyer/control/mb1.py", "qd_ddot = np.linalg.solve(J, u_aux - bias)",
     "qd_ddot = np.linalg.solve(J, u_aux + bias)", 1),
    ("mb1_euler_rates_are_body_rates", "freeflyer/control/mb1.py",
     "qd_dot[nt:nt + nr] = np.linalg.solve(S0, v[nt:nt + nr])", "qd_dot[nt:nt + nr] = v[nt:nt + nr]", 1),
    ("mb1_S0_not_transposed", "freeflyer/control/mb1.py", "np.linalg.solve(S0.T, Q_delta[nt:nt + nr])",
     "np.linalg.solve(S0, Q_delta[nt:nt + nr])", 1),
    ("mb1_no_C", "freeflyer/control/mb1.py",
     "Q_delta = m.mass_matrix_euler(qd) @ qd_ddot + m.nonlinear_terms_euler(qd, qd_dot)",
     "Q_delta = m.mass_matrix_euler(qd) @ qd_ddot", 1),
    ("mb1_integral_without_dt", "freeflyer/control/mb1.py", "self._integral += e * dt", "self._integral += e", 1),
    # control/mb2.py
    ("mb2_att_u_sign", "freeflyer/control/mb2.py", "u_aux[att_rows] = u_w", "u_aux[att_rows] = -u_w", 1),
    ("mb2_kv_sign", "freeflyer/control/mb2.py", "- kv * omega_e", "+ kv * omega_e", 1),
    ("mb2_kp_term_sign", "freeflyer/control/mb2.py", "(kp - omega_e @ omega_e / 4.0)",
     "(kp + omega_e @ omega_e / 4.0)", 1),
    ("mb2_no_Re_in_omega_e", "freeflyer/control/mb2.py", "omega_e = omega_B - R_e @ omega_des",
     "omega_e = omega_B - omega_des", 1),
    ("mb2_Re_transposed", "freeflyer/control/mb2.py",
     "R_e = np_quat_to_matrix(quat).T @ np_quat_to_matrix(quat_des)",
     "R_e = np_quat_to_matrix(quat_des).T @ np_quat_to_matrix(quat)", 1),
    ("mb2_eps_error_T_not_transposed", "freeflyer/control/mb2.py", "return T_des.T @ eps - eps_d * n",
     "return T_des @ eps - eps_d * n", 1),
    ("mb2_short_way_inverted", "freeflyer/control/mb2.py", "if n_e < 0:", "if n_e > 0:", 1),
    ("mb2_no_C", "freeflyer/control/mb2.py", "return m.mass_matrix(q) @ v_dot + m.nonlinear_terms(q, v), e",
     "return m.mass_matrix(q) @ v_dot, e", 1),
    ("mb2_bias_sign", "freeflyer/control/mb2.py", "v_dot = np.linalg.solve(J, u_aux - bias)",
     "v_dot = np.linalg.solve(J, u_aux + bias)", 1),
    # control/tj.py
    ("tj_kd_sign", "freeflyer/control/tj.py", "self.kp * e + self.kd * e_dot", "self.kp * e - self.kd * e_dot", 1),
    ("tj_no_S0_map", "freeflyer/control/tj.py", "return self._to_generalized_forces(Q_delta, S0), e",
     "return Q_delta, e", 1),
    # control/free_floating.py
    ("ff_no_drift", "freeflyer/control/free_floating.py", "drift = J_S[rows] @ np.linalg.solve(I_S, L0)",
     "drift = 0.0 * J_S[rows] @ np.linalg.solve(I_S, L0)", 1),
    ("ff_drift_sign", "freeflyer/control/free_floating.py",
     "theta_dot = Jinv @ (np.asarray(P_dot_des) + gain * np.asarray(P_err) - drift)\n    omega",
     "theta_dot = Jinv @ (np.asarray(P_dot_des) + gain * np.asarray(P_err) + drift)\n    omega", 1),
    ("ff_3axis_Lc_without_L0", "freeflyer/control/free_floating.py", "L_c = L0 - I_M @ theta_dot",
     "L_c = -I_M @ theta_dot", 1),
    ("ff_2axis_held_row", "freeflyer/control/free_floating.py", "A[3 + axis, K + 1 + j] = 1.0",
     "A[3 + j, K + 1 + j] = 1.0", 1),
    ("ff_P0_times_mass", "freeflyer/control/free_floating.py",
     "r_cm_dot = np.zeros(3) if P0 is None else np.asarray(P0, float) / robot.total_mass",
     "r_cm_dot = np.zeros(3) if P0 is None else np.asarray(P0, float) * robot.total_mass", 1),
    # scenarios/closed_loop.py
    ("cl_apply_unsaturated", "freeflyer/scenarios/closed_loop.py", "x, h = plant.integrate(x, u, control_dt",
     "x, h = plant.integrate(x, u_cmd, control_dt", 1),
    ("cl_speed_status", "freeflyer/scenarios/closed_loop.py",
     'result.status, result.message = "diverged", f"speed above',
     'result.status, result.message = "failed", f"speed above', 1),
    ("cl_fpe_status", "freeflyer/scenarios/closed_loop.py",
     'except FloatingPointError as exc:\n            result.status, result.message = "diverged"',
     'except FloatingPointError as exc:\n            result.status, result.message = "failed"', 1),
    ("cl_count_last_only", "freeflyer/scenarios/closed_loop.py", "result.saturation_counts[name] += int(c)",
     "result.saturation_counts[name] = int(c)", 1),
    ("cl_model_is_plant", "freeflyer/scenarios/closed_loop.py", "q_m, v_m = state_in_model(plant, model, q, v)",
     "q_m, v_m = q, v", 1),
    # scenarios/capture.py
    ("cap_target_velocity_without_v0", "freeflyer/scenarios/capture.py", "self.v_obj_I = T00 @ (v_rel + v0_B)",
     "self.v_obj_I = T00 @ v_rel", 1),
    ("cap_theta_f_sign", "freeflyer/scenarios/capture.py", "self.theta_f = heading - np.pi / 2",
     "self.theta_f = heading + np.pi / 2", 1),
    ("cap_rotation_ends_at_tf", "freeflyer/scenarios/capture.py",
     "rot_remaining = max(s.rot_time_fraction * s.t_f - t_now, 0.5 * remaining)",
     "rot_remaining = max(s.t_f - t_now, 0.5 * remaining)", 1),
    ("cap_grasp_at_rest", "freeflyer/scenarios/capture.py",
     "self.grasp_tf[arm] + v_obj * (t_end - self.s.t_f),\n                                 v_obj,",
     "self.grasp_tf[arm] + v_obj * (t_end - self.s.t_f),\n                                 0 * v_obj,", 1),
    ("cap_same_grasp_side", "freeflyer/scenarios/capture.py", "zip((1.0, -1.0), s.capture_arms)",
     "zip((1.0, 1.0), s.capture_arms)", 1),
    ("cap_initial_velocity_sign", "freeflyer/scenarios/capture.py", "v0 = np.concatenate([v_sc_I - J[:, 2:] @ w, w])",
     "v0 = np.concatenate([v_sc_I + J[:, 2:] @ w, w])", 1),
    ("cap_replan_tolerance_inverted", "freeflyer/scenarios/capture.py",
     "<= self.s.replan_tolerance or self.segments", ">= self.s.replan_tolerance or self.segments", 1),
    # scenarios/slew.py, maneuver.py, rate_control.py
    ("slew_omega_is_euler_rate", "freeflyer/scenarios/slew.py", "omega = S0 @ dd", "omega = dd", 1),
    ("man_seed_ignored", "freeflyer/scenarios/maneuver.py", 'level, int(cfg["uncertainty"]["seed"])', "level, 0", 1),
    ("rate_line_error_sign", "freeflyer/scenarios/rate_control.py", "P_dot_des, P_des - P, settings.position_gain",
     "P_dot_des, P - P_des, settings.position_gain", 1),
    ("rate_joint_motion_drops_L0", "freeflyer/scenarios/rate_control.py",
     "omega = base_rates_from_joint_rates(robot, q, theta_dot, L0)\n        return free_floating_velocity",
     "omega = base_rates_from_joint_rates(robot, q, theta_dot)\n        return free_floating_velocity", 1),
    # planning/chase.py
    ("plan_vf_without_v0", "freeflyer/planning/chase.py", "vf_B = v_obj0_B + v0_B  # Eq. (41)",
     "vf_B = v_obj0_B  # Eq. (41)", 1),
    ("plan_standoff_sign", "freeflyer/planning/chase.py", "r_B = -standoff * x_obj_tf / dist",
     "r_B = standoff * x_obj_tf / dist", 1),
    ("plan_quintic_scalar_acc", "freeflyer/planning/chase.py",
     "acc = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5]))",
     "acc = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 10 * c[5]))", 2),
    ("plan_parabolic_scalar_decel_vel", "freeflyer/planning/chase.py",
     "return xf - vf * taud - 0.5 * a2 * taud * taud, vf + a2 * taud, -a2",
     "return xf - vf * taud - 0.5 * a2 * taud * taud, vf - a2 * taud, -a2", 1),
    ("plan_chase_scalar_velocity_frame", "freeflyer/planning/chase.py",
     "return self.x0_I + self.T0_0 @ p, self.T0_0 @ v, self.T0_0 @ a",
     "return self.x0_I + self.T0_0 @ p, self.T0_0.T @ v, self.T0_0 @ a", 1),
    ("plan_reach_bisection_inverted", "freeflyer/planning/chase.py", "if inside(dist(mid)):",
     "if not inside(dist(mid)):", 1),
    ("plan_quintic_after_tf_hold", "freeflyer/planning/chase.py",
     "return self.pf + self.vf * (t - self.tf), self.vf.copy()", "return self.pf, self.vf.copy()", 1),
    # model/uncertainty.py
    ("unc_inertia_unperturbed", "freeflyer/model/uncertainty.py",
     "inertia_factors = rng.uniform(1 - level, 1 + level, n)", "inertia_factors = np.ones(n)", 1),
    ("unc_unseeded", "freeflyer/model/uncertainty.py", "rng = np.random.default_rng(seed)",
     "rng = np.random.default_rng()", 1),
    ("unc_range_too_wide", "freeflyer/model/uncertainty.py", "mass_factors = rng.uniform(1 - level, 1 + level, n)",
     "mass_factors = rng.uniform(1 - level, 1 + 2 * level, n)", 1),
    # model/rotations.py (numeric helpers only: the symbolic ones are compiled into the cached model)
    ("rot_quat_branch_x_sign", "freeflyer/model/rotations.py", "(R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]",
     "(R[0, 2] + R[2, 0]) / s, (R[1, 2] - R[2, 1]) / s]", 1),
    ("rot_quat_branch_z_index", "freeflyer/model/rotations.py",
     "q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s]",
     "q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[0, 1] - R[1, 0]) / s]", 1),
    ("rot_euler_alpha_index", "freeflyer/model/rotations.py", "alpha = np.arctan2(R[2, 1], R[2, 2])",
     "alpha = np.arctan2(R[1, 2], R[2, 2])", 1),
    ("rot_axis_sin_sign", "freeflyer/model/rotations.py", "return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K",
     "return np.eye(3) - np.sin(angle) * K + (1 - np.cos(angle)) * K @ K", 1),
]

# Issue 22: records, report, control, scenarios and model-cache mutants, each run only against
# the test files that can see it (the 6th field: pytest arguments), not the whole upper suite.
_CLAIMS_FILE = ["tests/test_claims.py"]
_RECORDS = ["tests/test_records_io.py", "tests/test_behaviour_results.py"]
_REPORT_DATA = ["tests/test_report_data.py", *_CLAIMS_FILE]
_CLAIMS = ["tests/test_claims.py::test_claim_fails_when_any_one_condition_is_violated",
           "tests/test_claims.py::test_mb1_mb2_band_is_one_percent"]
_CONTROL = ["tests/test_control_laws.py", "tests/test_behaviour_control.py"]
_SCENARIOS = ["tests/test_run_length.py"]
_CACHE = ["tests/test_records_io.py", "tests/test_fast_path.py"]
ISSUE22_MUTANTS = [
    # results/writer.py, dataset.py, convert.py
    ("rec_tmp_suffix_parquet", "freeflyer/results/writer.py", 'def __init__(self, dest, suffix: str = ".tmp"):',
     'def __init__(self, dest, suffix: str = ".parquet"):', 1, _RECORDS),
    ("rec_tmp_name_visible", "freeflyer/results/writer.py", 'prefix=f".{self.dest.name}-"',
     'prefix=f"{self.dest.name}-"', 1, _RECORDS),
    ("rec_cache_key_without_ctime", "freeflyer/results/dataset.py",
     "st.st_mtime_ns, st.st_size, st.st_ino, st.st_ctime_ns)", "st.st_mtime_ns, st.st_size, st.st_ino, 0)", 1,
     _RECORDS),
    ("rec_convert_drops_overrides", "freeflyer/results/convert.py", "overrides=overrides, config_yaml",
     "overrides=(), config_yaml", 1, _RECORDS),
    ("rec_convert_splits_slash_values", "freeflyer/results/convert.py", 'out[-1] = f"{out[-1]}/{part}"',
     "out.append(part)", 1, _RECORDS),
    # report/data.py
    ("rep_p95_at_0_95", "freeflyer/report/data.py", "np.percentile(vals, 95)", "np.percentile(vals, 0.95)", 1,
     _REPORT_DATA),
    ("rep_representative_run_not_ok", "freeflyer/report/data.py", "name = (ok or with_samples)[0]",
     "name = with_samples[0]", 1, _REPORT_DATA),
    # report/claims.py: one condition of a rule dropped or widened
    ("claim_c2_no_peak_condition", "freeflyer/report/claims.py", "holds = i2 < i1 and p2 < p1", "holds = i2 < i1", 1,
     _CLAIMS),
    ("claim_mb1_mb2_band_10pct", "freeflyer/report/claims.py", "holds = 0.0 < diff and rel <= 0.01",
     "holds = 0.0 < diff and rel <= 0.1", 1, _CLAIMS),
    ("claim_thrusters_no_effort", "freeflyer/report/claims.py",
     'holds = _in(0.8, ratio, 1.25) and _in(0.8, m["effort_ratio"], 1.25)', "holds = _in(0.8, ratio, 1.25)", 1,
     _CLAIMS),
    ("claim_fig2_no_mb2_beta", "freeflyer/report/claims.py",
     'm["mb2_peak_att_err_deg"] <= 0.1 and m["mb2_final_beta_deg"] > 90.0)', 'm["mb2_peak_att_err_deg"] <= 0.1)', 1,
     _CLAIMS),
    ("claim_table1_last_family_only", "freeflyer/report/claims.py",
     'holds &= all(abs(law[c] - table[c]) <= 0.2 for c in ("tj", "mb1"))',
     'holds = all(abs(law[c] - table[c]) <= 0.2 for c in ("tj", "mb1"))', 1, _CLAIMS),
    ("claim_c1_no_scale", "freeflyer/report/claims.py", 'holds = m["relative_imbalance"] <= 1e-9 and scale > 0',
     'holds = m["relative_imbalance"] <= 1e-9', 1, _CLAIMS),
    ("claim_uy_b_no_base_motion", "freeflyer/report/claims.py",
     'holds = m["max_line_error_m"] <= 1e-6 and (m["peak_base_rotation_rad"] > 1e-3 or trans > 1e-3)',
     'holds = m["max_line_error_m"] <= 1e-6', 1, _CLAIMS),
    ("claim_jstar_no_monotone", "freeflyer/report/claims.py",
     "holds = bool(np.all(np.diff(g) < 0)) and _in(-1.15, slope, -0.85)", "holds = _in(-1.15, slope, -0.85)", 1,
     _CLAIMS),
    ("claim_mc_no_factor", "freeflyer/report/claims.py",
     'holds = bool(np.all(np.diff(med) > 0)) and m["factor_largest_over_exact"] >= 2.0',
     "holds = bool(np.all(np.diff(med) > 0))", 1, _CLAIMS),
    ("claim_fig7_ratio_no_upper", "freeflyer/report/claims.py", 'holds = _in(30.0, m["whole_ratio_median"], 50.0)',
     'holds = m["whole_ratio_median"] >= 30.0', 1, _CLAIMS),
    # control
    ("ctl_attitude_error_unwrapped", "freeflyer/control/common.py", "e[ang] = wrap_angle(e[ang])", "e[ang] = e[ang]", 1,
     _CONTROL),
    ("ctl_wrap_to_0_2pi", "freeflyer/control/common.py", "return np.pi - (np.pi - np.asarray(a)) % (2 * np.pi)",
     "return np.asarray(a) % (2 * np.pi)", 1, _CONTROL),
    ("ctl_tj_no_integral", "freeflyer/control/tj.py", "self.kd * e_dot + self.ki * self._integral)",
     "self.kd * e_dot)", 1, _CONTROL),
    ("ctl_mb1_integral_sign", "freeflyer/control/mb1.py", "+ self.ki * self._integral + ref.y_ddot",
     "- self.ki * self._integral + ref.y_ddot", 1, _CONTROL),
    # scenarios
    ("scn_steps_truncated", "freeflyer/scenarios/closed_loop.py",
     "n_steps = max(int(np.ceil(t_final / control_dt - 1e-9)), 0)", "n_steps = int(t_final / control_dt)", 1,
     _SCENARIOS),
    ("scn_steps_rounded", "freeflyer/scenarios/closed_loop.py",
     "n_steps = max(int(np.ceil(t_final / control_dt - 1e-9)), 0)", "n_steps = int(round(t_final / control_dt))", 1,
     _SCENARIOS),
    ("scn_final_state_not_sampled", "freeflyer/scenarios/closed_loop.py", "if k % every == 0 or k == n_steps:",
     "if k % every == 0:", 1, _SCENARIOS),
    ("scn_rate_times_truncated", "freeflyer/scenarios/rate_control.py",
     "n = max(int(np.ceil(t_final / output_dt - 1e-9)), 0)", "n = int(t_final / output_dt)", 1, _SCENARIOS),
    # model/codegen.py cache integrity
    ("cache_hash_first_mib_only", "freeflyer/model/codegen.py",
     'for block in iter(lambda: fh.read(1 << 20), b""):\n            h.update(block)', "h.update(fh.read(1 << 20))", 1,
     _CACHE),
    ("cache_hash_not_checked", "freeflyer/model/codegen.py", 'elif _sha256(path) != meta["sha256"]:', "elif False:", 1,
     _CACHE),
]


def _files_for(path: str, with_behaviour: bool, tests_dir: Path, behaviour_only: bool = False) -> list[str]:
    files = [] if behaviour_only else list(UPPER)
    if path.endswith("rotations.py") and not behaviour_only:
        files += MODEL
    if with_behaviour:
        files = sorted(str(p.relative_to(tests_dir.parent)) for p in tests_dir.glob("test_behaviour_*.py")) + files
    return files


def _prepare(workdir: Path) -> Path:
    """A clone of the repository's working tree (tracked and untracked source) with its own venv."""
    clone = workdir / "repo"
    if not clone.exists():
        subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
    for sub in ("freeflyer", "tests", "pipelines", "fmu", "conf", "hydra_plugins"):
        src = REPO / sub
        if src.exists():
            shutil.rmtree(clone / sub, ignore_errors=True)
            shutil.copytree(src, clone / sub, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    py = clone / ".venv" / "bin" / "python"
    if not py.exists():
        subprocess.run([sys.executable, "-m", "venv", str(clone / ".venv")], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "-e", f"{clone}[test]"], check=True)
    out = subprocess.run([str(py), "-c", "import freeflyer, freeflyer.pipelines; print(freeflyer.__file__)"],
                         capture_output=True, text=True, cwd=clone, check=True).stdout.strip()
    if not out.startswith(str(clone)):
        raise SystemExit(f"the probe's venv imports freeflyer from {out}, not from the clone {clone}")
    return clone


def _checkout_tests(clone: Path, rev: str) -> None:
    """Replace the clone's tests/ by those of revision ``rev`` of the repository."""
    shutil.rmtree(clone / "tests")
    archive = subprocess.run(["git", "archive", rev, "tests"], cwd=REPO, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(clone)], input=archive, check=True)


def _run_tests(clone: Path, files: list[str], timeout: float, env: dict) -> tuple[bool, str, float]:
    t0 = time.perf_counter()
    try:
        proc = subprocess.run([str(clone / ".venv" / "bin" / "python"), "-m", "pytest", "-x", "-q",
                               "-p", "no:cacheprovider", *files], capture_output=True, text=True, cwd=clone,
                              timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return False, "timeout", time.perf_counter() - t0
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("FAILED") or ln.startswith("ERROR")]
    return proc.returncode == 0, (lines[0] if lines else proc.stdout.strip().splitlines()[-1]), time.perf_counter() - t0


def _load_results(path) -> list[dict]:
    """Results of one probe run: its --out JSON, or the lines it printed (a run cut short)."""
    text = Path(path).read_text()
    if path.endswith(".json"):
        return json.loads(text)["results"]
    out = []
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[1] in ("caught", "missed", "timeout"):
            out.append({"id": parts[0], "status": parts[1]})
    return out


def _union(paths) -> int:
    """Combine probe results (e.g. the existing suite and the behaviour files, run separately)."""
    runs = [_load_results(p) for p in paths]
    status: dict[str, list[str]] = {}
    for run in runs:
        for r in run:
            status.setdefault(r["id"], []).append(r["status"])
    applied = {k: v for k, v in status.items() if "not-applicable" not in v}
    caught = [k for k, v in applied.items() if "caught" in v or "timeout" in v]
    missed = sorted(set(applied) - set(caught))
    print(f"union of {len(paths)} runs: caught {len(caught)} / {len(applied)}; missed: {', '.join(missed) or 'none'}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--without-behaviour", action="store_true", help="leave tests/test_behaviour_*.py out")
    ap.add_argument("--behaviour-only", action="store_true",
                    help="run only tests/test_behaviour_*.py: with a --without-behaviour run of the same mutants, "
                         "the whole suite catches a mutant iff either run does")
    ap.add_argument("--only", default="", help="comma-separated mutant ids")
    ap.add_argument("--workdir", default=None, help="keep the clone and venv here (reused)")
    ap.add_argument("--timeout", type=float, default=900.0, help="s per mutant")
    ap.add_argument("--out", default=None, help="write the results as JSON here")
    ap.add_argument("--union", nargs="+", default=None, metavar="JSON",
                    help="only combine earlier runs (--out JSON files or printed logs): a mutant is caught "
                         "if any run caught it")
    ap.add_argument("--skip-baseline", action="store_true", help="do not check that the unmutated clone passes")
    ap.add_argument("--set", choices=("all", "original", "issue22"), default="all",
                    help="which mutants: the original set, issue 22's (each with its own test files), or both")
    ap.add_argument("--files", default="", metavar="FILES",
                    help="comma-separated test files (or node ids) to run every chosen mutant against instead "
                         "of its area's files: what one test file catches on its own, before and after an edit")
    ap.add_argument("--tests-rev", default=None, metavar="REV",
                    help="run the tests of git revision REV (e.g. the commit before new tests, for a 'before' "
                         "score); per-mutant test files it does not have are left out, node ids cut to files")
    args = ap.parse_args(argv)
    if args.union:
        return _union(args.union)
    workdir = Path(args.workdir) if args.workdir else Path(tempfile.mkdtemp(prefix="ff_mutation_"))
    workdir.mkdir(parents=True, exist_ok=True)
    clone = _prepare(workdir)
    env = dict(os.environ)
    env.setdefault("FREEFLYER_CACHE_DIR", str(workdir / "ffcache"))
    with_behaviour = not args.without_behaviour
    if args.tests_rev:
        _checkout_tests(clone, args.tests_rev)
    pool = {"all": MUTANTS + ISSUE22_MUTANTS, "original": MUTANTS, "issue22": ISSUE22_MUTANTS}[args.set]
    chosen = [m for m in pool if not args.only or m[0] in args.only.split(",")]

    def files_of(m):
        if args.files:
            return [f for f in args.files.split(",") if (clone / f.split("::")[0]).exists()]
        if len(m) > 5:   # the mutant's own test files (those the test revision has; node ids cut to files there)
            files = [f.split("::")[0] if args.tests_rev else f for f in m[5]]
            return list(dict.fromkeys(f for f in files if (clone / f.split("::")[0]).exists()))
        return _files_for(m[1], with_behaviour, clone / "tests", args.behaviour_only)

    if not args.skip_baseline:
        files = sorted({f for m in chosen for f in files_of(m)})
        ok, msg, dt = _run_tests(clone, files, args.timeout * 2, env)
        print(f"baseline (unmutated): {'pass' if ok else 'FAIL ' + msg} in {dt:.0f} s", flush=True)
        if not ok:
            return 2
    results = []
    for mutant in chosen:
        mid, rel, old, new, nth = mutant[:5]
        path = clone / rel
        original = path.read_text()
        parts = original.split(old)
        if len(parts) - 1 < nth:
            results.append({"id": mid, "file": rel, "status": "not-applicable", "detail": "text not found"})
            print(f"{mid:40s} NOT APPLICABLE (text not found)", flush=True)
            continue
        mutated = old.join(parts[:nth]) + new + old.join(parts[nth:])
        try:
            path.write_text(mutated)
            files = files_of(mutant)
            if not files:
                passed, detail, dt = True, "no test file", 0.0
            else:
                passed, detail, dt = _run_tests(clone, files, args.timeout, env)
        finally:
            path.write_text(original)
        # a mutant that hangs the suite is noticed too, but is listed apart
        status = "missed" if passed else ("timeout" if detail == "timeout" else "caught")
        results.append({"id": mid, "file": rel, "status": status, "detail": detail, "seconds": round(dt, 1)})
        print(f"{mid:40s} {status:7s} {dt:6.1f} s  {detail[:110]}", flush=True)
    applied = [r for r in results if r["status"] != "not-applicable"]
    caught = sum(r["status"] in ("caught", "timeout") for r in applied)
    print(f"caught {caught} / {len(applied)} mutants "
          f"({'without' if args.without_behaviour else 'with'} tests/test_behaviour_*.py)")
    if args.out:
        Path(args.out).write_text(json.dumps({"with_behaviour": with_behaviour, "caught": caught,
                                              "applied": len(applied), "results": results}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
