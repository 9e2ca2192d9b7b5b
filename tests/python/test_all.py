"""Robot.ik_all and solver='auto': every closed-form solution checked against the numpy FK reference,
the generating configuration found among them, the counts (8 distinct, 2-pi copies counted from the
limits), the order, the numerical method for arms without a closed form, the auto solver agreeing
with the set's nearest solution, IkSolutions' arrays, repr and pickling, invalid input and errors."""

import os
import pickle

import numpy as np
import pytest

import dhik
from conftest import (cases, expect_forked_child_passes, random_q, reference_fk, reference_frames, rot_x, rot_z,
                      run_in_threads, trans)
from test_ik import EXACT, quaternion_wxyz

CLOSED_FORM = ["iiwa7", "kuka", "puma260", "puma560", "scara", "stanford", "ur10", "ur5"]
CLASSES = {"iiwa7": "spherical_shoulder_wrist", "kuka": "spherical_wrist", "panda": "general",
           "puma260": "spherical_wrist", "puma560": "spherical_wrist", "scara": "scara",
           "stanford": "spherical_wrist", "ur10": "three_parallel", "ur5": "three_parallel"}
TWO_PI = 2 * np.pi


def revolute(robot):
    return np.array([t == "revolute" for t in robot.joint_types])


def wrapped_difference(robot, a, b):
    """a - b, with revolute joints' differences wrapped to (-pi, pi]."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return np.where(revolute(robot), np.angle(np.exp(1j * d)), d)


def fk_deviation(robot, q, target):
    """The largest entry of |FK(q) - target|, FK by the numpy reference (not the binding)."""
    return float(np.abs(reference_fk(robot, q) - target).max())


def copies_within_limits(robot, q):
    """How many 2-pi-shifted copies of q fit inside the limits (1e-10 tolerance), by counting."""
    count = 1
    for value, lo, hi, rev in zip(q, robot.lower, robot.upper, revolute(robot)):
        if not rev or not np.isfinite(lo) or not np.isfinite(hi):
            continue  # a prismatic joint, or a continuous one (wrapped to (-pi, pi]): one copy
        k = np.arange(-4, 5)
        shifted = value + TWO_PI * k
        count *= int(np.count_nonzero((shifted >= lo - 1e-10) & (shifted <= hi + 1e-10)))
    return count


def ur_reference_ik(robot, target):
    """Every solution of a UR arm (axes 2, 3, 4 parallel; standard D-H with alpha 90, 0, 0, 90, -90, 0),
    by the textbook construction (Hawkins, "Analytic inverse kinematics for the Universal Robots
    UR-5/UR-10 arms", 2013): joint 1 from the wrist-5 point's distance to axis 1, joint 5 from the
    lateral offset, joint 6 from the orientation, then the planar 2R arm of joints 2 and 3 and the
    remaining angle for joint 4. Written in numpy, independently of the library's solver."""
    dh = robot.dh_table()
    a2, a3, d4, d6 = dh[1, 0], dh[2, 0], dh[3, 2], dh[5, 2]

    def link(i, q):
        a, alpha, d, theta = dh[i]
        return rot_z(theta + q) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha)

    t = np.linalg.inv(robot.base) @ target @ np.linalg.inv(robot.tool)
    inverse = np.linalg.inv(t)
    p05 = t @ np.array([0, 0, -d6, 1])
    reach = np.hypot(p05[0], p05[1])
    solutions = []
    if abs(d4) > reach:
        return solutions
    for shoulder in (1, -1):
        q1 = np.arctan2(p05[1], p05[0]) + shoulder * np.arccos(d4 / reach) + np.pi / 2
        s1, c1 = np.sin(q1), np.cos(q1)
        c5 = (t[0, 3] * s1 - t[1, 3] * c1 - d4) / d6
        if abs(c5) > 1:
            continue
        for wrist in (1, -1):
            q5 = wrist * np.arccos(c5)
            x, y = inverse[:3, 0], inverse[:3, 1]
            q6 = np.arctan2((-x[1] * s1 + y[1] * c1) / np.sin(q5), (x[0] * s1 - y[0] * c1) / np.sin(q5))
            t14 = np.linalg.inv(link(0, q1)) @ t @ np.linalg.inv(link(4, q5) @ link(5, q6))
            px, py = t14[0, 3], t14[1, 3]  # joint 4's offset d4 is along the parallel axes: out of the plane
            c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2 * a2 * a3)
            if abs(c3) > 1:
                continue
            for elbow in (1, -1):
                q3 = elbow * np.arccos(c3)
                q2 = np.arctan2(py, px) - np.arctan2(a3 * np.sin(q3), a2 + a3 * np.cos(q3))
                q4 = np.arctan2(t14[1, 0], t14[0, 0]) - q2 - q3
                solutions.append(np.array([q1, q2, q3, q4, q5, q6]))
    return [q for q in solutions if np.abs(reference_fk(robot, q) - target).max() <= 1e-9]


