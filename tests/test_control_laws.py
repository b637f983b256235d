"""Properties of the task-space laws seen at one controller call (no simulation).

* The attitude error is the short way round: with the desired attitude just across +-pi from
  the measured one, MB1, MB2 and TJ command what they command for the same desired attitude
  written on the measured side (theta + 0.1 rad instead of theta + 0.1 - 2 pi), and report an
  error of +-0.1 rad, not 2 pi - 0.1. :func:`wrap_angle` lands in (-pi, pi].
* The integral term is part of the law (``controller.ki``, a supported option): after n calls at
  one state with one reference, MB1 and TJ command what the same law without integral commands
  with Kp + n dt Ki (the integral holds n dt e), and a nonzero Ki changes the command.
"""
import numpy as np
import pytest

from freeflyer.control.common import OutputSelection, Reference, wrap_angle
from freeflyer.control.mb1 import MB1Controller
from freeflyer.control.mb2 import MB2Controller
from freeflyer.control.tj import TJController

LAWS = {"mb1": MB1Controller, "mb2": MB2Controller, "tj": TJController}
ACROSS = 0.05   # rad: measured and desired attitudes each this far from +-pi, 0.1 rad apart the short way


def _selection(robot):
    """Spacecraft position and attitude, arm 1's end effector, arm 2 braked in joint space, the
    antenna's attitude (the capture outputs of P&M Eq. 39)."""
    idx = robot.task_row_index
    rows = [("task", i) for i in idx["spacecraft_position"] + idx["spacecraft_attitude"] + idx["arm1_ee_position"]]
    rows += [("joint", j) for j in robot.appendage_joint_indices("arm2")]
    rows += [("task", idx["antenna_attitude"][0])]
    angular = (False, False, True, False, False, True, True, True)
    return OutputSelection(tuple(rows), angular, tuple(str(r) for r in rows))


def _outputs(robot, sel, q):
    """The selected outputs at q, as the Euler-angle laws read them (theta0 is its own angle)."""
    nb = robot.nv - robot.layout.n_joints
    qd = robot.configuration_to_euler(q)
    return sel.values(robot.task_rows_euler(qd), qd, nb)


def _state(robot, theta0, rng):
    q = robot.home_configuration()
    q[:2] += rng.normal(scale=0.3, size=2)
    q[2] = theta0
    q[3:] += rng.uniform(-0.3, 0.3, size=q.size - 3)
    return q, 0.1 * rng.normal(size=robot.nv)


def test_wrap_angle_is_the_short_way_in_minus_pi_to_pi():
    rng = np.random.default_rng(3)
    a = rng.uniform(-20.0, 20.0, 200)
    w = wrap_angle(a)
    assert np.all((w > -np.pi) & (w <= np.pi))
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
    assert wrap_angle(np.pi) == pytest.approx(np.pi) and wrap_angle(-np.pi) == pytest.approx(np.pi)


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_desired_attitude_across_pi_is_commanded_the_short_way(pm_robot, law, side):
    """Measured theta0 = side (pi - 0.05), desired 0.1 rad further on, written across +-pi
    (-side (pi - 0.05)) or not (side (pi + 0.05)): the same command, and an error of side 0.1 rad."""
    rng = np.random.default_rng(7 if side > 0 else 8)
    robot, sel = pm_robot, _selection(pm_robot)
    k_att = 2   # the spacecraft attitude row of the selection
    q, v = _state(robot, side * (np.pi - ACROSS), rng)
    y = _outputs(robot, sel, q)
    n = len(sel.rows)
    y_dot, y_ddot = 0.05 * rng.normal(size=n), 0.05 * rng.normal(size=n)
    kp, kd = rng.uniform(2.0, 6.0, n), rng.uniform(1.0, 4.0, n)
    commands = {}
    for how, theta_des in (("across", -side * (np.pi - ACROSS)), ("same side", y[k_att] + side * 2 * ACROSS)):
        y_des = y.copy()
        y_des[k_att] = theta_des
        Q, e = LAWS[law](robot, kp, kd)(0.0, q, v, sel, Reference(y_des, y_dot, y_ddot), 0.01)
        commands[how] = Q
        # MB2 reports its Euler-parameter error, 2 sin(e/2) (Eq. B4-B5), within 2e-5 of e here
        assert e[k_att] == pytest.approx(side * 2 * ACROSS, abs=1e-4), (how, e[k_att])
    np.testing.assert_allclose(commands["across"], commands["same side"], rtol=1e-9,
                               atol=1e-9 * np.abs(commands["same side"]).max())


@pytest.mark.parametrize("law", ["mb1", "tj"])
def test_integral_gain_acts_as_kp_plus_n_dt_ki(pm_robot, law):
    """Eq. (26)/(28) with the optional integral: Ki int(e) dt after n steps of dt at a fixed error
    is (n dt Ki) e, so the command equals the PD law's with Kp + n dt Ki."""
    rng = np.random.default_rng(21)
    robot, sel = pm_robot, _selection(pm_robot)
    q, v = _state(robot, 0.3, rng)
    n_rows = len(sel.rows)
    y = _outputs(robot, sel, q)
    ref = Reference(y + 0.05 * rng.normal(size=n_rows), 0.05 * rng.normal(size=n_rows),
                    0.05 * rng.normal(size=n_rows))
    kp, kd, ki = rng.uniform(2.0, 6.0, n_rows), rng.uniform(1.0, 4.0, n_rows), rng.uniform(0.5, 2.0, n_rows)
    dt, n = 0.1, 3
    with_integral = LAWS[law](robot, kp, kd, ki)
    for _ in range(n):
        Q, _ = with_integral(0.0, q, v, sel, ref, dt)
    Q_pd, _ = LAWS[law](robot, kp + n * dt * ki, kd)(0.0, q, v, sel, ref, 0.0)
    np.testing.assert_allclose(Q, Q_pd, rtol=1e-10, atol=1e-10 * np.abs(Q_pd).max())
    Q_no_integral, _ = LAWS[law](robot, kp, kd)(0.0, q, v, sel, ref, dt)
    assert np.abs(Q - Q_no_integral).max() > 1e-3 * np.abs(Q_pd).max()
