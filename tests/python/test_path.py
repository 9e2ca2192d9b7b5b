"""Robot.path, Robot.line and Robot.branch_of: paths with a known continuous solution (joint-space
segments, their poses by the numpy FK reference) followed without jumps, paths through a
singularity or a limit refused with the waypoint, the reason and the joint; lines and branch labels
against numpy; shapes, invalid input, pickling, the GIL released."""

import pickle

import numpy as np
import pytest

import dhik
from conftest import cases, expect_gil_released, pose_error, reference_fk, rotation_angle, run_in_threads

DEG = np.pi / 180
TIGHT = {"tol": 1e-9, "angle_tol": 1e-9}


def joint_segment(robot, rng, points, margin=10 * DEG, spread=30 * DEG):
    """As tests/test_path.cpp: a configuration `margin` inside the limits ([-pi, pi] for continuous
    joints), a second at most `spread` per joint away, `points` configurations between them."""
    lower = np.where(np.isfinite(robot.lower), robot.lower + margin, -np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper - margin, np.pi)
    a = rng.uniform(lower, upper)
    b = np.clip(a + rng.uniform(-spread, spread, size=robot.dof), lower, upper)
    return a + (b - a) * np.linspace(0, 1, points)[:, None]


def reference_poses(robot, qs):
    return np.array([reference_fk(robot, q) for q in qs])


def largest_step(qs):
    return float(np.abs(np.diff(qs, axis=0)).max())


def assert_reaches(robot, p, poses, tol=1e-6):
    """Every point's q puts the tool (by the numpy FK) at its waypoint."""
    assert p.q.shape == (len(p), robot.dof)
    for k in range(len(p)):
        position, orientation = pose_error(poses[k], reference_fk(robot, p.q[k]))
        assert position <= tol and orientation <= tol, (k, position, orientation)
        assert p.position_error[k] <= tol and p.orientation_error[k] <= tol, k


