"""P&M Table I by operation counts (freeflyer.control.costs): counted from SX graphs, deterministic."""
import casadi as ca
import numpy as np
import pytest

from freeflyer.control.costs import (_law_graphs, count_operations, law_operation_counts_robot, operation_count_table,
                                     planar_robot_mapping, table1_operations)
from freeflyer.model.description import parse_robot


def test_count_operations_counts_a_known_graph():
    x = ca.SX.sym("x", 3)
    f = ca.Function("f", [x], [x[0] * x[1] + x[2] - x[0] / x[1], ca.sin(x[2])], {"cse": True})
    assert count_operations(f) == {"mul": 2, "add": 2, "other": 1}


def _dense_law_counts(N):
    sym = ca.SX.sym
    ins = [sym(n, N, N) for n in ("J", "Jinv", "H")] + [sym(n, N) for n in ("C", "jd", "qd", "e", "yd", "ydd", "kp", "kd")]
    Q_mb1, Q_eq23, Q_tj = _law_graphs(*ins)
    return {k: count_operations(ca.Function(k, ins, [Q], {"cse": True}))
            for k, Q in (("mb1", Q_mb1), ("mb1_eq23", Q_eq23), ("tj", Q_tj))}


@pytest.mark.parametrize("N", [3, 6])
def test_law_graphs_count_what_the_equations_need(N):
    """Counted by hand from the equations, dense N x N: TJ (Eq. 28) J q_dot and J^T x are N^2
    multiplications and N(N-1) additions each, the PD 2N and 3N more: 2N^2 + 2N and 2N^2. MB1 as the
    controller evaluates Eq. 24 (J^-1 and H applied to vectors): one N x N product more, and 2N more
    additions (- J_dot q_dot, + C): 3N^2 + 2N each."""
    c = _dense_law_counts(N)
    assert c["tj"]["mul"] == 2 * N ** 2 + 2 * N and c["tj"]["add"] == 2 * N ** 2
    assert c["mb1"]["mul"] == 3 * N ** 2 + 2 * N and c["mb1"]["add"] == 3 * N ** 2 + 2 * N
    # Eq. 23 literally: H_hat = J^-T H J^-1, two N x N products (2 N^3 multiplications), as Table I counts
    assert c["mb1_eq23"]["mul"] - 2 * N ** 3 == pytest.approx(table1_operations(N)["mb1"] - 2 * N ** 3, rel=0.35)


def test_robot_law_counts_use_the_robots_structure():
    """On a robot the law graphs take J_q_hat, J_q_hat^-1 and H_delta of its sparsity: never more
    operations than dense, fewer where J^-1 enters for a three-arm planar robot; the symbolic pattern
    holds every nonzero of J at a random state."""
    import freeflyer.model.dynamics as dyn

    desc = parse_robot(planar_robot_mapping(3), source="test")
    N = 3 + desc.n_joints
    robot, dense = law_operation_counts_robot(desc), _dense_law_counts(N)
    for law in ("tj", "mb1", "mb1_eq23"):
        for k in ("mul", "add"):
            assert robot[law][k] <= dense[law][k]
    # J itself is dense (with the system CM as coordinate every joint moves every position row, Eq. 3-4),
    # its inverse is not: the laws that use J^-1 cost less than dense
    assert robot["mb1_eq23"]["mul"] < 0.9 * dense["mb1_eq23"]["mul"] and robot["mb1"]["mul"] < dense["mb1"]["mul"]
    f = dyn.derive_functions(desc)
    qd = ca.SX.sym("qd", N)
    J = f["task_jacobian_euler"](qd, ca.DM(dyn.mass_parameters(desc)))[list(range(N)), :]
    J_num = np.array(ca.Function("J", [qd], [J])(np.random.default_rng(1).uniform(-1, 1, N)))
    pattern = np.array(ca.DM(J.sparsity(), 1))
    assert np.all(pattern[np.abs(J_num) > 0] == 1)


def test_whole_step_table_is_deterministic_and_mb1_costs_more():
    a = operation_count_table((1, 2), (1,))
    b = operation_count_table((1, 2), (1,))
    assert a == b
    for r in a:
        assert r["step_mb1_mul"] > 3 * r["step_tj_mul"] and r["step_mb1_add"] > r["step_tj_add"]
    assert [r["N"] for r in a] == [5, 7, 9]
