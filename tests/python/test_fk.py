"""FK, every frame and the Jacobian against the reference in conftest.py and published poses."""

import numpy as np
import pytest

import dhik
from conftest import BUILTINS, cases, random_q, reference_fk, reference_frames, rot_x, rot_z, trans


def test_builtins_are_listed():
    assert dhik.robots() == BUILTINS


def test_ur5_at_zero_is_the_published_pose():
    # UR's D-H at q = 0: x = a2 + a3, y = -(d4 + d6), z = d1 - d5; the tool's z-axis along -y.
    t = dhik.Robot.load("ur5").fk(np.zeros(6))
    np.testing.assert_allclose(t[:3, 3], [-0.81725, -0.19145, -0.005491], rtol=0, atol=1e-12)
    np.testing.assert_allclose(t[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(t[3], [0, 0, 0, 1])


def test_panda_at_zero_is_the_published_pose():
    # Franka: the flange at q = 0 is at (0.088, 0, 0.926) m, pointing down.
    t = dhik.Robot.load("panda").fk(np.zeros(7))
    np.testing.assert_allclose(t[:3, 3], [0.088, 0, 0.926], rtol=0, atol=1e-12)
    np.testing.assert_allclose(t[:3, :3], np.diag([1, -1, -1]), rtol=0, atol=1e-12)


def test_ur5_dh_table_is_the_published_one():
    # Universal Robots' published D-H parameters of the UR5 (m, rad): a, alpha, d, theta.
    published = [
        [0, np.pi / 2, 0.089159, 0],
        [-0.425, 0, 0, 0],
        [-0.39225, 0, 0, 0],
        [0, np.pi / 2, 0.10915, 0],
        [0, -np.pi / 2, 0.09465, 0],
        [0, 0, 0.0823, 0],
    ]
    np.testing.assert_allclose(dhik.Robot.load("ur5").dh_table(), published, rtol=0, atol=1e-15)


def test_fk_matches_the_reference(robot):
    rng = np.random.default_rng(11)
    qs = random_q(robot, rng, cases(50))
    for q in qs:
        np.testing.assert_allclose(robot.fk(q), reference_fk(robot, q), rtol=0, atol=1e-12)
    # batched: (N, n) -> (N, 4, 4), each the single result bit for bit
    batch = robot.fk(qs)
    assert batch.shape == (len(qs), 4, 4) and batch.dtype == np.float64
    for q, t in zip(qs, batch):
        np.testing.assert_array_equal(t, robot.fk(q))


def test_fk_frames_match_the_reference(robot):
    rng = np.random.default_rng(12)
    qs = random_q(robot, rng, cases(20))
    frames = robot.fk_frames(qs)
    assert frames.shape == (len(qs), robot.dof + 1, 4, 4)
    for q, f in zip(qs, frames):
        np.testing.assert_allclose(f, reference_frames(robot, q), rtol=0, atol=1e-12)
        np.testing.assert_array_equal(robot.fk_frames(q), f)
        np.testing.assert_allclose(f[-1] @ robot.tool, robot.fk(q), rtol=0, atol=1e-12)


def test_jacobian_is_the_derivative_of_the_reference_fk(robot):
    rng = np.random.default_rng(13)
    h = 1e-6
    for q in random_q(robot, rng, cases(10)):
        jac = robot.jacobian(q)
        assert jac.shape == (6, robot.dof)
        t = reference_fk(robot, q)
        for i in range(robot.dof):
            dq = np.zeros(robot.dof)
            dq[i] = h
            tp, tm = reference_fk(robot, q + dq), reference_fk(robot, q - dq)
            dp = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            w = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ t[:3, :3].T  # [omega]x
            omega = np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / 2
            np.testing.assert_allclose(jac[:3, i], dp, rtol=0, atol=1e-7)
            np.testing.assert_allclose(jac[3:, i], omega, rtol=0, atol=1e-7)


def test_jacobian_batched(robot):
    qs = random_q(robot, np.random.default_rng(14), 7)
    jacs = robot.jacobian(qs)
    assert jacs.shape == (7, 6, robot.dof)
    for q, j in zip(qs, jacs):
        np.testing.assert_array_equal(j, robot.jacobian(q))


def test_any_layout_and_dtype_gives_the_same_poses():
    robot = dhik.Robot.load("iiwa7")
    qs = random_q(robot, np.random.default_rng(15), 9)
    expected = robot.fk(qs)
    np.testing.assert_array_equal(robot.fk(np.asfortranarray(qs)), expected)
    wide = np.zeros((9, 2 * robot.dof))
    wide[:, ::2] = qs
    assert not wide[:, ::2].flags.c_contiguous
    np.testing.assert_array_equal(robot.fk(wide[:, ::2]), expected)
    np.testing.assert_array_equal(robot.fk(qs[::-1]), expected[::-1])  # negative strides
    np.testing.assert_array_equal(robot.fk(qs.tolist()), expected)
    np.testing.assert_array_equal(robot.fk(qs.astype(">f8")), expected)  # byte-swapped
    # float32 is converted: the result is the FK of the float32 values
    q32 = qs.astype(np.float32)
    np.testing.assert_array_equal(robot.fk(q32), robot.fk(q32.astype(np.float64)))
    np.testing.assert_array_equal(robot.fk(np.zeros(robot.dof, dtype=int)), robot.fk(np.zeros(robot.dof)))
    # an unaligned buffer
    raw = np.zeros(9 * robot.dof * 8 + 1, dtype=np.uint8)
    unaligned = raw[1:].view(np.float64).reshape(9, robot.dof)
    unaligned[:] = qs
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(robot.fk(unaligned), expected)


def test_results_into_a_given_array(robot):
    qs = random_q(robot, np.random.default_rng(16), 5)
    n = robot.dof
    for method, shape in (("fk", (5, 4, 4)), ("fk_frames", (5, n + 1, 4, 4)), ("jacobian", (5, 6, n))):
        out = np.full(shape, np.nan)
        assert getattr(robot, method)(qs, out=out) is out
        np.testing.assert_array_equal(out, getattr(robot, method)(qs))
        single = np.full(shape[1:], np.nan)
        assert getattr(robot, method)(qs[0], out=single) is single
        np.testing.assert_array_equal(single, out[0])


def test_empty_batch():
    robot = dhik.Robot.load("ur5")
    assert robot.fk(np.zeros((0, 6))).shape == (0, 4, 4)
    assert robot.fk_frames(np.zeros((0, 6))).shape == (0, 7, 4, 4)
    assert robot.jacobian(np.zeros((0, 6))).shape == (0, 6, 6)


def test_non_finite_q_gives_non_finite_poses():
    robot = dhik.Robot.load("ur5")
    q = np.zeros(6)
    q[2] = np.nan
    assert np.isnan(robot.fk(q)).any()
    q[2] = np.inf
    assert not np.isfinite(robot.fk(q)).all()
    np.testing.assert_allclose(robot.fk(np.full(6, 1e300)).shape, (4, 4))  # huge angles: no crash


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_base_tool_and_a_prismatic_joint_against_the_reference(convention):
    robot = dhik.Robot.from_yaml(f"""
name: mixed
convention: {convention}
units: {{length: mm, angle: deg}}
base: {{xyz: [100, -50, 300], abc: [30, -20, 10]}}
tool: {{xyz: [0, 10, 120], abc: [0, 90, 0]}}
joints:
  - {{type: revolute, a: 50, alpha: -90, d: 400, theta: 10, limits: [-170, 170]}}
  - {{type: prismatic, a: 0, alpha: 90, d: 100, theta: 90, limits: [0, 500]}}
  - {{type: revolute, a: 300, alpha: 0, d: 0, theta: -90}}
  - {{type: revolute, a: 0, alpha: 45, d: 80, theta: 0, limits: [-120, 120]}}
""")
    assert robot.joint_types == ["revolute", "prismatic", "revolute", "revolute"]

    def rot_y(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])

    # xyz then A, B, C: R = RotZ(A) RotY(B) RotX(C), in SI
    d = np.radians
    base = trans(0.1, -0.05, 0.3) @ rot_z(d(30)) @ rot_y(d(-20)) @ rot_x(d(10))
    tool = trans(0, 0.01, 0.12) @ rot_y(d(90))
    np.testing.assert_allclose(robot.base, base, rtol=0, atol=1e-15)
    np.testing.assert_allclose(robot.tool, tool, rtol=0, atol=1e-15)
    np.testing.assert_allclose(robot.dh_table()[1], [0, d(90), 0.1, d(90)], rtol=0, atol=1e-15)
    for q in random_q(robot, np.random.default_rng(17), cases(30)):
        np.testing.assert_allclose(robot.fk(q), reference_fk(robot, q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.fk_frames(q), reference_frames(robot, q), rtol=0, atol=1e-12)
