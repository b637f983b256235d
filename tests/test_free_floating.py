"""Umetani & Yoshida (§III-IV): free-floating motion from joint rates, RMRC with J*,
3-axis and 2-axis attitude control by counter momentum; simulations A1, A2, B, C1, C2."""
import numpy as np
import pytest

from freeflyer.control.free_floating import computed_joint_torques, jstar_fixed_base_gap
from freeflyer.scenarios.maneuver import run_maneuver
from freeflyer.scenarios.rate_control import JointMotion, run_joint_motion, simulate_dynamic_joint_motion
from run_config import CONF, compose_run



_cfg = compose_run


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name in ("uy_deploy", "uy_cyclic", "uy_capture", "uy_capture_3axis", "uy_capture_2axis"):
        frame, info = run_maneuver(_cfg([f"scenario={name}"]))
        assert info["status"] == "ok", info["message"]
        out[name] = frame
    return out


def _internal_momentum_scale(uy_robot, frame):
    """Largest angular momentum the joints exchange with the base: |I_M theta_dot|."""
    scale = 0.0
    for _, row in frame.iterrows():
        q = row[[f"q_{n}" for n in uy_robot.coordinate_names]].to_numpy(float)
        theta_dot = row[[f"v_{n}" for n in uy_robot.joint_names]].to_numpy(float)
        scale = max(scale, np.linalg.norm(uy_robot.inertia_matrices(q)[1] @ theta_dot))
    return scale


def test_A1_deploy_momentum_conserved_and_base_reacts(runs, uy_robot):
    f = runs["uy_deploy"]
    L = f[["L_x", "L_y", "L_z"]].to_numpy()
    p = f[["p_x", "p_y", "p_z"]].to_numpy()
    scale = _internal_momentum_scale(uy_robot, f)
    assert scale > 10.0
    assert np.abs(L - L[0]).max() <= 1e-9 * scale  # 1e-9 relative: DOP853 at rtol 1e-12
    assert np.abs(p - p[0]).max() <= 1e-12
    # "the reaction disturbance, especially on satellite attitude, is too serious to be neglected"
    assert np.degrees(f.base_rotation.iloc[-1]) > 10.0
    # in-plane arm motion: the base turns about z (roll) only
    assert np.degrees(np.abs(f.base_alpha).max()) < 1e-6 and np.degrees(np.abs(f.base_beta).max()) < 1e-6
    joints = f[["q_joint1", "q_joint2", "q_joint3"]].iloc[-1].to_numpy()
    np.testing.assert_allclose(joints, 0.0, atol=1e-9)


def test_A2_cyclic_motion_changes_attitude(runs):
    f = runs["uy_cyclic"]
    start = f[["q_joint1", "q_joint2", "q_joint3"]].iloc[0].to_numpy()
    end = f[["q_joint1", "q_joint2", "q_joint3"]].iloc[-1].to_numpy()
    assert np.abs(end - start).max() <= 1e-9
    assert np.degrees(f.base_rotation.iloc[-1]) > 0.5  # the non-holonomic effect


def test_kinematic_model_equals_dynamic_plant(uy_robot):
    """The rate-level model (Eq. 19) and the dynamic plant driven by the joint torques that
    realise the same joint motion give the same base motion."""
    motion = JointMotion((np.radians([0.0, -135.0, -90.0]), np.radians([10.0, -20.0, 0.0])), (4.0,))
    q0 = uy_robot.home_configuration()
    t_eval = np.linspace(0.0, 4.0, 21)
    kin, err = run_joint_motion(uy_robot, motion, q0, 4.0, 0.2)
    assert err is None
    t, q, v, tau = simulate_dynamic_joint_motion(uy_robot, motion, q0, 4.0, t_eval)
    q_kin = kin[[f"q_{n}" for n in uy_robot.coordinate_names]].to_numpy()
    assert np.abs(tau).max() > 1.0  # the joints really are driven by torques
    # 1e-8: both integrated by DOP853 at rtol 1e-12
    np.testing.assert_allclose(q, q_kin, atol=1e-8)
    # and the dynamic plant's torques make H v_dot + C = (0, tau) hold with a free base
    tau0, vdot = computed_joint_torques(uy_robot, q[5], v[5], motion.evaluate(t[5])[2])
    assert np.allclose(uy_robot.forward_dynamics(q[5], v[5], np.concatenate([np.zeros(6), tau0])), vdot, atol=1e-10)