@pytest.mark.parametrize("name", ["ur5", "stanford"])
def test_a_non_redundant_arm_follows_the_generating_path(name):
    robot = dhik.Robot.load(name)
    rng = np.random.default_rng(31)
    for _ in range(cases(6)):
        qs = joint_segment(robot, rng, 50)
        poses = reference_poses(robot, qs[1:])
        p = robot.path(poses, qs[0], **TIGHT)
        if not p.ok and np.linalg.svd(robot.jacobian(qs[p.failed_index + 1]), compute_uv=False).min() < 0.01:
            # The generating path crosses a singularity (the Stanford arm's q2 = 0: about 1 segment in
            # 100): lm may not converge there within its 40 iterations per pose; then it says so.
            assert p.status == "discontinuous" and p.issue != "none" and p.message, p
            assert_reaches(robot, p, poses)
            continue
        assert p.ok and bool(p) and p.status == "complete", p
        assert len(p) == 49 and p.failed_index is None and p.issue == "none" and p.joint is None
        assert p.message == "" and p.iterations > 0 and p.time_us > 0
        assert_reaches(robot, p, poses)
        # The same configurations as the generating ones (near a singularity q is pinned only to the
        # pose error over the smallest singular value).
        for k in range(len(p)):
            sigma = np.linalg.svd(robot.jacobian(qs[k + 1]), compute_uv=False).min()
            assert np.abs(p.q[k] - qs[k + 1]).max() <= max(1e-6, 1e-8 / sigma), k
        generating = largest_step(qs)
        assert (p.max_step <= 3 * generating).all(), (p.max_step.max(), generating)
        # max_step is the largest joint step from the previous point, measured against the step each
        # joint is allowed: 5 deg (revolute) or 5 mm (the Stanford arm's boom); rad and m are not
        # compared. max_step_joint is its joint. A step is split where it exceeds its allowance.
        steps = np.abs(np.diff(np.vstack([qs[:1], p.q]), axis=0))
        limit = np.where(np.array(robot.joint_types) == "revolute", 5 * DEG, 5e-3)
        largest = (steps / limit).argmax(axis=1)
        np.testing.assert_array_equal(p.max_step_joint, largest)
        np.testing.assert_allclose(p.max_step, steps[np.arange(len(steps)), largest], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(p.subdivisions > 0, (steps > limit).any(axis=1))
        np.testing.assert_array_equal(p.point_status, dhik.STATUS_NAMES.index("converged"))
        np.testing.assert_array_equal(p.branch, 0)  # no labels asked for


def test_a_redundant_arm_reaches_every_pose():
    robot = dhik.Robot.load("iiwa7")
    rng = np.random.default_rng(32)
    trials = followed = 0
    for secondary in ("near_start", "mid_limits", "manipulability"):
        for _ in range(cases(3)):
            qs = joint_segment(robot, rng, 50)
            poses = reference_poses(robot, qs[1:])
            p = robot.path(poses, qs[0], secondary=secondary)
            trials += 1
            followed += p.ok
            if not p.ok:
                # The tool tracked with the smallest steps can drift in the null space away from the
                # generating path, into a limit or a singularity (as in tests/test_path.cpp); then it
                # says where and why.
                assert p.status == "discontinuous" and p.issue != "none" and p.message, p
                assert len(p) == p.failed_index
            assert_reaches(robot, p, poses)
            # No jump: a step above the maximum only where it was split into smaller ones.
            assert (p.max_step[p.subdivisions == 0] <= 5 * DEG + 1e-12).all()
            assert robot.within_limits(p.q).all()
    assert followed >= trials * 9 // 10, (followed, trials)


def test_the_secondary_goal_moves_the_null_space():
    robot = dhik.Robot.load("iiwa7")
    qs = joint_segment(robot, np.random.default_rng(11), 100, margin=0.2, spread=0.5)
    poses = reference_poses(robot, qs[1:])
    near = robot.path(poses, qs[0])
    mid = robot.path(poses, qs[0], secondary="mid_limits")
    assert near.ok and mid.ok
    def centred(q):  # the limits are symmetric about 0
        return float(np.sum((q / robot.upper) ** 2))

    assert centred(mid.q[-1]) < centred(near.q[-1])
    assert_reaches(robot, mid, poses)


def test_the_arm_angle_held_brings_a_closed_path_back():
    robot = dhik.Robot.load("iiwa7")
    qs = joint_segment(robot, np.random.default_rng(12), 60, margin=0.3, spread=0.4)
    poses = reference_poses(robot, np.concatenate([qs[1:], qs[-2::-1]]))  # out and back to qs[0]
    p = robot.path(poses, qs[0], secondary="arm_angle")
    assert p.ok, p
    assert p.iterations == 0  # every pose in closed form
    assert_reaches(robot, p, poses)
    np.testing.assert_allclose(robot.arm_angle(p.q), robot.arm_angle(qs[0]), rtol=0, atol=1e-9)
    np.testing.assert_allclose(p.q[-1], qs[0], rtol=0, atol=1e-9)
    bad = robot.path(poses[:3], np.array([0.3, 0.6, 0.2, 0.0, 0.4, 0.5, 0.1]), secondary="arm_angle")
    assert bad.status == "invalid_input" and "stretched" in bad.message


def puma_wrist_path():
    """puma560's q5 from +20 to -20 deg, the other joints fixed: through the wrist singularity q5 = 0."""
    robot = dhik.Robot.load("puma560")
    a = np.array([10, -40, 30, 15, 20, 5]) * DEG
    b = np.array([10, -40, 30, 15, -20, 5]) * DEG
    qs = a + (b - a) * (np.arange(1, 41) / 40)[:, None]
    return robot, a, b, qs, reference_poses(robot, qs)


def test_a_path_through_the_wrist_singularity_changes_branch_once():
    robot, a, b, qs, poses = puma_wrist_path()
    p = robot.path(poses, a, branch_labels=True, **TIGHT)
    assert p.ok, p
    assert p.branch_changes == 1
    assert p.branch.dtype == np.int8 and p.branch.shape == (40, 3)
    assert p.branch[0, 2] == -p.branch[-1, 2] != 0  # the wrist flips
    assert p.branch[0, 1] == p.branch[-1, 1] and p.branch[0, 0] == p.branch[-1, 0]
    assert np.abs(p.q[-1] - b).max() < 1e-6
    assert_reaches(robot, p, poses)
    # The labels are those of each point's own configuration.
    for k in (0, 10, 30, 39):
        assert tuple(p.branch[k]) == robot.branch_of(p.q[k]), k
    plain = robot.path(poses, a)
    assert plain.ok and plain.branch_changes == 0
    np.testing.assert_array_equal(plain.branch, 0)


def test_keep_branch_stops_at_the_wrist_singularity():
    robot, a, _, qs, poses = puma_wrist_path()
    p = robot.path(poses, a, keep_branch=True, **TIGHT)
    assert p.status == "discontinuous" and not p.ok and not bool(p), p
    assert p.issue == "singularity"
    assert 18 <= p.failed_index <= 21
    assert len(p) == p.failed_index
    assert "branch changes" in p.message and p.message.startswith(f"waypoint {p.failed_index}:")
    for k in range(len(p)):  # followed without a jump up to there, on the generating path
        assert np.abs(p.q[k] - qs[k]).max() < 1e-6, k


def test_a_joint_limit_is_named():
    robot = dhik.Robot.load("stanford")  # joint 1 within +-170 deg
    qs = np.array([[150.0 + k, 30, 0, 20, 40, 10] for k in range(31)]) * DEG
    qs[:, 2] = 0.6  # the prismatic joint, m
    poses = reference_poses(robot, qs[1:])
    p = robot.path(poses, qs[0])
    assert p.status == "discontinuous", p
    assert p.issue == "joint_limit" and p.joint == 0
    assert p.failed_index == 20  # the waypoint at 171 deg (the first is qs[1], at 151)
    assert len(p) == 20 and "limit" in p.message
    np.testing.assert_allclose(p.q, qs[1:21], atol=1e-6)
    assert robot.within_limits(p.q).all()


# A waypoint with no solution at all is unreachable, told of the waypoint itself: subdivided, the
# steps towards it jumped near the workspace's edge (ur5 and puma560: "singularity", joint 3 "would
# jump"), or a sub-step's miss was quoted (iiwa7: "the closest is 0.139 m away" for 99 m).
@pytest.mark.parametrize("name", ["ur5", "puma560", "iiwa7", "panda"])
def test_a_waypoint_out_of_reach_is_unreachable(name):
    robot = dhik.Robot.load(name)
    q = robot.mid_configuration() + 0.1
    for x in (3.0, 100.0):
        pose = robot.fk(q)
        pose[0, 3] = x
        for depth in (0, 8):
            p = robot.path(pose[None], q, max_depth=depth)
            assert p.issue == "unreachable" and p.failed_index == 0, (x, depth, p.issue, p.message)
            # Said in the robot's units (puma560 and ur5: mm and deg).
            value, unit = p.message.split("the closest is ")[1].split()[:2]
            closest = float(value) * {"m": 1.0, "mm": 1e-3}[unit]
            reach = np.linalg.norm(pose[:3, 3] - robot.fk(q)[:3, 3])  # at least the distance to q's pose ...
            assert closest >= x - 2.0 and closest <= reach + 1e-9, (x, depth, p.message)  # ... no arm is 2 m long


def test_large_steps_are_subdivided_or_refused():
    robot = dhik.Robot.load("puma560")
    qs = joint_segment(robot, np.random.default_rng(4), 6, margin=0.2, spread=1.0)
    assert largest_step(qs) > 5 * DEG
    poses = reference_poses(robot, qs[1:])
    p = robot.path(poses, qs[0])
    assert p.ok and p.subdivisions.sum() > 0
    assert np.abs(p.q[-1] - qs[-1]).max() < 1e-6
    assert robot.path(poses, qs[0], max_joint_step=90 * DEG).subdivisions.sum() == 0
    refused = robot.path(poses, qs[0], max_depth=0)
    assert refused.status == "discontinuous" and refused.failed_index is not None and refused.message


def test_a_step_too_large_for_the_depth_is_step_too_large():
    # Refused because the subdivisions ran out, not for a singularity (what it was called).
    robot = dhik.Robot.load("puma560")
    qs = joint_segment(robot, np.random.default_rng(4), 6, margin=0.2, spread=1.0)
    poses = reference_poses(robot, qs[1:])
    refused = robot.path(poses, qs[0], max_depth=0)
    assert refused.status == "discontinuous" and refused.issue == "step_too_large", (refused.issue, refused.message)
    assert refused.failed_index == 0 and len(refused) == 0 and refused.joint is not None
    assert f"joint {refused.joint + 1} would move by" in refused.message, refused.message
    assert "and no subdivision is allowed (a depth of 0)" in refused.message, refused.message
    assert repr(refused).startswith("PathResult(status='discontinuous', 0 points, failed_index=0, "
                                    "issue='step_too_large'"), repr(refused)
    assert pickle.loads(pickle.dumps(refused)).issue == "step_too_large"
    # A step limit far below the steps at the default depth: each halving shrank it, still too large.
    deep = robot.path(poses, qs[0], max_joint_step=1e-3 * DEG)
    assert deep.issue == "step_too_large", (deep.issue, deep.message)
    assert "halved as often as allowed (8 times)" in deep.message, deep.message


def test_a_path_needing_more_subdivisions_than_the_cap_stops_at_the_limit():
    # A fine step with a deep subdivision asked for up to 2**30 poses a waypoint (ur5 moving 0.5 rad
    # at 1e-7 rad steps, depth 24: 13.9 million rows, 15 GB); max_subdivisions caps them.
    robot = dhik.Robot.load("puma560")
    qs = joint_segment(robot, np.random.default_rng(4), 6, margin=0.2, spread=1.0)
    poses = reference_poses(robot, qs[1:])
    free = robot.path(poses, qs[0], max_joint_step=1 * DEG)
    assert free.ok, free.message
    needed = int(free.subdivisions.sum())
    last = int(np.nonzero(free.subdivisions)[0][-1])
    assert needed > 0
    assert robot.path(poses, qs[0], max_joint_step=1 * DEG, max_subdivisions=needed).ok
    capped = robot.path(poses, qs[0], max_joint_step=1 * DEG, max_subdivisions=needed - 1, keep_subdivisions=True)
    assert capped.status == "discontinuous" and capped.issue == "subdivision_limit", (capped.issue, capped.message)
    assert capped.failed_index == last and capped.joint is None
    assert f"the path needs more than {needed - 1} subdivisions" in capped.message, capped.message
    assert pickle.loads(pickle.dumps(capped)).issue == "subdivision_limit"
    with pytest.raises(ValueError, match=r"max_subdivisions must be in \[0, 1000000000\], got -1"):
        robot.path(poses, qs[0], max_subdivisions=-1)


def test_both_pose_layouts_give_the_same_path():
    robot, a, _, _, poses = puma_wrist_path()
    rows = []
    for t in poses:  # x y z qw qx qy qz, the quaternion by Shepperd's method
        r = t[:3, :3]
        w = np.sqrt(max(0.0, 1 + np.trace(r))) / 2
        x = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
        y = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
        z = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
        rows.append([*t[:3, 3], w, x, y, z])
    by_matrix = robot.path(poses, a)
    by_rows = robot.path(np.array(rows), a)
    assert by_matrix.ok and by_rows.ok
    np.testing.assert_allclose(by_rows.q, by_matrix.q, atol=1e-9)


def test_invalid_input_is_a_status():
    robot = dhik.Robot.load("stanford")
    start = np.array([0.1, 0.2, 0.6, 0.1, 0.2, 0.3])
    poses = np.array([reference_fk(robot, start + 0.01 * k) for k in range(1, 5)])

    def invalid(p, words):
        assert p.status == "invalid_input" and not p.ok and len(p) == 0, p
        assert words in p.message, p.message
        assert p.failed_index is None and p.issue == "none" and p.q.shape == (0, 6)

    invalid(robot.path(poses, start[:3]), "start has 3 entries, the robot has 6 joints")
    invalid(robot.path(poses, np.r_[start[:5], 3.0]), "start: joint 6 at 171.887 deg lies outside its limits [-170, 170] deg")
    invalid(robot.path(poses, np.r_[start[:5], np.nan]), "NaN")
    bottom = poses.copy()
    bottom[2, 3] = (0, 0, 1, 1)
    invalid(robot.path(bottom, start), "pose 2 is not a finite rigid transform")
    far = poses.copy()
    far[1, 0, 3] = -1e20
    invalid(robot.path(far, start), "pose 1 is more than 1e9 m away")
    scaled = poses.copy()
    scaled[1, :3, :3] *= 2
    invalid(robot.path(scaled, start), "pose 1 is not a finite rigid transform")
    nan = poses.copy()
    nan[3, 0, 3] = np.nan
    invalid(robot.path(nan, start), "pose 3 is not")
    rows = np.zeros((2, 7))
    rows[:, 3] = (1, 2)  # the second quaternion has norm 2
    invalid(robot.path(rows, start), "pose 1 is not")
    empty = robot.path(np.zeros((0, 4, 4)), start)
    assert empty.ok and len(empty) == 0


def test_wrong_shapes_and_options_raise():
    robot = dhik.Robot.load("ur5")
    start = np.full(6, 0.3)
    poses = robot.fk(start)[None]
    with pytest.raises(ValueError, match=r"poses must have shape \(N, 4, 4\) or \(N, 7\).*, got \(3, 3\)"):
        robot.path(np.eye(3), start)
    with pytest.raises(ValueError, match=r"poses must have shape .*, got \(2, 6\)"):
        robot.path(np.zeros((2, 6)), start)
    with pytest.raises(ValueError, match=r"start must have shape \(6,\) for ur5, got \(1, 6\)"):
        robot.path(poses, start[None])
    with pytest.raises(ValueError, match=r"weights must have shape \(6,\)"):
        robot.path(poses, start, weights=[1, 1, 1])
    with pytest.raises(ValueError, match="weights must select"):
        robot.path(poses, start, weights=np.zeros(6))
    with pytest.raises(ValueError, match="secondary must be 'near_start', 'mid_limits', 'manipulability' or 'arm_angle'"):
        robot.path(poses, start, secondary="near-start")
    with pytest.raises(ValueError, match=r"max_depth must be in \[0, 30\], got 31"):
        robot.path(poses, start, max_depth=31)
    with pytest.raises(ValueError, match="max_joint_step must be in"):
        robot.path(poses, start, max_joint_step=0)
    with pytest.raises(ValueError, match="tol must be in"):
        robot.path(poses, start, tol=0)
    with pytest.raises(TypeError, match="branch_labels must be True or False"):
        robot.path(poses, start, branch_labels="yes")
    with pytest.raises(TypeError):
        robot.path(poses, start, None)  # the options are keyword-only
    with pytest.raises(TypeError, match="poses must hold real numbers"):
        robot.path(np.array([["a"] * 7]), start)


def test_smoothing_evens_out_a_run_of_large_steps():
    """iiwa7 along a joint-space line that crosses q2 = 0 near its end: the nearest-solution rule
    alone steps several times the generating step there; smoothed (the default), at most 3 times,
    every point still on its pose by the numpy FK."""
    robot = dhik.Robot.load("iiwa7")
    a = np.array([0.0629, -0.4474, 1.5016, -0.5806, -1.8939, -0.7587, 2.1678])
    b = np.array([-0.4278, 0.0161, 1.8123, -0.5519, -1.7919, -0.4041, 2.2509])
    qs = a + (b - a) * np.linspace(0, 1, 200)[:, None]
    poses = reference_poses(robot, qs[1:])
    generating = largest_step(qs)
    raw = robot.path(poses, a, smooth=False, **TIGHT)
    smoothed = robot.path(poses, a, **TIGHT)
    assert raw.ok and smoothed.ok
    assert raw.max_step.max() > 5 * generating
    assert smoothed.max_step.max() <= 3 * generating
    assert_reaches(robot, smoothed, poses, tol=1e-9)
    steps = np.abs(np.diff(np.vstack([a, smoothed.q]), axis=0)).max(axis=1)
    np.testing.assert_allclose(smoothed.max_step, steps, rtol=0, atol=1e-15)
    with pytest.raises(TypeError):
        robot.path(poses, a, smooth="yes")


def test_the_options_are_used():
    robot = dhik.Robot.load("ur5")
    qs = joint_segment(robot, np.random.default_rng(5), 30)
    poses = reference_poses(robot, qs[1:])
    # Position only: a redundant task, every position reached.
    p = robot.path(poses, qs[0], weights=[1, 1, 1, 0, 0, 0])
    assert p.ok
    for k in range(len(p)):
        assert np.linalg.norm(reference_fk(robot, p.q[k])[:3, 3] - poses[k][:3, 3]) <= 1e-6
    # A loose tolerance leaves larger errors than a tight one.
    loose, tight = robot.path(poses, qs[0], tol=1e-3, angle_tol=1e-3), robot.path(poses, qs[0], **TIGHT)
    assert loose.ok and tight.ok and tight.position_error.max() <= 1e-9 and loose.iterations <= tight.iterations


def test_line():
    robot = dhik.Robot.load("ur5")
    a, b = robot.fk(np.full(6, 0.3)), robot.fk(np.array([0.5, -1.0, 1.2, 0.1, 0.4, -0.2]))
    line = robot.line(a, b, 4)
    assert line.shape == (5, 4, 4) and line.dtype == np.float64
    np.testing.assert_allclose(line[0], a, atol=1e-12)
    np.testing.assert_allclose(line[-1], b, atol=1e-12)
    np.testing.assert_allclose(line[:, :3, 3], a[:3, 3] + np.linspace(0, 1, 5)[:, None] * (b[:3, 3] - a[:3, 3]),
                               atol=1e-12)
    # Slerp: the rotation from the first pose grows linearly, about one axis.
    total = rotation_angle(a[:3, :3].T @ b[:3, :3])
    for k in range(5):
        assert abs(rotation_angle(a[:3, :3].T @ line[k, :3, :3]) - total * k / 4) < 1e-12, k
        np.testing.assert_allclose(line[k, 3], (0, 0, 0, 1), atol=0)
    # A pose as (position, quaternion w x y z), as ik's target.
    half = np.sqrt(0.5)
    q = robot.line(([0.1, 0.2, 0.3], [1, 0, 0, 0]), ([0.3, 0.2, 0.3], [half, 0, 0, half]), 2)
    np.testing.assert_allclose(q[1, :3, 3], (0.2, 0.2, 0.3), atol=1e-15)
    assert abs(rotation_angle(q[1, :3, :3]) - np.pi / 4) < 1e-12
    # A line is a path.
    start = np.full(6, 0.3)
    p = robot.path(robot.line(a, robot.fk(start + 0.1), 20)[1:], start)
    assert p.ok and len(p) == 20
    with pytest.raises(ValueError, match=r"steps must be in \[1, "):
        robot.line(a, b, 0)
    with pytest.raises(ValueError, match=r"target must have shape \(4, 4\)"):
        robot.line(np.eye(3), b, 2)
    bad = a.copy()
    bad[3] = (0, 0, 1, 1)
    with pytest.raises(ValueError, match="start_pose: its bottom row"):
        robot.line(bad, b, 2)
    with pytest.raises(ValueError, match="end_pose: its rotation is not orthonormal"):
        robot.line(a, np.diag([2.0, 1, 1, 1]), 2)
    with pytest.raises(ValueError, match="end_pose holds a NaN"):
        robot.line(a, np.full((4, 4), np.nan), 2)


@pytest.mark.parametrize("name", ["puma560", "ur5", "stanford", "kuka"])
def test_branch_of_matches_ik_all(name):
    robot = dhik.Robot.load(name)
    checked = 0
    for q in robot.random_configurations(cases(20), seed=3):
        s = robot.ik_all(reference_fk(robot, q), copies=False)
        for k in range(len(s)):
            if s.singular[k]:
                continue
            b = robot.branch_of(s.q[k])
            assert isinstance(b, tuple) and all(type(x) is int for x in b)
            assert b == tuple(int(x) for x in s.branch[k]), (k, s.q[k])
            checked += 1
    assert checked > 2 * cases(20)
    with pytest.raises(ValueError, match=rf"q must have shape \({robot.dof},\) for {name}, got \(3,\)"):
        robot.branch_of(np.zeros(3))


def test_branch_of_without_a_closed_form_is_zero():
    assert dhik.Robot.load("panda").branch_of(np.zeros(7)) == (0, 0, 0)
    robot = dhik.Robot.load("puma560")
    assert robot.branch_of(np.array([0.1, -0.7, 0.5, 0.3, 0.0, 0.2])) == (0, 0, 0)  # q5 = 0: singular
    assert 0 not in robot.branch_of(np.array([0.1, -0.7, 0.5, 0.3, 0.4, 0.2]))


def test_repr_and_pickle():
    robot, a, _, _, poses = puma_wrist_path()
    p = robot.path(poses, a, keep_branch=True)
    text = repr(p)
    assert text.startswith(f"PathResult(status='discontinuous', {len(p)} points, failed_index={p.failed_index}, "
                           "issue='singularity'"), text
    assert "message='waypoint" in text
    ok = robot.path(poses, a)
    assert repr(ok).startswith("PathResult(status='complete', 40 points, branch_changes=0"), repr(ok)
    for original in (p, ok, robot.path(poses, a[:2])):
        copy = pickle.loads(pickle.dumps(original))
        for name in ("q", "position_error", "orientation_error", "max_step", "max_step_joint", "subdivisions",
                     "branch", "point_status"):
            np.testing.assert_array_equal(getattr(copy, name), getattr(original, name), err_msg=name)
            assert getattr(copy, name).dtype == getattr(original, name).dtype, name
        for name in ("status", "ok", "failed_index", "issue", "joint", "message", "branch_changes", "iterations",
                     "time_us"):
            assert getattr(copy, name) == getattr(original, name), name
        assert len(copy) == len(original)
    assert p.max_step_joint.dtype == np.int32 and p.subdivisions.dtype == np.int32
    assert p.point_status.dtype == np.uint8
    with pytest.raises(ValueError, match="not the state"):
        dhik._restore("PathResult", (2,))


def test_the_gil_is_released_during_a_long_path():
    robot = dhik.Robot.load("ur5")
    qs = joint_segment(robot, np.random.default_rng(6), 60001)  # a quarter of a second
    poses = robot.fk(qs[1:])
    result = expect_gil_released(lambda: robot.path(poses, qs[0], branch_labels=True))
    assert result.ok and len(result) == 60000


def test_concurrent_paths_on_one_robot_agree():
    robot = dhik.Robot.load("iiwa7")
    qs = joint_segment(robot, np.random.default_rng(7), 40)
    poses = robot.fk(qs[1:])
    expected = robot.path(poses, qs[0])
    assert expected.ok
    failures = []

    def run():
        for _ in range(5):
            if not np.array_equal(robot.path(poses, qs[0]).q, expected.q):
                failures.append("path")

    run_in_threads([run] * 4)
    assert failures == []


def test_kept_subdivisions_are_rows_each_within_the_step_of_the_one_before():
    # Without them, a subdivided waypoint's row steps further than the step checked (what a
    # controller cannot execute); with them, every row is within it, the subdivisions on their poses.
    robot = dhik.Robot.load("puma560")
    qs = joint_segment(robot, np.random.default_rng(4), 6, margin=0.2, spread=1.0)
    poses = reference_poses(robot, qs[1:])
    p = robot.path(poses, qs[0])
    d = robot.path(poses, qs[0], keep_subdivisions=True)
    assert p.ok and d.ok and p.subdivisions.sum() > 0
    assert np.diff(np.vstack([qs[0], p.q]), axis=0).__abs__().max() > 5 * DEG  # the plain rows' jumps
    assert len(d) == len(p) + p.subdivisions.sum()
    np.testing.assert_array_equal(p.waypoint, np.arange(len(p)))
    np.testing.assert_array_equal(p.fraction, np.ones(len(p)))
    at = d.fraction == 1.0
    np.testing.assert_array_equal(d.waypoint[at], np.arange(len(p)))
    np.testing.assert_array_equal(d.q[at], p.q)
    steps = np.abs(np.diff(np.vstack([qs[0], d.q]), axis=0)).max(axis=1)
    assert steps.max() <= 5 * DEG + 1e-12, steps.max()
    np.testing.assert_allclose(d.max_step, steps, rtol=0, atol=1e-15)
    start_pose = reference_fk(robot, qs[0])
    for k in np.flatnonzero(~at):
        w, f = d.waypoint[k], d.fraction[k]
        assert 0 < f < 1 and d.subdivisions[k] == 0
        a = start_pose if w == 0 else poses[w - 1]
        expected = a[:3, 3] + f * (poses[w][:3, 3] - a[:3, 3])  # positions are linear in the fraction
        assert np.linalg.norm(reference_fk(robot, d.q[k])[:3, 3] - expected) <= 1e-6, k
    assert d.waypoint.dtype == np.int32 and d.fraction.dtype == np.float64
    copy = pickle.loads(pickle.dumps(d))
    np.testing.assert_array_equal(copy.waypoint, d.waypoint)
    np.testing.assert_array_equal(copy.fraction, d.fraction)
    # A state pickled before waypoint and fraction (version 1): one row per waypoint.
    state = d.__reduce__()[1][1]
    old = dhik._restore("PathResult", (1,) + tuple(state[1:10]))
    np.testing.assert_array_equal(old.waypoint, np.arange(len(d)))
    np.testing.assert_array_equal(old.fraction, np.ones(len(d)))