def check_solutions(robot, s, target, q0):
    """What holds for every set: each row reaches the target, the arrays agree with each other."""
    k, n = len(s), robot.dof
    assert s.q.shape == (k, n) and s.q.dtype == np.float64
    for name in ("within_limits", "singular"):
        assert getattr(s, name).shape == (k,) and getattr(s, name).dtype == np.bool_, name
    for name in ("position_error", "orientation_error", "distance"):
        assert getattr(s, name).shape == (k,) and getattr(s, name).dtype == np.float64, name
    assert s.branch.shape == (k, 3) and s.branch.dtype == np.int8
    assert s.family.shape == (k,) and s.free_joints.shape == (k,)
    assert set(np.unique(s.branch)) <= {-1, 0, 1}
    for i in range(k):
        assert fk_deviation(robot, s.q[i], target) <= 1e-9, (robot.name, i, s.q[i])
        assert s.position_error[i] <= 1e-9 and s.orientation_error[i] <= 1e-9
        assert s.within_limits[i] == robot.within_limits(s.q[i], 1e-10)
    # the distances are from the start (the middle of the limits when none is given)
    start = robot.mid_configuration() if q0 is None else np.asarray(q0)
    np.testing.assert_allclose(s.distance, np.linalg.norm(s.q - start, axis=1), rtol=1e-12, atol=1e-12)
    # the ones within the limits first, each group sorted by distance
    within = s.within_limits
    assert not np.any(~within[:-1] & within[1:]), "a solution within the limits after one outside"
    for group in (s.distance[within], s.distance[~within]):
        assert np.all(np.diff(group) >= 0)
    if k and within[0]:
        assert s.nearest() == 0 and robot.within_limits(s.q[s.nearest()], 1e-10)
    else:
        assert s.nearest() is None and not s.ok
    assert s.ok == bool(within.any()) == bool(s) and (s.status == "converged") == s.ok
    # each family is one geometric solution: its members differ by multiples of 2 pi only
    for f in np.unique(s.family):
        rows = s.q[s.family == f]
        assert np.abs(wrapped_difference(robot, rows, rows[0])).max() <= 1e-9


def contains(robot, s, q, atol=1e-7):
    return bool(np.any(np.abs(wrapped_difference(robot, s.q, q)).max(axis=1) <= atol))


def test_the_kinematic_class_of_every_builtin():
    assert set(CLASSES) == set(dhik.robots())
    for name, kind in CLASSES.items():
        assert dhik.Robot.load(name).kinematic_class == kind, name


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_every_solution_reaches_the_target_and_the_generating_q_is_among_them(name):
    robot = dhik.Robot.load(name)
    rng = np.random.default_rng(2024)
    count, eights = cases(40), 0
    for i, q_true in enumerate(random_q(robot, rng, count)):
        target = reference_fk(robot, q_true)
        q0 = random_q(robot, rng) if i % 2 else None
        s = robot.ik_all(target, q0)
        assert s.status == "converged" and s.ok, (name, i, s)
        assert s.method == "closed_form" and s.kinematic_class == robot.kinematic_class
        assert s.complete and not s.truncated
        check_solutions(robot, s, target, q0)
        assert contains(robot, s, q_true), (name, i, q_true, s.q)
        # A Puma reaches every wrist point it reaches at all in 4 arm configurations, each with 2
        # wrists: 8 for a generic target. A UR arm's other shoulder can fall short (4): the numpy
        # reference says how many, and each of its solutions is in the set.
        if name == "puma560":
            expected = 8
        else:
            reference = ur_reference_ik(robot, target)
            expected = len(reference)
            assert all(contains(robot, s, q, atol=1e-9) for q in reference), (name, i)
            eights += expected == 8
        assert s.distinct == expected and len(np.unique(s.family)) == expected, (name, i, s)
        one = robot.ik_all(target, q0, copies=False)
        assert len(one) == one.distinct == expected
        assert len({tuple(b) for b in one.branch}) == expected  # each with its own branch triple
        assert len(np.unique(np.round(np.angle(np.exp(1j * one.q)), 6), axis=0)) == expected
        check_solutions(robot, one, target, q0)
        if name == "puma560":  # continuous joints: no copies
            assert len(s) == 8
        else:  # +-360 deg limits: every copy that fits, counted from the limits; the generating q itself
            assert len(s) > len(one)
            assert len(s) == sum(copies_within_limits(robot, q) for q in one.q)
            assert np.any(np.abs(s.q - q_true).max(axis=1) <= 1e-7)
            assert np.array_equal(np.unique(s.family), np.unique(one.family))
    if name == "ur5":
        assert eights >= count // 2  # most targets are generic ones with all 8


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_round_trips_on_every_closed_form_arm(name):
    robot = dhik.Robot.load(name)
    rng = np.random.default_rng(7)
    for i, q_true in enumerate(random_q(robot, rng, cases(20))):
        target = reference_fk(robot, q_true)
        # the 7-DoF closed form holds joint 3 at its start value: start at the generating q
        q0 = q_true if name == "iiwa7" else (random_q(robot, rng) if i % 2 else None)
        s = robot.ik_all(target, q0)
        assert s.ok and s.method == "closed_form" and s.complete, (name, i, s)
        check_solutions(robot, s, target, q0)
        assert contains(robot, s, q_true), (name, i)
        assert 1 <= s.distinct <= 8


