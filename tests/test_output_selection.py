"""OutputSelection's index-array copies (issue 23: the closed loop's per-step work) against the
row-by-row definition of P&M Eq. (20)/(39): a ``("task", i)`` row is row i of the task rows, a
``("joint", j)`` row is joint j (the brake of §IV.1). Exact equality: both only copy numbers."""
import numpy as np
import pytest

from freeflyer.control.common import OutputSelection, Reference, tracking_errors, wrap_angle


def _by_rows(sel, J_task, y_task, q_delta, jdot, n_base):
    J = np.array([J_task[i] if kind == "task" else np.eye(J_task.shape[1])[n_base + i] for kind, i in sel.rows])
    y = np.array([y_task[i] if kind == "task" else q_delta[n_base + i] for kind, i in sel.rows])
    b = np.array([jdot[i] if kind == "task" else 0.0 for kind, i in sel.rows])
    return J.reshape(len(sel.rows), J_task.shape[1]), y, b


@pytest.mark.parametrize("seed", range(20))
def test_selection_copies_match_the_row_definition(seed):
    rng = np.random.default_rng(seed)
    n_task, nv, n_base = int(rng.integers(3, 12)), int(rng.integers(4, 10)), 3
    n_rows = int(rng.integers(0, 8))
    rows = tuple(("task", int(rng.integers(n_task))) if rng.random() < 0.6 else
                 ("joint", int(rng.integers(nv - n_base))) for _ in range(n_rows))
    angular = tuple(bool(a) for a in rng.random(n_rows) < 0.5)
    sel = OutputSelection(rows, angular, tuple(f"r{k}" for k in range(n_rows)))
    J_task, y_task = rng.normal(size=(n_task, nv)), rng.normal(size=n_task)
    q_delta, jdot = rng.normal(size=nv), rng.normal(size=n_task)
    J, y, b = _by_rows(sel, J_task, y_task, q_delta, jdot, n_base)
    for _ in range(2):   # the second call reuses the cached indices
        assert np.array_equal(sel.jacobian(J_task, n_base), J)
        assert np.array_equal(sel.values(y_task, q_delta, n_base), y)
        assert np.array_equal(sel.bias(jdot), b)
    ref = Reference(rng.normal(size=n_rows) * 10, rng.normal(size=n_rows), np.zeros(n_rows))
    e, e_dot = tracking_errors(sel, y.copy(), rng.normal(size=n_rows), ref)
    expected = np.array([wrap_angle(d) if a else d for d, a in zip(ref.y - y, angular)])
    assert np.array_equal(e, expected.reshape(n_rows))


@pytest.mark.parametrize("shape", [(), (2,), (3,), (2, 2)])
def test_quintic_one_time_equals_the_array_formula(shape):
    """QuinticSegment's one-time evaluation (float arithmetic, the closed loop's) equals its
    array evaluation exactly: the same operations in the same order."""
    from freeflyer.planning.chase import QuinticSegment

    rng = np.random.default_rng(len(shape))
    seg = QuinticSegment(*(rng.normal(size=shape) for _ in range(6)), 0.3, 2.7)
    times = np.concatenate([rng.uniform(0.3, 2.7, 50), [0.3]])
    arrays = seg.evaluate(times)
    for k, t in enumerate(times):
        one = seg.evaluate(float(t))
        for a, b in zip(one, arrays):
            assert np.shape(a) == shape and np.array_equal(a, b[k])


def test_solve_vector_is_numpy_solve():
    """The closed loop's solve is numpy.linalg.solve's LAPACK call: the same numbers, the same
    LinAlgError for a singular matrix, and any other input handed to numpy.linalg.solve."""
    from freeflyer.control.common import solve_vector

    rng = np.random.default_rng(5)
    for n in (1, 3, 6, 9):
        A, b = rng.normal(size=(n, n)), rng.normal(size=n)
        assert np.array_equal(solve_vector(A, b), np.linalg.solve(A, b))
        assert np.array_equal(solve_vector(A.T, b), np.linalg.solve(A.T, b))   # a transposed view
    with pytest.raises(np.linalg.LinAlgError):
        solve_vector(np.zeros((3, 3)), np.ones(3))
    assert np.array_equal(solve_vector([[2.0, 0.0], [0.0, 4.0]], [2, 4]), [1.0, 1.0])
