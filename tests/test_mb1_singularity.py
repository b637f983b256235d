"""MB1 at the Euler-angle singularity with nothing imposed (P&M Fig. 2), the paper's remedy of
switching Euler-angle sets (§III), and the measurement strategies of §III.1."""
from __future__ import annotations

import numpy as np
import pytest

from freeflyer.control.euler_sets import EULER_SETS, EulerSetSwitch
from freeflyer.control.measurement import EstimatedFeedback
from freeflyer.control.mb1 import MB1Controller
from freeflyer.model.robot import Robot, describe_robot
from freeflyer.model.rotations import np_matrix_to_euler, np_matrix_to_quat, np_rot_axis
from freeflyer.model.uncertainty import perturbed_description
from freeflyer.scenarios.closed_loop import run_closed_loop
from freeflyer.scenarios.maneuver import build_closed_loop
from run_config import compose_run

STIFF = [f"controller.gains_by_scenario.pm_3d_singularity.{k}.{g}={v}"
         for g in ("spacecraft_position", "spacecraft_attitude", "arms", "pointing") for k, v in (("kp", 100), ("kd", 20))]
# the conditions under which plain MB1 saturates at the crossing (README "Fig. 2"): 20 Hz, 10 % model error
HARD = ["sim.control_rate=20", "uncertainty.level=0.1", "uncertainty.seed=0", *STIFF]


@pytest.fixture(scope="module")
def slew_plant():
    return Robot(describe_robot(compose_run(["scenario=pm_3d_singularity"])["robot"]))


def _closed_loop(plant, overrides, t_final=None):
    cfg = compose_run(["scenario=pm_3d_singularity", "controller=mb1", *overrides])
    level = float(cfg["uncertainty"]["level"])
    model = plant if level == 0 else plant.with_mass_properties(
        perturbed_description(plant.description, level, int(cfg["uncertainty"]["seed"]), "all"))
    scenario, controller = build_closed_loop(cfg, plant, model)
    res = run_closed_loop(plant, controller, scenario, t_final or cfg["scenario"]["duration"],
                          1.0 / cfg["sim"]["control_rate"], 1.0 / cfg["sim"]["output_rate"], rtol=cfg["sim"]["rtol"])
    return res, controller, {k: np.asarray(v) for k, v in res.columns.items() if k != "phase"}


def test_mb1_runs_eq19_as_written_through_the_singularity(slew_plant):
    """Nothing imposed: exact model, 100 Hz, the Fig. 2 run passes beta = 90 deg (cond S0 > 1e4 at a
    sample) with finite commands well inside the limits -- S0 is singular only on a set of attitudes
    the sampled motion does not hit exactly."""
    res, _, c = _closed_loop(slew_plant, [], t_final=6.0)
    assert res.status == "ok", res.message
    assert c["S0_cond"].max() > 1e4 and np.degrees(c["beta"][-1]) > 91.0
    assert np.all(np.isfinite(c["u_cmd_peak_ratio"])) and c["u_cmd_peak_ratio"].max() < 1.0
    assert np.degrees(c["sc_att_err"].max()) < 0.01


def test_singular_S0_fails_computationally():
    """Where S0 is singular in floating point (beta = 90 deg exactly, cos = 6e-17 is not), Eq. (15)
    cannot be solved: a ControlError naming S0, the run's ``failed``."""
    from freeflyer.control.common import ControlError
    from freeflyer.control.euler_sets import euler_rate_matrix_np
    from freeflyer.control.mb1 import _solve_S0

    S0 = euler_rate_matrix_np([0.3, np.pi / 2, 0.1])
    S0[1:, 2] = 0.0   # cos(beta) = 0 exactly: the third column is minus the first
    with pytest.raises(ControlError, match="S0"):
        _solve_S0(S0, np.ones(3), np.pi / 2, "the Euler rates")