def test_the_held_joint_of_a_seven_dof_arm():
    robot = dhik.Robot.load("iiwa7")
    rng = np.random.default_rng(3)
    for q_true in random_q(robot, rng, cases(10)):
        target = reference_fk(robot, q_true)
        for joint in (1, 2, 3):
            s = robot.ik_all(target, hold_joint=joint, hold_value=q_true[joint - 1])
            assert s.method == "closed_form" and s.ok, (joint, s)
            check_solutions(robot, s, target, None)
            np.testing.assert_allclose(s.q[:, joint - 1], q_true[joint - 1], atol=1e-12)
            assert contains(robot, s, q_true)
            r = robot.ik(target, solver="auto", hold_joint=joint, hold_value=q_true[joint - 1], **EXACT)
            assert r.ok and r.iterations == 0
            np.testing.assert_allclose(r.q, s.q[s.nearest()], rtol=0, atol=1e-10)
        # by default joint 3 is held at its value in q0
        s = robot.ik_all(target, q0=q_true)
        np.testing.assert_allclose(s.q[:, 2], q_true[2], atol=1e-12)


def reference_arm_angle(robot, q):
    """The iiwa's arm angle from numpy's D-H frames: shoulder, elbow and wrist at frames 1, 3 and 5."""
    frames = reference_frames(robot, q)
    s, e, w = (frames[k][:3, 3] for k in (1, 3, 5))
    z = frames[0][:3, 2]
    n = (w - s) / np.linalg.norm(w - s)
    u = z - z.dot(n) * n
    u /= np.linalg.norm(u)
    return float(np.arctan2((e - s).dot(np.cross(n, u)), (e - s).dot(u)))


def test_the_arm_angle_of_a_seven_dof_arm():
    robot = dhik.Robot.load("iiwa7")
    assert robot.has_arm_angle and not dhik.Robot.load("panda").has_arm_angle
    rng = np.random.default_rng(5)
    for q_true in random_q(robot, rng, cases(10)):
        psi = robot.arm_angle(q_true)
        assert abs(np.angle(np.exp(1j * (psi - reference_arm_angle(robot, q_true))))) < 1e-9
        target = reference_fk(robot, q_true)
        s = robot.ik_all(target, arm_angle=psi)
        assert s.method == "closed_form" and s.ok and s.complete, s
        check_solutions(robot, s, target, None)
        assert contains(robot, s, q_true)
        assert s.distinct <= 8
        for q in s.q:
            assert abs(np.angle(np.exp(1j * (robot.arm_angle(q) - psi)))) < 1e-9
        r = robot.ik(target, solver="auto", arm_angle=psi, **EXACT)
        assert r.ok and r.iterations == 0
        np.testing.assert_allclose(r.q, s.q[s.nearest()], rtol=0, atol=1e-10)
    q = np.array([0.4, 0.7, 0.3, 0.0, 0.3, 0.5, 0.2])  # a stretched elbow: no triangle
    assert np.isnan(robot.arm_angle(q))
    # Many at once, as the one-by-one values; a constant arm angle in a batch, for auto.
    qs = random_q(robot, rng, 20)
    many = robot.arm_angle(qs)
    assert many.shape == (20,) and isinstance(robot.arm_angle(qs[0]), float)
    np.testing.assert_array_equal(many, [robot.arm_angle(x) for x in qs])
    targets = np.array([reference_fk(robot, x) for x in qs])
    b = robot.ik_batch(targets, solver="auto", arm_angle=0.4, **EXACT)
    closed = np.flatnonzero(b.ok & (b.iterations == 0))
    assert len(closed) >= 10, b.iterations
    for i in closed:
        assert abs(np.angle(np.exp(1j * (robot.arm_angle(b.q[i]) - 0.4)))) < 1e-9
    # Where the limits rule the arm angle out, auto says so (lm cannot hold it), rather than
    # answering another arm angle's solution.
    unreachable = dhik.STATUS_NAMES.index("unreachable")
    for i in np.flatnonzero(~b.ok):
        assert b.status[i] == unreachable and b.iterations[i] == 0, (b.status[i], b.iterations[i])
        assert robot.ik_all(targets[i], arm_angle=0.4, copies=False).nearest() is None
    assert len(closed) + np.count_nonzero(~b.ok) == 20
    with pytest.raises(ValueError, match="has no arm angle"):
        dhik.Robot.load("ur5").arm_angle(np.zeros(6))
    with pytest.raises(ValueError, match="robot 'ur5' has no arm angle"):
        dhik.Robot.load("ur5").ik_all(np.eye(4), arm_angle=0.5)
    with pytest.raises(ValueError, match=r"q must have shape \(7,\)"):
        robot.arm_angle(np.zeros(6))
    with pytest.raises(ValueError, match="arm_angle must be finite"):
        robot.ik_all(reference_fk(robot, q), arm_angle=np.nan)
    with pytest.raises(ValueError, match="give it or hold_joint"):
        robot.ik_all(reference_fk(robot, q), arm_angle=0.5, hold_joint=2)


