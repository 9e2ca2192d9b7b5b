"""Shared by the Python tests: an independent FK reference (numpy products of the elementary D-H
transforms, not the binding's chain code), random configurations drawn with numpy, the case count."""

import os

import signal
import threading
import time

import numpy as np
import pytest

import dhik

BUILTINS = ["iiwa7", "kuka", "panda", "puma260", "puma560", "scara", "stanford", "ur10", "ur5"]


def cases(fallback):
    """How many random cases a property test runs: DHIK_TEST_CASES, else `fallback`."""
    value = os.environ.get("DHIK_TEST_CASES")
    return max(1, int(value)) if value else fallback


def rot_z(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def rot_x(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def reference_frames(robot, q):
    """base_T_frame_i for i = 0..n (the flange last, before the tool), the slow, obvious way."""
    q = np.asarray(q, dtype=float)
    frames = [robot.base]
    t = robot.base
    for (a, alpha, d, theta), kind, qi in zip(robot.dh_table(), robot.joint_types, q):
        if kind == "revolute":
            theta = theta + qi
        else:
            d = d + qi
        if robot.convention == "standard":
            t = t @ rot_z(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha)
        else:
            t = t @ rot_x(alpha) @ trans(a, 0, 0) @ rot_z(theta) @ trans(0, 0, d)
        frames.append(t)
    return np.array(frames)


def reference_fk(robot, q):
    return reference_frames(robot, q)[-1] @ robot.tool


def random_q(robot, rng, count=None):
    """Uniform within the limits, [-pi, pi) for continuous joints, drawn with numpy's RNG."""
    lower = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    shape = (robot.dof,) if count is None else (count, robot.dof)
    return rng.uniform(lower, upper, size=shape)


def rotation_angle(r):
    """The angle of a rotation matrix, robust near 0 and pi."""
    return float(np.arctan2(np.linalg.norm(r - r.T) / (2 * np.sqrt(2)), (np.trace(r) - 1) / 2))


def pose_error(target, reached):
    return (float(np.linalg.norm(target[:3, 3] - reached[:3, 3])), rotation_angle(target[:3, :3].T @ reached[:3, :3]))


@pytest.fixture(params=BUILTINS)
def robot(request):
    return dhik.Robot.load(request.param)


def run_in_threads(functions):
    """Runs each function on a thread of its own, all at once, and waits for them."""
    threads = [threading.Thread(target=f) for f in functions]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def expect_forked_child_passes(child, what, timeout_s=60):
    """Forks; the child runs child() (True: it passed) and exits; the parent waits, and fails the test
    when the child fails or hangs (a lock or a thread the fork did not bring along)."""
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            code = 0 if child() else 1
        finally:
            os._exit(code)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            assert os.waitstatus_to_exitcode(status) == 0, f"the forked child failed in {what}"
            return
        time.sleep(0.01)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    raise AssertionError(f"the forked child hung in {what}")


def expect_gil_released(work):
    """Runs work() on another thread while this one keeps stepping: the GIL is released when this
    thread made progress all along (no gap between its steps as long as the work) and often. Returns
    what work() returned."""
    span = {}

    def run():
        span["start"] = time.perf_counter()
        span["result"] = work()
        span["end"] = time.perf_counter()

    worker = threading.Thread(target=run)
    stamps = []
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    inside = np.array([s for s in stamps if span["start"] <= s <= span["end"]])
    duration = span["end"] - span["start"]
    assert duration > 0.05, duration
    gaps = np.diff(np.concatenate([[span["start"]], inside, [span["end"]]]))
    assert gaps.max() < 0.5 * duration, (gaps.max(), duration)
    assert len(inside) > 1000
    return span["result"]