def test_B_capture_line_tracked_while_base_moves(runs):
    f = runs["uy_capture"]
    assert f.ee_pos_err_hand.max() <= 1e-6
    assert np.degrees(f.base_rotation.max()) > 1.0
    assert np.hypot(f.base_x - f.base_x[0], f.base_y - f.base_y[0]).max() > 1e-3
    assert f.gj_manipulability.min() > 0


def test_C1_three_axis_holds_attitude(runs):
    f = runs["uy_capture_3axis"]
    assert f.sc_att_err.max() <= 1e-9
    assert f.ee_pos_err_hand.max() <= 1e-6
    Lc = np.sqrt(f.lc_x ** 2 + f.lc_y ** 2 + f.lc_z ** 2)
    assert Lc.max() > 1.0
    # the wheels hold what the arm puts in: system + counter momentum stays zero
    total = f[["L_x", "L_y", "L_z"]].to_numpy() + f[["lc_x", "lc_y", "lc_z"]].to_numpy()
    assert np.abs(total).max() <= 1e-9 * Lc.max()


def test_C2_two_axis_needs_less_counter_momentum(runs):
    f3, f2 = runs["uy_capture_3axis"], runs["uy_capture_2axis"]
    assert np.abs(f2.base_alpha).max() <= 1e-9 and np.abs(f2.base_beta).max() <= 1e-9
    assert np.abs(f2.base_gamma).max() > np.radians(0.5)  # roll free
    assert np.abs(f2.lc_z).max() == 0.0
    dt = f3.t.diff().iloc[1]
    mag3 = np.sqrt(f3.lc_x ** 2 + f3.lc_y ** 2 + f3.lc_z ** 2)
    mag2 = np.sqrt(f2.lc_x ** 2 + f2.lc_y ** 2 + f2.lc_z ** 2)
    assert (mag2 * dt).sum() < (mag3 * dt).sum()
    assert mag2.max() < mag3.max()
    assert f2.ee_pos_err_hand.max() <= 1e-6


def test_J_star_converges_to_fixed_base_jacobian(uy_robot):
    gaps = jstar_fixed_base_gap(uy_robot, uy_robot.home_configuration(), "hand", (1.0, 10.0, 100.0, 1000.0))
    assert all(b < a for a, b in zip(gaps, gaps[1:])), gaps
    assert gaps[-1] < 1e-2 * gaps[0]


def test_target_out_of_reach_is_rejected():
    with pytest.raises(ValueError, match=r"^scenario\.target_offset: the line ends .* beyond the arm's reach"):
        run_maneuver(_cfg(["scenario=uy_capture", "scenario.target_offset=[5,5,5]"]))


def test_line_through_singularity_fails_with_time():
    frame, info = run_maneuver(_cfg(["scenario=uy_capture", "scenario.initial_joints_deg=[0,-60,100]",
                                     "scenario.target_offset=[1,1,0.5]"]))
    assert info["status"] == "failed"
    assert "singular at t = " in info["message"]
    assert len(frame) > 10  # the samples before the singularity are kept


def test_damped_least_squares_is_recorded_near_singularity():
    frame, info = run_maneuver(_cfg(["scenario=uy_capture", "scenario.initial_joints_deg=[0,-60,100]",
                                     "scenario.target_offset=[1,1,0.5]", "controller.min_manipulability=0",
                                     "controller.dls_threshold=0.5"]))
    assert info["status"] == "ok"
    assert frame.dls_active.any()
    assert frame.gj_manipulability.min() < 0.5


def test_unknown_attitude_mode_names_key(uy_robot):
    with pytest.raises(ValueError, match=r"^controller\.attitude_mode: must be one of free, 3axis, 2axis"):
        run_maneuver(_cfg(["scenario=uy_capture", "controller.attitude_mode=roll"]))