def test_ik_batch_with_auto_takes_each_targets_redundancy():
    robot = dhik.Robot.load("iiwa7")
    rng = np.random.default_rng(17)
    qs = random_q(robot, rng, cases(40))
    targets = np.array([reference_fk(robot, q) for q in qs])
    psi = robot.arm_angle(qs)  # each target at its own generating configuration's arm angle
    b = robot.ik_batch(targets, solver="auto", arm_angle=psi, **EXACT)
    assert b.ok.all() and (b.iterations == 0).all(), (b.status, b.iterations)
    for i, q in enumerate(b.q):
        assert abs(np.angle(np.exp(1j * (robot.arm_angle(q) - psi[i])))) < 1e-9
        r = robot.ik(targets[i], solver="auto", arm_angle=psi[i], **EXACT)  # one by one: the same answer
        np.testing.assert_array_equal(r.q, q)
    # A held joint's value per target: joint 3 at each generating value.
    h = robot.ik_batch(targets, solver="auto", hold_value=qs[:, 2], **EXACT)
    assert h.ok.all()
    np.testing.assert_allclose(h.q[:, 2], qs[:, 2], rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match=r"arm_angle\[1\] must be finite"):
        robot.ik_batch(targets[:3], solver="auto", arm_angle=[0.1, np.nan, 0.2])
    with pytest.raises(ValueError, match=r"\(3,\) for 3 targets"):
        robot.ik_batch(targets[:3], solver="auto", arm_angle=[0.1, 0.2])
    with pytest.raises(TypeError, match="unexpected keyword argument 'arm_angle'"):
        robot.ik_batch(targets[:3], solver="lm", arm_angle=[0.1, 0.2, 0.3])
    # ik and ik_batch check auto's arm angle as ik_all does.
    with pytest.raises(ValueError, match="robot 'ur5' has no arm angle"):
        dhik.Robot.load("ur5").ik(np.eye(4), solver="auto", arm_angle=0.5)
    # hold_value without hold_joint where no joint is held by default (a 6-DoF arm, or the panda) is
    # refused, not ignored: joint 3 would come back anywhere. So is a joint the robot lacks.
    for name in ("ur5", "panda"):
        other = dhik.Robot.load(name)
        pose = reference_fk(other, other.mid_configuration())
        n = other.dof
        with pytest.raises(ValueError, match=f"robot '{name}' holds no joint by default"):
            other.ik(pose, solver="auto", hold_value=0.3)
        with pytest.raises(ValueError, match=f"robot '{name}' has {n} joints: hold_joint is 1 to {n}, got {n + 1}"):
            other.ik(pose, solver="auto", hold_joint=n + 1)
        with pytest.raises(ValueError, match=f"robot '{name}' holds no joint by default"):
            other.ik_batch(pose[None], solver="auto", hold_value=[0.3])
        with pytest.raises(ValueError, match=f"robot '{name}' holds no joint by default"):
            other.ik_all(pose, hold_value=0.3)
        with pytest.raises(ValueError, match=f"robot '{name}' has {n} joints"):
            other.ik_all_batch(pose[None], hold_joint=n + 1)
    with pytest.raises(ValueError, match="give it or hold_joint"):
        robot.ik(targets[0], solver="auto", arm_angle=0.5, hold_value=0.2)


def test_a_joint_held_where_no_closed_form_holds_one():
    """The panda (no closed form): a held joint is held by lm's restarts, through all five entry
    points. Every solution has the joint exactly at its value and reaches the target; the
    generating configuration is among ik_all's; without hold_value the joint stays at q0's value."""
    robot = dhik.Robot.load("panda")
    rng = np.random.default_rng(23)
    qs = random_q(robot, rng, cases(4))
    targets = np.stack([reference_fk(robot, q) for q in qs])
    for i, q_true in enumerate(qs):
        v = q_true[6]
        s = robot.ik_all(targets[i], hold_joint=7, hold_value=v, copies=False, max_attempts=100, **EXACT)
        assert s.method == "numerical" and not s.complete and s.ok and len(s) >= 1, s
        assert np.all(s.q[:, 6] == v), s.q[:, 6] - v
        for q in s.q:
            assert fk_deviation(robot, q, targets[i]) <= 1e-9
        assert np.abs(s.q - q_true).max(axis=1).min() < 1e-6, "the generating configuration"
        r = robot.ik(targets[i], solver="auto", hold_joint=7, hold_value=v, **EXACT)
        assert r.ok and r.q[6] == v and fk_deviation(robot, r.q, targets[i]) <= 1e-6, r
        # No hold_value: the joint's value in q0.
        start = robot.mid_configuration()
        start[6] = v
        r0 = robot.ik(targets[i], start, solver="auto", hold_joint=7, **EXACT)
        assert r0.ok and r0.q[6] == v, r0
    b = robot.ik_batch(targets, solver="auto", hold_joint=7, hold_value=qs[:, 6], **EXACT)
    assert b.ok.all()
    np.testing.assert_array_equal(b.q[:, 6], qs[:, 6])
    ab = robot.ik_all_batch(targets, hold_joint=7, hold_value=qs[:, 6], copies=False, max_attempts=100, **EXACT)
    assert np.all(np.diff(ab.offsets) >= 1)
    np.testing.assert_array_equal(ab.q[:, 6], qs[ab.target, 6])
    # A 6-DoF arm with a joint held rarely reaches a full pose: honest statuses, no solution.
    ur5 = dhik.Robot.load("ur5")
    t = reference_fk(ur5, ur5.mid_configuration() + 0.3)
    none = ur5.ik_all(t, hold_joint=2, hold_value=1.0, max_attempts=5)
    assert none.method == "numerical" and len(none) == 0 and not none.ok


