"""P&M Table I by operation counts (freeflyer.control.costs): counted from SX graphs, deterministic."""
import casadi as ca
import numpy as np
import pytest

from freeflyer.control.costs import (count_operations, fit_exponent, law_operation_counts, operation_count_table,
                                     table1_operations)


def test_count_operations_counts_a_known_graph():
    x = ca.SX.sym("x", 3)
    f = ca.Function("f", [x], [x[0] * x[1] + x[2] - x[0] / x[1], ca.sin(x[2])], {"cse": True})
    assert count_operations(f) == {"mul": 2, "add": 2, "other": 1}


def test_law_counts_grow_as_matrix_products():
    """The MB1 law forms J^-T H J^-1 (two N x N products: 2 N^3 multiplications); TJ only matrix-vector
    products (N^2): the counted exponents over N = 5..13 match Table I's formulas fitted over the same N."""
    N = np.arange(5, 14, 2)
    law = [law_operation_counts(int(n)) for n in N]
    mb1, tj = [c["mb1"]["mul"] for c in law], [c["tj"]["mul"] for c in law]
    assert abs(fit_exponent(N, mb1) - fit_exponent(N, [table1_operations(int(n))["mb1"] for n in N])) < 0.1
    assert abs(fit_exponent(N, tj) - 2.0) < 0.15
    # the cubic term: the N^3 coefficient of MB1's count is 2, as Table I says
    assert np.polyfit(N, mb1, 3)[0] == pytest.approx(2.0, abs=1e-6)


def test_whole_step_table_is_deterministic_and_mb1_costs_more():
    a = operation_count_table((1, 2), (1,))
    b = operation_count_table((1, 2), (1,))
    assert a == b
    for r in a:
        assert r["step_mb1_mul"] > 3 * r["step_tj_mul"] and r["step_mb1_add"] > r["step_tj_add"]
    assert [r["N"] for r in a] == [5, 7, 9]