def test_euler_set_change_is_only_a_change_of_coordinates(slew_plant):
    """On the reference (zero error) MB1's Q is the inverse dynamics of the desired accelerations,
    whatever coordinates it is computed in: the same Q from the scenario's Euler set and from each
    other set (state, reference and Q rotated by :class:`EulerSetSwitch`). 1e-6 relative: the
    pointing rows' rates are carried by central differences (h = 1e-4 s)."""
    cfg = compose_run(["scenario=pm_3d_singularity", "controller=mb1"])
    scenario, ctrl = build_closed_loop(cfg, slew_plant)
    rng = np.random.default_rng(3)
    m = slew_plant
    for _ in range(3):
        q = m.home_configuration()
        q[:3] = rng.normal(size=3)
        q[3:7] = np_matrix_to_quat(np_rot_axis(rng.normal(size=3), 0.7))
        q[7:] += 0.2 * rng.normal(size=m.nv - 6)
        v = 0.1 * rng.normal(size=m.nv)
        sel, _, _ = scenario.reference(0.0, q, v)
        qd = m.configuration_to_euler(q)
        Jt = sel.jacobian(m.task_jacobian_euler(qd), ctrl.nb)
        qd_dot = v.copy()
        qd_dot[3:6] = np.linalg.solve(m.euler_rate_matrix(qd), v[3:6])
        y = sel.values(m.task_rows_euler(qd), qd, ctrl.nb)
        ydd = 0.05 * rng.normal(size=len(y))
        from freeflyer.control.common import Reference
        from freeflyer.control.euler_sets import euler_rate_matrix_dot_np, euler_rate_matrix_np

        d, dd, ddd = qd[3:6], qd_dot[3:6], ydd[3:6]
        w_dot = euler_rate_matrix_np(d) @ ddd + euler_rate_matrix_dot_np(d, dd) @ dd
        ref = Reference(y, Jt @ qd_dot, ydd, attitude=(q[3:7], v[3:6], w_dot))
        Q = {}
        for s in range(len(EULER_SETS)):
            c = MB1Controller(m, ctrl.kp, ctrl.kd)
            c.configure({"euler_switching": True})
            c._switch.active = s
            c._switch.sin_margin = 0.0   # hold the set
            Q[s], _ = c(0.0, q, v, sel, ref, 0.01)
        for s in (1, 2):
            np.testing.assert_allclose(Q[s], Q[0], rtol=1e-6, atol=1e-6 * np.abs(Q[0]).max())


def test_euler_set_switching_tracks_through_beta_90(slew_plant):
    """The paper's remedy: where plain MB1 saturates at the crossing and loses 0.1 deg (stiff gains,
    20 Hz, 10 % model error), MB1 switching sets (10 deg from the singularity) tracks through
    beta = 90 deg to 105 deg within 0.01 deg (MB2's class), with no command past its limit."""
    plain, _, p = _closed_loop(slew_plant, HARD)
    sw, ctrl, s = _closed_loop(slew_plant, HARD + ["+controller.params.euler_switching=true",
                                                   "+controller.params.euler_switch_margin_deg=10"])
    assert sw.status == "ok", sw.message
    # one switch, mid-slew, where beta passes 80 deg (10 deg from the singularity), and no bump there
    ((t_switch, _),) = ctrl.euler_switches
    assert 2.0 < t_switch < 4.0 and abs(np.degrees(np.interp(t_switch, s["t"], s["beta"])) - 80.0) < 0.5
    assert np.degrees(s["sc_att_err"].max()) < 0.01
    assert np.degrees(s["beta"][-1]) > 104.9 and s["beta_des"].max() > np.radians(104.9)
    assert s["u_cmd_peak_ratio"].max() < 1.0 and s["saturated_steps"].sum() == 0
    # the same run without switching: commands far past the limits at the crossing, error 10x more
    assert p["u_cmd_peak_ratio"].max() > 10.0 and p["saturated_steps"].sum() > 0
    assert p["sc_att_err"].max() > 10 * s["sc_att_err"].max()