def test_an_arm_without_a_closed_form_is_solved_numerically():
    robot = dhik.Robot.load("panda")
    rng = np.random.default_rng(11)
    for i, q_true in enumerate(random_q(robot, rng, cases(5))):
        target = reference_fk(robot, q_true)
        s = robot.ik_all(target, seed=i, max_attempts=20, **EXACT)
        assert s.method == "numerical" and s.kinematic_class == "general"
        assert not s.complete and s.ok and len(s) >= 1 and 1 <= s.attempts <= 20 and s.iterations > 0
        for q in s.q:
            assert fk_deviation(robot, q, target) <= 1e-6
        assert s.distinct == len(np.unique(s.family)) and np.all(s.branch == 0)
        # the same seed, the same set (an iteration budget, not a time budget)
        np.testing.assert_array_equal(robot.ik_all(target, seed=i, max_attempts=20, **EXACT).q, s.q)


def test_the_auto_solver_answers_the_nearest_solution():
    robot = dhik.Robot.load("ur5")
    rng = np.random.default_rng(99)
    for q_true in random_q(robot, rng, cases(30)):
        target = reference_fk(robot, q_true)
        q0 = random_q(robot, rng)
        r = robot.ik(target, q0, solver="auto")
        s = robot.ik_all(target, q0)
        assert r.ok and r.iterations == 0 and r.attempts == 1 and r.within_limits
        np.testing.assert_allclose(r.q, s.q[s.nearest()], rtol=0, atol=1e-10)
        # no solution within the limits is nearer q0 than the answer
        assert np.linalg.norm(r.q - q0) <= s.distance[s.within_limits].min() + 1e-9
        assert fk_deviation(robot, r.q, target) <= 1e-9
    # a quaternion target is the same target
    t = robot.fk(q_true)
    by_quaternion = robot.ik((t[:3, 3], quaternion_wxyz(t[:3, :3])), q0, solver="auto")
    np.testing.assert_allclose(by_quaternion.q, robot.ik(t, q0, solver="auto").q, atol=1e-9)
    np.testing.assert_allclose(robot.ik_all((t[:3, 3], quaternion_wxyz(t[:3, :3])), q0).q,
                               robot.ik_all(t, q0).q, atol=1e-9)


def test_auto_falls_back_to_lm():
    panda = dhik.Robot.load("panda")
    t = panda.fk(random_q(panda, np.random.default_rng(1)))
    auto = panda.ik(t, solver="auto", seed=3, **EXACT)
    lm = panda.ik(t, solver="lm", seed=3, **EXACT)
    assert auto.ok and auto.iterations > 0
    np.testing.assert_array_equal(auto.q, lm.q)
    assert auto.iterations == lm.iterations
    # masked weights leave the closed form too: lm answers, with its iterations
    ur5 = dhik.Robot.load("ur5")
    w = [1, 1, 1, 0, 0, 0]
    t = ur5.fk(np.full(6, 0.4))
    auto = ur5.ik(t, solver="auto", weights=w, **EXACT)
    np.testing.assert_array_equal(auto.q, ur5.ik(t, weights=w, **EXACT).q)
    assert auto.iterations > 0
    # lm's options pass through to the fallback
    assert ur5.ik(t, solver="auto", weights=w, threads=2, centring=0.0, **EXACT).ok


@pytest.mark.parametrize("name", ["ur5", "puma560", "iiwa7", "panda"])
def test_a_batch_with_auto_is_a_loop_of_ik(name):
    robot = dhik.Robot.load(name)
    rng = np.random.default_rng(5)
    targets = robot.fk(random_q(robot, rng, cases(40)))
    q0 = random_q(robot, rng)
    for threads in (1, 2):
        b = robot.ik_batch(targets, q0, solver="auto", threads=threads, seed=4, **EXACT)
        assert b.ok.all()
        for i, t in enumerate(targets):
            r = robot.ik(t, q0, solver="auto", seed=dhik.batch_random_seed(4, i), **EXACT)
            np.testing.assert_array_equal(b.q[i], r.q)
            assert b.iterations[i] == r.iterations
        if name in ("ur5", "puma560"):  # every target is in the closed form's reach within the limits
            assert np.all(b.iterations == 0)
        elif name == "iiwa7":  # with joint 3 held at q0's value some have no solution within the limits: lm
            assert np.mean(b.iterations == 0) > 0.5
        else:
            assert np.all(b.iterations > 0)
    # the held joint passes through a batch too
    if name == "iiwa7":
        b = robot.ik_batch(targets, solver="auto", hold_joint=1, hold_value=0.25, **EXACT)
        assert np.all(b.q[b.iterations == 0, 0] == 0.25) and (b.iterations == 0).any()


ALL_FIELDS = ("q", "within_limits", "position_error", "orientation_error", "distance", "singular", "branch",
              "family", "free_joints")


