"""Robot.ik_batch: equal to a loop of Robot.ik, bit-identical across thread counts and shards, both
target layouts, starts, invalid rows, the GIL released, concurrent callers, fork, Ctrl-C."""

import os
import pickle
import signal
import time

import numpy as np
import pytest

import dhik
from conftest import cases, expect_forked_child_passes, expect_gil_released, random_q, run_in_threads
from test_ik import EXACT, quaternion_wxyz

FIELDS = ["q", "status", "ok", "iterations", "attempts", "position_error", "orientation_error", "within_limits",
          "input_error"]


def targets_for(robot, count, seed=7):
    return robot.fk(random_q(robot, np.random.default_rng(seed), count))


def assert_same(a, b):
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)


@pytest.mark.parametrize("solver", ["auto", "lm"])
def test_a_batch_is_a_loop_of_ik(robot, solver):
    weights = [1, 1, 1, 0, 0, 1] if robot.name == "scara" else None
    n = cases(60)
    targets = targets_for(robot, n)
    starts = random_q(robot, np.random.default_rng(2), n)
    for q0 in (None, starts):
        batch = robot.ik_batch(targets, q0, seed=5, threads=2, weights=weights, solver=solver, **EXACT)
        assert len(batch) == n and batch.ok.all(), robot.name
        for i in range(n):
            r = robot.ik(targets[i], None if q0 is None else q0[i], seed=dhik.batch_random_seed(5, i),
                         weights=weights, solver=solver, **EXACT)
            np.testing.assert_array_equal(batch.q[i], r.q)
            assert (batch.status[i], batch.iterations[i], batch.attempts[i]) == (r.status_code, r.iterations, r.attempts)
            assert (batch.position_error[i], batch.orientation_error[i]) == (r.position_error, r.orientation_error)
            assert dhik.STATUS_NAMES[batch.status[i]] == r.status


def test_the_same_bits_whatever_the_threads_and_the_shards():
    robot = dhik.Robot.load("panda")
    targets = targets_for(robot, 301)
    # Random starts, so that restarts (and their seeds) matter.
    starts = random_q(robot, np.random.default_rng(9), 301)
    whole = robot.ik_batch(targets, starts, threads=1, seed=11, solver="lm", **EXACT)
    assert (whole.attempts > 1).any()
    for threads in (2, 3, 0):
        assert_same(robot.ik_batch(targets, starts, threads=threads, seed=11, solver="lm", **EXACT), whole)
    for cuts in ([0, 100, 301], [0, 1, 17, 150, 300, 301]):
        parts = [robot.ik_batch(targets[a:b], starts[a:b], threads=2, seed=11, first_index=a, solver="lm", **EXACT)
                 for a, b in zip(cuts[:-1], cuts[1:])]
        for f in FIELDS:
            np.testing.assert_array_equal(np.concatenate([getattr(p, f) for p in parts]), getattr(whole, f))
    # another seed is another batch
    assert not np.array_equal(robot.ik_batch(targets, starts, threads=2, seed=12, solver="lm", **EXACT).q, whole.q)


def test_quaternion_rows_are_the_same_targets():
    robot = dhik.Robot.load("ur5")
    targets = targets_for(robot, 40)
    rows = np.array([np.concatenate([t[:3, 3], quaternion_wxyz(t[:3, :3])]) for t in targets])
    a = robot.ik_batch(targets, **EXACT)
    b = robot.ik_batch(rows, **EXACT)
    assert b.ok.all()
    np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-9)
    b32 = robot.ik_batch(rows.astype(np.float32), tol=1e-4, angle_tol=1e-4, **EXACT)  # float32 converted
    assert b32.ok.all()


def test_one_start_for_all_and_layouts():
    robot = dhik.Robot.load("iiwa7")
    targets = targets_for(robot, 20)
    q0 = robot.mid_configuration() + 0.1
    a = robot.ik_batch(targets, q0, **EXACT)
    b = robot.ik_batch(targets, np.tile(q0, (20, 1)), **EXACT)
    assert_same(a, b)
    assert_same(robot.ik_batch(np.asfortranarray(targets), np.tile(q0, (20, 1)).T.copy().T, **EXACT), a)
    wide = np.zeros((40, 4, 4))
    wide[::2] = targets
    assert_same(robot.ik_batch(wide[::2], q0, **EXACT), a)


def test_results_are_arrays_with_their_dtypes():
    robot = dhik.Robot.load("puma560")
    r = robot.ik_batch(targets_for(robot, 5))
    assert r.q.shape == (5, 6) and r.q.dtype == np.float64
    assert r.status.dtype == np.uint8 and r.input_error.dtype == np.uint8
    assert r.ok.dtype == np.bool_ and r.within_limits.dtype == np.bool_
    assert r.iterations.dtype == np.int32 and r.attempts.dtype == np.int32
    for f in ("position_error", "orientation_error", "time_us"):
        assert getattr(r, f).shape == (5,) and getattr(r, f).dtype == np.float64
    assert (r.time_us > 0).all()
    assert repr(r) == "BatchResult(5 targets, 5 converged)"
    copy = pickle.loads(pickle.dumps(r))
    assert_same(copy, r)
    np.testing.assert_array_equal(copy.time_us, r.time_us)
    assert dhik.STATUS_NAMES == ("converged", "iteration_limit", "time_limit", "unreachable", "non_finite",
                                 "invalid_input")
    assert dhik.INPUT_ERROR_NAMES == ("none", "workspace", "start_size", "start_not_finite", "target_not_finite",
                                      "target_not_rotation", "target_too_far", "tolerance", "weights", "budget",
                                      "held_joint", "options")


