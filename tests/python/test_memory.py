"""No memory growth over 100,000 calls, and a large batch holds no more than its arrays."""

import gc
import os

import numpy as np

import dhik
from conftest import random_q

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss():
    """The resident set size, bytes (the second field of /proc/self/statm, in pages)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE


def peak_rss():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmHWM in /proc/self/status")


def test_no_growth_over_100000_calls():
    robot = dhik.Robot.load("panda")
    targets = robot.fk(random_q(robot, np.random.default_rng(4), 100))
    bad = np.full((4, 4), np.nan)
    qs = random_q(robot, np.random.default_rng(5), 16)
    iiwa = dhik.Robot.load("iiwa7")  # every solution of 4 targets, in closed form
    all_targets = iiwa.fk(random_q(iiwa, np.random.default_rng(6), 4))

    def calls(n):
        for i in range(n):
            k = i % 100
            if k == 0:
                robot.ik(bad)  # invalid input: the message path
                robot.ik_batch(targets[:8], threads=2)
                all_of = iiwa.ik_all_batch(all_targets, threads=2, copies=False)  # rows owned by numpy
                assert len(all_of.target) > 0
                robot.ik(targets[k], record_trace=True)
            robot.ik(targets[k], seed=i, max_iterations=60, budget_ms=0)
            robot.fk(qs)
            robot.jacobian(qs[0])
            try:
                robot.fk(qs[:, :3])
            except ValueError:
                pass

    calls(20000)  # warm-up: caches, allocator pools, pybind11's and numpy's first allocations
    gc.collect()
    before = rss()
    calls(100000)
    gc.collect()
    growth = rss() - before
    # 100,000 calls of each kind: a leak of even 8 bytes a call would show as 0.8 MB per kind.
    assert growth < 1 << 20, f"resident memory grew by {growth / 1024:.0f} KiB over 100,000 calls"


def test_a_large_batch_holds_no_more_than_its_arrays():
    robot = dhik.Robot.load("ur5")
    n = 400_000
    rows = np.zeros((n, 7))
    rows[:, :3] = (0.4, 0.1, 0.3)
    rows[:, 3] = 1.0
    gc.collect()
    with open("/proc/self/clear_refs", "w") as f:  # resets the peak (VmHWM) to the current RSS
        f.write("5")
    before = peak_rss()
    r = robot.ik_batch(rows, max_iterations=0, budget_ms=0, threads=2)  # the start comes back: no solving to wait for
    outputs = sum(a.nbytes for a in (r.q, r.status, r.ok, r.iterations, r.attempts, r.position_error,
                                     r.orientation_error, r.time_us, r.within_limits, r.input_error))
    grew = peak_rss() - before
    # All the requests and results at once would take about 700 bytes a target (280 MB here).
    assert grew < outputs + (32 << 20), f"peak grew by {grew >> 20} MiB for {outputs >> 20} MiB of results"
    assert len(r) == n