def check_all_batch_against_ik_all(robot, b, targets, q0, **options):
    """Every target's rows of an AllBatchResult are Robot.ik_all's set of that target, bit for bit."""
    n = len(targets)
    assert len(b) == n and b.offsets.shape == (n + 1,) and b.offsets[0] == 0
    assert np.all(np.diff(b.offsets) >= 0) and b.offsets[-1] == len(b.target) == b.q.shape[0]
    assert b.q.shape[1] == robot.dof and b.branch.shape == (len(b.target), 3)
    for i, t in enumerate(targets):
        per = {k: (v[i] if isinstance(v, np.ndarray) and v.ndim == 1 and k in ("hold_value", "arm_angle") else v)
               for k, v in options.items()}
        per["seed"] = dhik.batch_random_seed(options.get("seed", 0), i)  # as ik_batch seeds target i
        alone = robot.ik_all(t, None if q0 is None else (q0[i] if np.ndim(q0) == 2 else q0), **per)
        rows = b.solutions(i)
        assert np.all(b.target[b.offsets[i]:b.offsets[i + 1]] == i)
        for field in ALL_FIELDS:
            np.testing.assert_array_equal(rows[field], getattr(alone, field), err_msg=f"{field} of target {i}")
        assert dhik.STATUS_NAMES[b.status[i]] == alone.status and b.ok[i] == alone.ok
        assert dhik.METHOD_NAMES[b.method[i]] == alone.method
        assert b.complete[i] == alone.complete and b.distinct[i] == alone.distinct
        assert b.truncated[i] == alone.truncated and dhik.INPUT_ERROR_NAMES[b.input_error[i]] == alone.input_error


@pytest.mark.parametrize("name", ["puma560", "ur5", "stanford", "scara"])
def test_a_batch_of_every_solution_is_a_loop_of_ik_all(name):
    robot = dhik.Robot.load(name)
    rng = np.random.default_rng(8)
    qs = random_q(robot, rng, cases(24))
    targets = np.array([reference_fk(robot, q) for q in qs])
    targets[3, :3, 3] = [9.0, 0.0, 0.0]  # beyond reach
    starts = random_q(robot, rng, len(targets))
    for threads in (1, 2):
        b = robot.ik_all_batch(targets, starts, threads=threads, copies=(name != "ur5"))
        check_all_batch_against_ik_all(robot, b, targets, starts, copies=(name != "ur5"))
        # beyond reach within the limits (stanford's prismatic joint reaches it outside them)
        assert dhik.STATUS_NAMES[b.status[3]] == "unreachable" and b.complete[3]
        assert not b.solutions(3)["within_limits"].any() and (b.offsets[4] == b.offsets[3]) == (name != "stanford")
        for i, q in enumerate(qs):  # the generating configuration is among its target's rows
            if i != 3:
                rows = b.solutions(i)["q"]
                assert np.abs(wrapped_difference(robot, rows, q)).max(axis=1).min() < 1e-7, (name, i)
                assert fk_deviation(robot, rows[0], targets[i]) < 1e-9
    # (N, 7) rows as the 4 x 4s; one start for all; a copy through pickle
    xyzq = np.array([np.concatenate([t[:3, 3], quaternion_wxyz(t[:3, :3])]) for t in targets])
    c = robot.ik_all_batch(xyzq, starts[0], copies=False)
    d = robot.ik_all_batch(targets, starts[0], copies=False)
    np.testing.assert_array_equal(c.offsets, d.offsets)
    np.testing.assert_allclose(c.q, d.q, rtol=0, atol=1e-9)
    e = pickle.loads(pickle.dumps(d))
    for field in ALL_FIELDS + ("target", "offsets", "status", "method", "complete", "distinct", "time_us"):
        np.testing.assert_array_equal(getattr(e, field), getattr(d, field))
    assert repr(e).startswith(f"AllBatchResult({len(targets)} targets, ")


def test_a_batch_of_every_solution_grows_its_rows_across_chunks():
    # With copies, sets are solved 64 targets at a time and the rows' room grows after each chunk to
    # the total projected from the rows so far: here the first chunk has none (unreachable targets),
    # the next ones ur5's 128 to 512 copies a target.
    robot = dhik.Robot.load("ur5")
    rng = np.random.default_rng(12)
    far = np.repeat(np.eye(4)[None], 64, axis=0)
    far[:, 0, 3] = 9.0
    reachable = np.array([reference_fk(robot, q) for q in random_q(robot, rng, 86)])
    targets = np.concatenate([far, reachable])
    for threads in (1, 2):
        b = robot.ik_all_batch(targets, threads=threads)
        assert np.all(np.diff(b.offsets)[:64] == 0) and np.all(np.diff(b.offsets)[64:] >= 128)
        check_all_batch_against_ik_all(robot, b, targets, None)


def test_a_batch_of_every_solution_on_an_arm_without_a_closed_form():
    robot = dhik.Robot.load("panda")  # seeded lm restarts, iterations only: the same sets on any thread
    targets = np.array([reference_fk(robot, q) for q in random_q(robot, np.random.default_rng(10), cases(6))])
    options = dict(copies=False, budget_ms=0, max_iterations=3000, max_attempts=12, seed=5)
    b = robot.ik_all_batch(targets, threads=2, **options)
    check_all_batch_against_ik_all(robot, b, targets, None, **options)
    assert all(dhik.METHOD_NAMES[m] == "numerical" for m in b.method) and not b.complete.any()
    assert b.ok.all() and np.all(b.distinct >= 1)