def test_switching_picks_a_set_far_from_its_singularity(slew_plant):
    sw = EulerSetSwitch(slew_plant, 20.0)
    T0 = np_rot_axis([0, 1, 0], np.radians(85.0))     # beta = 85 deg in the scenario's set
    assert sw.update(1.0, T0, lambda: [])
    beta = np_matrix_to_euler(EULER_SETS[sw.active].T @ T0)[1]
    assert abs(np.degrees(beta)) < 10.0 and sw.switches == [(1.0, sw.active)]
    assert not sw.update(1.1, T0, lambda: [])          # and stays there


def test_euler_switching_config_errors(slew_plant):
    cfg = compose_run(["scenario=pm_3d_singularity", "controller=mb1", "+controller.params.euler_switching=yes"])
    with pytest.raises(ValueError, match="controller.params.euler_switching: must be true or false"):
        build_closed_loop(cfg, slew_plant)
    cfg = compose_run(["scenario=pm_3d_singularity", "controller=mb1", "+controller.params.measurement=gps"])
    with pytest.raises(ValueError, match="controller.params.measurement: must be one of inertial, estimated, mixed"):
        build_closed_loop(cfg, slew_plant)
    cfg = compose_run(["scenario=pm_3d_singularity", "controller=mb1", "+controller.params.measurement=mixed"])
    with pytest.raises(ValueError, match="controller.params.inertial_from_s"):
        build_closed_loop(cfg, slew_plant)


# ----------------------------------------------------------------------------- §III.1 measurement
def _capture(overrides, level):
    from freeflyer.scenarios.maneuver import run_maneuver

    frame, info = run_maneuver(compose_run(["scenario=pm_capture", "controller=mb1", f"uncertainty.level={level}",
                                            "uncertainty.seed=0", "sim.t_final=13", *overrides]))
    return frame, info


def test_estimated_equals_inertial_with_an_exact_model():
    """Integrating the exact model in real time from the measured initial state reproduces the
    plant: the same errors as inertial feedback, to the integrator's tolerance (rtol 1e-10)."""
    a, _ = _capture([], 0.0)
    b, _ = _capture(["+controller.params.measurement=estimated"], 0.0)
    assert np.abs(a.ee_pos_err_arm1_ee.to_numpy() - b.ee_pos_err_arm1_ee.to_numpy()).max() < 1e-9
    assert (a.phase == "capture").any()


def test_estimate_drifts_with_model_error_and_mixed_recovers():
    """10 % model error: the estimated state drifts (nothing corrects it) and so does the true
    error, far past inertial feedback's; with inertial feedback from 8 s (mixed) the error returns
    to inertial feedback's size by the end."""
    inertial, _ = _capture([], 0.1)
    est, _ = _capture(["+controller.params.measurement=estimated"], 0.1)
    mixed, _ = _capture(["+controller.params.measurement=mixed", "+controller.params.inertial_from_s=8"], 0.1)
    e_i, e_e, e_m = (f.ee_pos_err_arm1_ee.to_numpy() for f in (inertial, est, mixed))
    assert e_e.max() > 10 * e_i.max()
    t = mixed.t.to_numpy()
    np.testing.assert_allclose(e_m[t < 8.0], e_e[t < 8.0], rtol=1e-9, atol=1e-12)   # estimated until 8 s
    assert e_m[-1] < 0.1 * e_e[-1] and e_m[t > 12.0].max() < 10 * e_i.max()


def test_estimated_feedback_reports_its_drift(slew_plant):
    model = slew_plant.with_mass_properties(perturbed_description(slew_plant.description, 0.1, 0, "all"))
    cfg = compose_run(["scenario=pm_3d_singularity", "controller=mb1", "+controller.params.measurement=estimated"])
    scenario, ctrl = build_closed_loop(cfg, slew_plant, model)
    assert isinstance(ctrl, EstimatedFeedback)
    run_closed_loop(slew_plant, ctrl, scenario, 2.0, 0.05, 0.05)
    drift = np.array([d for _, d, _ in ctrl.estimate_error])
    assert drift[-1] > 1e-6 and drift[-1] > drift[1]
