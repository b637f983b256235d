"""Closed loop (P&M §III-IV): saturation actually reached, statuses of a run that blows up,
and the model-uncertainty draw (§IV.2: mass properties perturbed "by up to 10%")."""
import copy

import numpy as np
import pytest

from freeflyer.control.common import OutputSelection, Reference
from freeflyer.control.mb1 import MB1Controller
from freeflyer.model.uncertainty import perturbed_description
from freeflyer.scenarios.closed_loop import run_closed_loop
from freeflyer.scenarios.maneuver import run_maneuver
from run_config import compose_run


class HoldScenario:
    """Constant references for the capture outputs of Eq. (39), offset from the initial
    posture by ``offset`` (m and rad); the run starts at rest at the home posture."""

    def __init__(self, robot, offset, q0=None):
        idx = robot.task_row_index
        self.robot = robot
        rows = idx["spacecraft_position"] + idx["spacecraft_attitude"] + idx["arm1_ee_position"] \
            + idx["arm2_ee_position"] + idx["antenna_attitude"]
        self.sel = OutputSelection(tuple(("task", i) for i in rows), (False, False, True) + (False,) * 4 + (True,),
                                   tuple(map(str, rows)))
        self.q0 = robot.home_configuration() if q0 is None else q0
        y0 = robot.task_rows_euler(self.q0)[rows]
        n = len(rows)
        self.ref = Reference(y0 + offset, np.zeros(n), np.zeros(n))

    def initial_state(self):
        return self.q0.copy(), np.zeros(self.robot.nv)

    def reference(self, t, q, v):
        return self.sel, self.ref, "hold"

    def sample(self, t, q, v, plant):
        return {}


# offsets that make Eq. (24) ask every actuator for more than its Table II limit at t = 0
BIG_OFFSET = np.array([1.0, -1.0, 0.5, 0.3, -0.3, -0.3, 0.3, -0.5])
GAINS = (np.full(8, 100.0), np.full(8, 15.0))


@pytest.fixture(scope="module")
def saturated_run(pm_robot):
    dt = 0.01
    res = run_closed_loop(pm_robot, MB1Controller(pm_robot, *GAINS), HoldScenario(pm_robot, BIG_OFFSET), 0.3, dt, dt)
    return res, dt


def test_every_actuator_saturates_and_is_counted(saturated_run, pm_robot):
    res, _ = saturated_run
    assert res.status == "ok", res.message
    limits = dict(zip(pm_robot.actuator_names, pm_robot.actuator_limits))
    n_rows = len(res.columns["t"])
    at_limit_total = 0
    for name, lim in limits.items():
        u = np.asarray(res.columns[f"u_{name}"])
        assert np.all(np.abs(u) <= lim), name
        at_limit = int(np.sum(np.abs(u) == lim))  # a clipped command is exactly +-limit
        at_limit_total += at_limit
        assert at_limit >= 1, f"{name} never reached its limit: the test would be vacuous"
        assert res.saturation_counts[name] == at_limit, name  # one count per control step clipped
    assert sum(res.columns["n_saturated"]) == at_limit_total
    assert n_rows == res.n_control_steps + 1


def test_logged_inputs_are_the_applied_ones(saturated_run, pm_robot):
    """Integrating the plant from each logged state with the logged (saturated) u for one
    control step gives the next logged state: what is recorded is what was applied."""
    res, dt = saturated_run
    q = np.column_stack([res.columns[f"q_{n}"] for n in pm_robot.coordinate_names])
    v = np.column_stack([res.columns[f"v_{n}"] for n in pm_robot.velocity_names])
    u = np.column_stack([res.columns[f"u_{n}"] for n in pm_robot.actuator_names])
    x = np.hstack([q, v])
    for k in range(len(x) - 1):
        x_next, _ = pm_robot.integrate(x[k], u[k], dt, rtol=1e-9, atol=1e-11)
        # 1e-7: the same integrator and tolerances, started here with a fresh step size
        np.testing.assert_allclose(x_next, x[k + 1], atol=1e-7)


def _fast_robot_cfg(cfg):
    """The planar robot with actuators 1e6 times stronger (same geometry: no new code)."""
    robot = copy.deepcopy(cfg["robot"])
    robot["spacecraft"]["max_force"] = [2e7, 2e7]
    robot["spacecraft"]["max_torque"] = 1e7
    for app in robot["appendages"]:
        for link in app["links"]:
            link["max_torque"] = 1e7
    return robot


def test_unstable_sampled_loop_is_recorded_as_diverged():
    """A zero-order hold at 20 Hz with Kp = 1e4 s^-2 (Kp dt^2 = 25 > 4: the sampled
    double integrator of Eq. 25 is unstable) on actuators strong enough not to saturate:
    the state grows without bound and the run ends ``diverged`` (not ok, not failed),
    keeping the samples before it."""
    cfg = compose_run(["controller=mb1", "sim.control_rate=20", "sim.output_rate=20", "sim.t_final=5.0",
                       "controller.kp.rows=[1e4,1e4,1e4,1e4,1e4,1e4,1e4,1e4]",
                       "controller.kd.rows=[10,10,10,10,10,10,10,10]"])
    cfg["robot"] = _fast_robot_cfg(cfg)
    frame, info = run_maneuver(cfg)
    assert info["status"] == "diverged", info
    assert info["message"]
    assert 1 <= len(frame) < 100  # stopped early, samples before the blow-up kept
    assert np.all(np.isfinite(frame[[c for c in frame.columns if c.startswith("q_")]].to_numpy(float)))