def test_a_batch_of_every_solution_takes_an_arm_angle_per_target():
    robot = dhik.Robot.load("iiwa7")
    rng = np.random.default_rng(9)
    qs = random_q(robot, rng, cases(16))
    targets = np.array([reference_fk(robot, q) for q in qs])
    psi = np.array([robot.arm_angle(q) for q in qs])
    b = robot.ik_all_batch(targets, arm_angle=psi, copies=False, threads=2)
    check_all_batch_against_ik_all(robot, b, targets, None, arm_angle=psi, copies=False)
    for i, q in enumerate(qs):
        rows = b.solutions(i)["q"]
        assert dhik.METHOD_NAMES[b.method[i]] == "closed_form" and b.complete[i]
        assert np.abs(wrapped_difference(robot, rows, q)).max(axis=1).min() < 1e-7, i  # its own arm angle held
        for x in rows:
            assert abs(np.angle(np.exp(1j * (robot.arm_angle(x) - psi[i])))) < 1e-9
    # a held joint's value per target; one value for all
    values = qs[:, 1]
    h = robot.ik_all_batch(targets, hold_joint=2, hold_value=values, copies=False)
    check_all_batch_against_ik_all(robot, h, targets, None, hold_joint=2, hold_value=values, copies=False)
    assert np.all(h.q[:, 1] == values[h.target])
    one = robot.ik_all_batch(targets, hold_joint=2, hold_value=0.3, copies=False)
    assert np.all(one.q[:, 1] == 0.3)
    with pytest.raises(ValueError, match=r"arm_angle\[2\] must be finite, got nan"):
        robot.ik_all_batch(targets, arm_angle=np.where(np.arange(len(targets)) == 2, np.nan, 0.1))
    with pytest.raises(ValueError, match="arm_angle"):
        robot.ik_all_batch(targets, arm_angle=np.zeros(len(targets) + 1))
    with pytest.raises(ValueError, match="give it or hold_joint"):
        robot.ik_all_batch(targets, arm_angle=psi, hold_value=0.2)
    with pytest.raises(ValueError, match="robot 'ur5' has no arm angle"):
        dhik.Robot.load("ur5").ik_all_batch(np.eye(4)[None], arm_angle=[0.5])


def test_a_batch_of_every_solution_reports_bad_targets_and_shapes():
    robot = dhik.Robot.load("puma560")
    targets = np.repeat(reference_fk(robot, np.zeros(6))[None], 4, axis=0)
    targets[1, 0, 3] = np.nan
    targets[2, 3, :] = [0, 0, 1, 1]  # bottom row not 0 0 0 1
    b = robot.ik_all_batch(targets)
    names = [dhik.STATUS_NAMES[s] for s in b.status]
    assert names == ["converged", "invalid_input", "invalid_input", "converged"], names
    assert [dhik.INPUT_ERROR_NAMES[e] for e in b.input_error[1:3]] == ["target_not_finite", "target_not_rotation"]
    assert list(np.diff(b.offsets)[1:3]) == [0, 0] and len(b.solutions(-1)["q"]) == np.diff(b.offsets)[3]
    empty = robot.ik_all_batch(np.zeros((0, 4, 4)))
    assert len(empty) == 0 and empty.q.shape == (0, 6) and list(empty.offsets) == [0]
    with pytest.raises(ValueError, match=r"\(N, 4, 4\) or \(N, 7\)"):
        robot.ik_all_batch(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="q0"):
        robot.ik_all_batch(targets, np.zeros(5))
    with pytest.raises(IndexError, match="out of range"):
        b.solutions(4)
    with pytest.raises(ValueError, match="threads"):
        robot.ik_all_batch(targets, threads=-1)


def test_an_unreachable_target_gives_a_complete_empty_set():
    robot = dhik.Robot.load("puma560")
    t = np.eye(4)
    t[:3, 3] = (3, 0, 0)
    s = robot.ik_all(t)
    assert s.status == "unreachable" and not s.ok and not s and len(s) == 0
    assert s.complete and s.method == "closed_form" and s.nearest() is None
    assert s.q.shape == (0, 6) and s.branch.shape == (0, 3)


@pytest.mark.parametrize("name", ["stanford", "iiwa7"])
def test_solutions_outside_the_limits_come_last(name):
    robot = dhik.Robot.load(name)
    rng = np.random.default_rng(12)
    outside = 0
    for q_true in random_q(robot, rng, cases(30)):
        target = reference_fk(robot, q_true)
        s = robot.ik_all(target, q_true)
        check_solutions(robot, s, target, q_true)
        assert s.ok and s.distance[0] <= 1e-7  # the generating q is the nearest within the limits
        outside += int((~s.within_limits).sum())
    assert outside > 0  # the limits (+-170 deg, the Stanford arm's 0.3-1.27 m boom) cut some


