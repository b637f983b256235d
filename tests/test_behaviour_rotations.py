"""Numeric rotation helpers (freeflyer.model.rotations): each conversion against the
definition, including every branch of Shepperd's quaternion extraction."""
import numpy as np
import pytest

from freeflyer.model.rotations import (np_euler_to_matrix, np_matrix_to_euler, np_matrix_to_quat, np_quat_to_matrix,
                                       np_rot_axis)


def _hamilton_matrix(quat):
    """T0 from Euler parameters (eps, n): n^2 - eps.eps) 1 + 2 eps eps^T + 2 n eps^x (Hughes)."""
    eps, n = np.asarray(quat[:3], float), float(quat[3])
    ex = np.array([[0, -eps[2], eps[1]], [eps[2], 0, -eps[0]], [-eps[1], eps[0], 0]])
    return (n * n - eps @ eps) * np.eye(3) + 2 * np.outer(eps, eps) + 2 * n * ex


def test_rot_axis_is_right_handed():
    c, s = np.cos(0.3), np.sin(0.3)
    np.testing.assert_allclose(np_rot_axis([0, 0, 1], 0.3) @ [1, 0, 0], [c, s, 0], atol=1e-15)
    np.testing.assert_allclose(np_rot_axis([1, 0, 0], 0.3) @ [0, 1, 0], [0, c, s], atol=1e-15)
    np.testing.assert_allclose(np_rot_axis([0, 1, 0], 0.3) @ [0, 0, 1], [s, 0, c], atol=1e-15)


def test_euler_matrix_is_rz_ry_rx_and_inverts():
    """U&Y Appendix II: T0 = Rz(gamma) Ry(beta) Rx(alpha); the inverse returns the angles."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        d = np.array([rng.uniform(-np.pi, np.pi), rng.uniform(-1.5, 1.5), rng.uniform(-np.pi, np.pi)])
        R = np_euler_to_matrix(d)
        expected = np_rot_axis([0, 0, 1], d[2]) @ np_rot_axis([0, 1, 0], d[1]) @ np_rot_axis([1, 0, 0], d[0])
        np.testing.assert_allclose(R, expected, atol=1e-14)
        np.testing.assert_allclose(np_matrix_to_euler(R), d, atol=1e-10)


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, -1], [1, 0, 1]])
@pytest.mark.parametrize("angle", [0.2, 2.0, 3.0, np.pi - 1e-3])
def test_matrix_to_quat_every_branch(axis, angle):
    """Shepperd's method picks a branch by the largest of trace, R00, R11, R22: rotations near
    pi about x, y and z take the three non-trace branches. The quaternion reproduces R,
    is (sin(a/2) k, cos(a/2)) with the scalar part >= 0, and is a unit quaternion."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    R = np_rot_axis(k, angle)
    quat = np_matrix_to_quat(R)
    assert quat[3] >= 0
    np.testing.assert_allclose(np.linalg.norm(quat), 1.0, atol=1e-14)
    np.testing.assert_allclose(quat, np.r_[np.sin(angle / 2) * k, np.cos(angle / 2)], atol=1e-12)
    np.testing.assert_allclose(np_quat_to_matrix(quat), R, atol=1e-12)
    np.testing.assert_allclose(_hamilton_matrix(quat), R, atol=1e-12)


def test_quat_to_matrix_normalises():
    rng = np.random.default_rng(2)
    quat = rng.normal(size=4)
    np.testing.assert_allclose(np_quat_to_matrix(3.0 * quat), _hamilton_matrix(quat / np.linalg.norm(quat)),
                               atol=1e-14)