def test_an_empty_batch():
    robot = dhik.Robot.load("ur5")
    for targets in (np.zeros((0, 4, 4)), np.zeros((0, 7))):
        r = robot.ik_batch(targets)
        assert len(r) == 0 and r.q.shape == (0, 6)


def test_bad_rows_are_invalid_input_and_the_others_are_solved():
    robot = dhik.Robot.load("ur5")
    targets = targets_for(robot, 6)
    targets[1, 0, 3] = np.nan
    targets[3, :3, :3] *= 2
    targets[4, 3, 0] = 1
    r = robot.ik_batch(targets, **EXACT)
    names = [dhik.STATUS_NAMES[s] for s in r.status]
    assert names == ["converged", "invalid_input", "converged", "invalid_input", "invalid_input", "converged"]
    assert [dhik.INPUT_ERROR_NAMES[e] for e in r.input_error] == [
        "none", "target_not_finite", "none", "target_not_rotation", "target_not_rotation", "none"]
    rows = np.zeros((3, 7))
    rows[:, 3] = (1, 0, 2)  # w: a unit quaternion, a zero one, one of norm 2
    r = robot.ik_batch(rows, **EXACT)
    bad = dhik.INPUT_ERROR_NAMES.index("target_not_rotation")
    assert list(r.input_error) == [0, bad, bad]
    assert np.isfinite(r.q).all()


def test_the_paper_methods_in_a_batch():
    robot = dhik.Robot.load("puma560")
    targets = targets_for(robot, 6)
    for solver, options in (("jacobian", {}), ("parallel", {"candidates": 4, "threads": 1})):
        batch = robot.ik_batch(targets, solver=solver, paper_tol=1, seed=2, threads=2,
                               **{k: v for k, v in options.items() if k != "threads"})
        for i in range(6):
            r = robot.ik(targets[i], solver=solver, paper_tol=1, seed=dhik.batch_random_seed(2, i), **options)
            np.testing.assert_array_equal(batch.q[i], r.q)


def test_the_gil_is_released_during_a_batch():
    robot = dhik.Robot.load("ur5")
    targets = np.repeat(targets_for(robot, 100), 400, axis=0)  # 40,000 lm solves: a few tenths of a second
    expect_gil_released(lambda: robot.ik_batch(targets, threads=1, solver="lm"))


def test_concurrent_callers_on_one_robot_get_their_own_buffers():
    robot = dhik.Robot.load("iiwa7")
    targets = targets_for(robot, 200)
    expected_batch = robot.ik_batch(targets, threads=1, **EXACT)
    expected_single = [robot.ik(t, **EXACT).q for t in targets[:50]]
    failures = []

    def batches():
        for _ in range(3):
            r = robot.ik_batch(targets, threads=2, **EXACT)
            if not np.array_equal(r.q, expected_batch.q):
                failures.append("batch")

    def singles():
        for _ in range(3):
            for t, q in zip(targets[:50], expected_single):
                if not np.array_equal(robot.ik(t, **EXACT).q, q):
                    failures.append("single")

    run_in_threads([batches, batches, singles, singles])
    assert failures == []


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_makes_its_own_threads():
    robot = dhik.Robot.load("panda")
    targets = targets_for(robot, 64)
    expected = robot.ik_batch(targets, threads=2, **EXACT)  # the parent's batch threads exist now
    robot.ik(targets[0], threads=2, race_after_us=0, **EXACT)  # and its racing helpers

    def child():  # the parent's threads are not here
        r = robot.ik_batch(targets, threads=2, **EXACT)
        single = robot.ik(targets[0], threads=2, race_after_us=0, **EXACT)
        return np.array_equal(r.q, expected.q) and single.ok

    expect_forked_child_passes(child, "ik_batch")


def test_a_signal_stops_a_batch_between_chunks():
    robot = dhik.Robot.load("ur5")
    targets = np.repeat(targets_for(robot, 100), 3000, axis=0)  # 300,000 solves: seconds

    class Stop(Exception):
        pass

    def handler(signum, frame):
        raise Stop()

    previous = signal.signal(signal.SIGALRM, handler)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.05)
        t0 = time.perf_counter()
        with pytest.raises(Stop):
            robot.ik_batch(targets, threads=1)
        assert time.perf_counter() - t0 < 1.0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert robot.ik_batch(targets[:10]).ok.all()  # and the robot works on