def test_stable_gains_on_the_same_robot_stay_ok():
    """The same strong robot at the paper's gains is fine: the status above comes from the
    instability, not from the robot."""
    cfg = compose_run(["controller=mb1", "sim.t_final=1.0"])
    cfg["robot"] = _fast_robot_cfg(cfg)
    _, info = run_maneuver(cfg)
    # 1 s ends in the chase: missed (task not started), not diverged
    assert info["status"] == "missed" and info["message"].startswith("task not started"), info


def test_non_finite_state_is_diverged(pm_robot):
    q0 = pm_robot.home_configuration()
    q0[0] = np.nan
    res = run_closed_loop(pm_robot, MB1Controller(pm_robot, *GAINS), HoldScenario(pm_robot, np.zeros(8), q0=q0),
                          0.1, 0.01, 0.01)
    assert res.status == "diverged" and "non-finite" in res.message


def _factors(nominal, perturbed):
    d0, d1 = nominal, perturbed
    m = np.array([d1.spacecraft.mass / d0.spacecraft.mass]
                 + [b.mass / a.mass for a, b in zip(d0.links, d1.links)])
    pairs = [(d0.spacecraft.inertia, d1.spacecraft.inertia)] + [(a.inertia, b.inertia) for a, b in zip(d0.links, d1.links)]
    inertia = []
    for a, b in pairs:
        a, b = np.asarray(a, float), np.asarray(b, float)
        nz = a != 0
        assert np.all(b[~nz] == 0)
        inertia.append(b[nz] / a[nz])  # ratios of the nonzero entries of each inertia tensor
    return m, inertia


def test_uncertainty_perturbs_masses_and_inertias_within_level(builtin_robot):
    """§IV.2: every body's mass and inertia is scaled by a factor in [1 - level, 1 + level]
    (an inertia tensor as a whole: one factor per body); the draws cover the interval."""
    d0 = builtin_robot.description
    level = 0.1
    all_m, all_i = [], []
    for seed in range(40):
        m, inertia = _factors(d0, perturbed_description(d0, level, seed))
        for f in inertia:
            f = np.atleast_1d(f)
            np.testing.assert_allclose(f, f[0], rtol=1e-12)  # the tensor is scaled, not distorted
            all_i.append(f[0])
        all_m.extend(m)
        assert np.all(np.abs(m - 1) > 0) and np.all(np.abs(np.array([np.atleast_1d(f)[0] for f in inertia]) - 1) > 0)
    for f in (np.array(all_m), np.array(all_i)):
        assert f.min() >= 1 - level and f.max() <= 1 + level
        assert f.min() < 1 - 0.8 * level and f.max() > 1 + 0.8 * level  # the whole interval is used


def test_uncertainty_seed_reproduces_the_draw_body_by_body(builtin_robot):
    d0 = builtin_robot.description
    a = _factors(d0, perturbed_description(d0, 0.1, 3))
    b = _factors(d0, perturbed_description(d0, 0.1, 3))
    c = _factors(d0, perturbed_description(d0, 0.1, 4))
    np.testing.assert_array_equal(a[0], b[0])
    for x, y in zip(a[1], b[1]):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(a[0], c[0])
    assert perturbed_description(d0, 0.0, 3) == d0  # level 0: the exact model


def test_maneuver_controller_model_uses_the_configured_seed():
    """uncertainty.seed selects the controller's model: different seeds, different runs;
    level 0 with any seed is the exact model."""
    runs = {}
    for name, over in (("s0", ["uncertainty=ten_percent", "uncertainty.seed=0"]),
                       ("s1", ["uncertainty=ten_percent", "uncertainty.seed=1"]),
                       ("exact", ["uncertainty.level=0.0", "uncertainty.seed=5"]),
                       ("exact0", ["uncertainty.level=0.0", "uncertainty.seed=0"])):
        frame, info = run_maneuver(compose_run(["controller=mb1", "sim.t_final=0.5", *over]))
        assert info["status"] == "missed" and info["message"].startswith("task not started")  # in the chase
        runs[name] = frame
    u = [c for c in runs["s0"].columns if c.startswith("u_")]
    assert not np.allclose(runs["s0"][u].to_numpy(float), runs["s1"][u].to_numpy(float))
    assert not np.allclose(runs["s0"][u].to_numpy(float), runs["exact"][u].to_numpy(float))
    assert runs["exact"].equals(runs["exact0"])


@pytest.mark.parametrize("name", ["mb1", "mb2", "tj"])
def test_model_error_does_not_move_a_robot_at_rest_on_its_reference(pm_robot, name):
    """At rest on a constant reference there is nothing to correct: with a perturbed model
    (§IV.2) every controller must command zero (no gravity, C(q, 0) = 0), because it measures
    the spacecraft and end-effector poses, not the true CM (state_in_model). Reading the
    plant's CM coordinates as its own would make the model see a position error."""
    from freeflyer.control.protocol import resolve_target

    controller_cls = resolve_target(compose_run([f"controller={name}"])["controller"]["_target_"], "controller._target_")
    model = pm_robot.with_mass_properties(perturbed_description(pm_robot.description, 0.1, 2))
    res = run_closed_loop(pm_robot, controller_cls(model, *GAINS), HoldScenario(pm_robot, np.zeros(8)),
                          0.1, 0.01, 0.01)
    assert res.status == "ok"
    u = np.column_stack([res.columns[f"u_{n}"] for n in pm_robot.actuator_names])
    assert np.abs(u).max() < 1e-9