def test_repr_and_pickle():
    robot = dhik.Robot.load("ur5")
    s = robot.ik_all(robot.fk(np.full(6, 0.3)), copies=False)
    text = repr(s)
    assert text.startswith("IkSolutions(status='converged', 8 solutions (8 distinct, 8 within the limits), "
                           "method='closed_form', kinematic_class='three_parallel', complete=True"), text
    assert "q[0]=[" in text
    copy = pickle.loads(pickle.dumps(s))
    for name in ("q", "within_limits", "position_error", "orientation_error", "distance", "singular", "branch",
                 "family", "free_joints"):
        np.testing.assert_array_equal(getattr(copy, name), getattr(s, name), err_msg=name)
    for name in ("status", "ok", "method", "kinematic_class", "complete", "truncated", "distinct", "time_us",
                 "input_error", "message", "iterations", "attempts"):
        assert getattr(copy, name) == getattr(s, name), name
    assert len(copy) == 8 and copy.nearest() == 0
    bad = robot.ik_all(np.full((4, 4), np.nan))
    assert "input_error='target_not_finite'" in repr(bad)
    assert pickle.loads(pickle.dumps(bad)).message == bad.message
    with pytest.raises(ValueError, match="not the state"):
        dhik._restore("IkSolutions", (2,))


def test_invalid_numbers_are_invalid_input():
    robot = dhik.Robot.load("ur5")
    t = robot.fk(np.zeros(6))

    def invalid(s, reason, words):
        assert s.status == "invalid_input" and not s.ok and len(s) == 0, s
        assert s.input_error == reason and words in s.message, (s.input_error, s.message)
        assert s.nearest() is None

    nan_target = t.copy()
    nan_target[0, 3] = np.nan
    invalid(robot.ik_all(nan_target), "target_not_finite", "NaN")
    bottom = t.copy()
    bottom[3] = (0, 0, 1, 1)
    invalid(robot.ik_all(bottom), "target_not_rotation", "bottom row")
    invalid(robot.ik_all(np.diag([1.0, 1, -1, 1])), "target_not_rotation", "det")
    invalid(robot.ik_all(([0, 0, 0.5], [2, 0, 0, 0])), "target_not_rotation", "norm 2")
    invalid(robot.ik_all(t, np.full(6, np.nan)), "start_not_finite", "start")
    invalid(robot.ik_all(t, tol=0), "tolerance", "tolerances")
    invalid(robot.ik_all(t, max_iterations=-1), "budget", "max_iterations")
    ok = robot.ik_all(t)
    assert ok.input_error == "none" and ok.message == ""


def test_wrong_arguments_raise():
    robot = dhik.Robot.load("ur5")
    t = robot.fk(np.zeros(6))
    with pytest.raises(ValueError, match=r"target must have shape \(4, 4\).*, got \(3, 3\)"):
        robot.ik_all(np.eye(3))
    with pytest.raises(ValueError, match=r"target position must have shape \(3,\), got \(2,\)"):
        robot.ik_all(([0, 0], [1, 0, 0, 0]))
    with pytest.raises(ValueError, match=r"q0 must have shape \(6,\) for ur5, got \(7,\)"):
        robot.ik_all(t, np.zeros(7))
    with pytest.raises(ValueError, match=r"robot 'ur5' has 6 joints: hold_joint is 1 to 6, got 7"):
        robot.ik_all(t, hold_joint=7)
    with pytest.raises(ValueError, match=r"hold_joint must be in \[1, 32\], got 0"):
        robot.ik(t, solver="auto", hold_joint=0)
    with pytest.raises(ValueError, match="hold_value must be finite"):
        robot.ik_all(t, hold_value=np.inf)
    with pytest.raises(TypeError, match="hold_value must be a number"):
        robot.ik_batch(t[None], solver="auto", hold_value="1")
    with pytest.raises(ValueError, match=r"max_attempts must be in \[1, "):
        robot.ik_all(t, max_attempts=0)
    with pytest.raises(TypeError, match="seed must be an integer"):
        robot.ik_all(t, seed=1.5)
    with pytest.raises(TypeError):
        robot.ik_all(t, None, 1e-6)  # the options are keyword-only
    with pytest.raises(TypeError, match="unexpected keyword argument 'hold_joint'.*solver 'lm' takes"):
        robot.ik(t, solver="lm", hold_joint=1)
    with pytest.raises(TypeError, match="unexpected keyword argument 'candidates'.*solver 'auto' takes.*hold_joint"):
        robot.ik(t, solver="auto", candidates=4)


def test_concurrent_callers_get_their_own_buffers():
    robot = dhik.Robot.load("ur5")
    targets = robot.fk(random_q(robot, np.random.default_rng(8), 30))
    expected = [robot.ik_all(t).q for t in targets]
    failures = []

    def run():
        for _ in range(5):
            for t, q in zip(targets, expected):
                if not np.array_equal(robot.ik_all(t).q, q):
                    failures.append("ik_all")

    run_in_threads([run] * 4)
    assert failures == []


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_solves_every_solution():
    robot = dhik.Robot.load("puma560")
    t = robot.fk(np.full(6, 0.5))
    expected = robot.ik_all(t).q  # the parent's cached workspace exists now
    expect_forked_child_passes(lambda: np.array_equal(robot.ik_all(t).q, expected), "ik_all")
