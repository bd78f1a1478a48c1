"""Kinematics and dynamics through the bindings: a two-link arm against its closed form, the
UR5e URDF against the UR5e DH preset, batches against single calls, and RNEA against the mass
matrix."""
import numpy as np
import pytest

import armplan

G = 9.81


def two_link_closed_form(q, qd, qdd, l1, l2, m1, m2, r):
    """Planar two-link arm (gravity −y), links uniform solid cylinders of radius r."""
    lc1, lc2 = l1 / 2, l2 / 2
    i1 = m1 * (3 * r * r + l1 * l1) / 12
    i2 = m2 * (3 * r * r + l2 * l2) / 12
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    m11 = i1 + i2 + m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2)
    m12 = i2 + m2 * (lc2 ** 2 + l1 * lc2 * c2)
    m22 = i2 + m2 * lc2 ** 2
    M = np.array([[m11, m12], [m12, m22]])
    h = -m2 * l1 * lc2 * s2
    c = np.array([h * (2 * qd[0] * qd[1] + qd[1] ** 2), -h * qd[0] ** 2])
    g = np.array([(m1 * lc1 + m2 * l1) * G * np.cos(q[0]) + m2 * lc2 * G * np.cos(q[0] + q[1]),
                  m2 * lc2 * G * np.cos(q[0] + q[1])])
    return M, M @ qdd + c + g


def test_two_link_arm_equals_its_closed_form():
    l1, l2, m1, m2, r = 0.7, 0.5, 3.0, 2.0, 0.03
    robot = armplan.Robot.planar([l1, l2], [m1, m2], radius=r)
    rng = np.random.default_rng(7)
    for _ in range(50):
        q, qd, qdd = rng.uniform(-2, 2, (3, 2))
        M, tau = two_link_closed_form(q, qd, qdd, l1, l2, m1, m2, r)
        assert np.allclose(robot.mass_matrix(q), M, rtol=1e-12, atol=1e-12)
        assert np.allclose(robot.rnea(q, qd, qdd), tau, rtol=1e-12, atol=1e-12)
        tip = robot.tool_pose(q)[:3, 3]
        assert np.allclose(tip, [l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]),
                                 l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1]), 0.0], atol=1e-14)


def test_ur5e_urdf_equals_the_dh_preset():
    import pathlib
    urdf = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "robots" / "ur5e.urdf"
    a = armplan.Robot.from_urdf(str(urdf), base_link="base_link", tip_link="tool0")
    b = armplan.Robot.preset("ur5e")
    rng = np.random.default_rng(3)
    Q = rng.uniform(-3, 3, (200, 6))
    Qd, Qdd = rng.uniform(-1, 1, (2, 200, 6))
    # The URDF's base_link is the DH base frame turned by π about z, its tool0 the DH tool
    # frame turned as below (the manufacturer's conventions).
    base = armplan.pose(rpy=[0, 0, np.pi])
    tool = armplan.pose(rpy=[0, -np.pi / 2, -np.pi / 2]) @ armplan.pose(rpy=[np.pi / 2, 0, np.pi / 2])
    assert np.allclose(a.tool_pose(Q), base @ b.tool_pose(Q) @ tool, atol=1e-12)
    assert np.allclose(a.rnea(Q, Qd, Qdd), b.rnea(Q, Qd, Qdd), atol=1e-9)
    assert np.allclose(a.mass_matrix(Q), b.mass_matrix(Q), atol=1e-10)


@pytest.mark.parametrize("preset", ["puma560", "ur5e", "generic7dof"])
def test_batches_equal_single_calls_and_rnea_equals_the_mass_matrix(preset):
    robot = armplan.Robot.preset(preset)
    n = robot.dof
    rng = np.random.default_rng(11)
    Q = rng.uniform(robot.lower, robot.upper, (20, n))
    Qd, Qdd = rng.uniform(-1, 1, (2, 20, n))
    poses, taus, Ms = robot.tool_pose(Q), robot.rnea(Q, Qd, Qdd), robot.mass_matrix(Q)
    for k in range(len(Q)):
        assert np.array_equal(poses[k], robot.tool_pose(Q[k]))
        assert np.array_equal(taus[k], robot.rnea(Q[k], Qd[k], Qdd[k]))
        assert np.array_equal(Ms[k], robot.mass_matrix(Q[k]))
        zero = np.zeros(n)
        # τ(q, 0, q̈) − τ(q, 0, 0) = D(q) q̈ (friction off: it depends on q̇ only).
        d = robot.rnea(Q[k], zero, Qdd[k], friction=False) - robot.rnea(Q[k], zero, zero,
                                                                         friction=False)
        assert np.allclose(d, Ms[k] @ Qdd[k], rtol=1e-10, atol=1e-10)
        assert np.allclose(robot.rnea(Q[k], zero, zero, friction=False),
                           robot.gravity_torques(Q[k]), atol=1e-10)
        # The Jacobian's linear rows are the tool position's derivative (central differences).
        J = robot.tool_jacobian(Q[k])
        eps = 1e-6
        for j in range(n):
            dq = np.zeros(n)
            dq[j] = eps
            fd = (robot.tool_pose(Q[k] + dq)[:3, 3] - robot.tool_pose(Q[k] - dq)[:3, 3]) / (2 * eps)
            assert np.allclose(J[:3, j], fd, atol=1e-7)
    frames = robot.frame_poses(Q[0])
    assert frames.shape == (n + 1, 4, 4)
