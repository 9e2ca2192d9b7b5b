"""Robot.ik: round trips on every built-in, target forms, starts, weights, the paper's methods and
their traces, results, and every kind of invalid input answered as invalid_input."""

import pickle

import numpy as np
import pytest

import dhik
from conftest import cases, pose_error, random_q, reference_fk

# An iteration budget instead of a time budget: the same results on any machine, however loaded.
EXACT = dict(budget_ms=0, max_iterations=20000)


def quaternion_wxyz(r):
    """A unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method), for the tests."""
    t = np.trace(r)
    k = int(np.argmax([t, r[0, 0], r[1, 1], r[2, 2]]))
    if k == 0:
        s = 2 * np.sqrt(1 + t)
        q = [s / 4, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i, j, m = [(0, 1, 2), (1, 2, 0), (2, 0, 1)][k - 1]
        s = 2 * np.sqrt(1 + r[i, i] - r[j, j] - r[m, m])
        q = np.zeros(4)
        q[0] = (r[m, j] - r[j, m]) / s
        q[1 + i] = s / 4
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + m] = (r[m, i] + r[i, m]) / s
    return np.asarray(q)


def test_round_trips_on_every_builtin(robot):
    rng = np.random.default_rng(101)
    # A SCARA reaches x, y, z and the rotation about z: its targets are asked with that mask.
    weights = [1, 1, 1, 0, 0, 1] if robot.name == "scara" else None
    n = cases(100)
    for i, q_true in enumerate(random_q(robot, rng, n)):
        target = reference_fk(robot, q_true)
        q0 = random_q(robot, rng) if i % 2 else None
        r = robot.ik(target, q0, seed=i, weights=weights, **EXACT)
        assert r.ok, (robot.name, i, r)
        assert r.status == "converged" and r.status_code == 0 and bool(r)
        p, o = pose_error(target, reference_fk(robot, r.q))
        assert p <= 1e-6 and o <= 1e-6
        assert r.position_error == pytest.approx(p, abs=1e-12)
        assert r.within_limits and robot.within_limits(r.q, 1e-12)
        assert r.q.shape == (robot.dof,) and r.iterations >= 0 and r.attempts >= 1 and r.time_us > 0


def test_a_quaternion_target_is_the_same_target():
    robot = dhik.Robot.load("iiwa7")
    for q in random_q(robot, np.random.default_rng(5), 10):
        t = robot.fk(q)
        by_matrix = robot.ik(t, **EXACT)
        by_quaternion = robot.ik((t[:3, 3], quaternion_wxyz(t[:3, :3])), **EXACT)
        assert by_quaternion.ok
        np.testing.assert_allclose(by_quaternion.q, by_matrix.q, rtol=0, atol=1e-9)
        # a list pair, and a quaternion off unit norm by less than 1e-3 (normalised)
        assert robot.ik([list(t[:3, 3]), list(quaternion_wxyz(t[:3, :3]) * (1 + 5e-4))], **EXACT).ok


def test_the_start_and_the_seed():
    robot = dhik.Robot.load("ur5")
    q_true = np.array([0.3, -1.2, 1.1, -0.4, 0.9, 0.2])
    t = robot.fk(q_true)
    # lm from the answer itself: no iteration needed
    r = robot.ik(t, q_true, solver="lm", **EXACT)
    assert r.ok and r.iterations <= 1 and r.attempts == 1
    np.testing.assert_array_equal(r.q, q_true)
    # the same seed gives the same answer, bit for bit
    a = robot.ik(t, seed=3, solver="lm", **EXACT)
    b = robot.ik(t, seed=3, solver="lm", **EXACT)
    np.testing.assert_array_equal(a.q, b.q)
    assert (a.iterations, a.attempts) == (b.iterations, b.attempts)


def test_the_default_solver_is_auto():
    # As the command line's: the closed form's solution nearest q0 within the limits where the
    # robot's class has one (no iterations), else lm's answer.
    ur5 = dhik.Robot.load("ur5")
    q0 = np.array([0.3, -1.2, 1.1, -0.4, 0.9, 0.2])
    t = ur5.fk(q0 + 0.05)
    r = ur5.ik(t, q0)
    assert r.ok and r.iterations == 0 and r.attempts == 1
    np.testing.assert_array_equal(r.q, ur5.ik(t, q0, solver="auto").q)
    every = ur5.ik_all(t, q0)
    np.testing.assert_allclose(r.q, every.q[every.nearest()], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.q, q0 + 0.05, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(ur5.ik_batch(t[None], q0[None]).q[0], r.q)
    lm = ur5.ik(t, q0, solver="lm")
    assert lm.ok and lm.iterations > 0
    panda = dhik.Robot.load("panda")  # kinematic_class 'general': lm
    t = panda.fk(random_q(panda, np.random.default_rng(3)))
    a, b = panda.ik(t, seed=2, **EXACT), panda.ik(t, seed=2, solver="lm", **EXACT)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.ok and a.iterations == b.iterations > 0


def test_position_only_weights():
    robot = dhik.Robot.load("puma560")
    t = robot.fk(np.radians([10, -60, 40, 20, 30, 40]))
    c, s = np.cos(1.0), np.sin(1.0)
    t[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]] @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0.0]])
    r = robot.ik(t, weights=[1, 1, 1, 0, 0, 0], **EXACT)
    assert r.ok and r.position_error <= 1e-6 and r.orientation_error > 1e-3


def test_the_paper_methods_and_their_traces():
    robot = dhik.Robot.load("puma560")
    t = robot.fk(np.radians([20, -40, 30, 10, 40, 20]))
    jac = robot.ik(t, solver="jacobian", paper_tol=1, record_trace=True, attenuation="error_ratio")
    assert jac.ok, jac
    tr = jac.trace
    assert set(tr) == {"iteration", "position_error", "orientation_error", "alpha"}
    # one row for the start (iteration 0), then one per iteration
    assert tr["iteration"].dtype == np.int32 and tr["position_error"].dtype == np.float64
    np.testing.assert_array_equal(tr["iteration"], np.arange(jac.iterations + 1))
    assert np.all(tr["alpha"] > 0)
    assert tr["position_error"][-1] == pytest.approx(jac.position_error, rel=1e-9)
    par = robot.ik(t, solver="parallel", paper_tol=1, candidates=8, sigma=0.02, threads=2, seed=4)
    par1 = robot.ik(t, solver="parallel", paper_tol=1, candidates=8, sigma=0.02, threads=1, seed=4)
    assert par.ok and par.trace is None
    np.testing.assert_array_equal(par.q, par1.q)  # the parallel method does not depend on the thread count
    lm = robot.ik(t, record_trace=True, solver="lm", **EXACT)
    assert lm.ok and lm.trace["iteration"][-1] == lm.iterations
    assert lm.trace["position_error"][-1] == pytest.approx(lm.position_error, rel=1e-6, abs=1e-12)


def test_lm_options():
    robot = dhik.Robot.load("panda")
    t = robot.fk(random_q(robot, np.random.default_rng(8)))
    base = robot.ik(t, solver="lm", **EXACT)
    racing = robot.ik(t, solver="lm", threads=2, race_after_us=0, **EXACT)  # deterministic racing: the same answer
    np.testing.assert_array_equal(racing.q, base.q)
    assert robot.ik(t, solver="lm", centring=0, damping_initial=0.5, stall_iterations=5, **EXACT).ok
    assert robot.ik(t, solver="lm", deterministic=False, threads=2, **EXACT).ok


def test_a_time_budget_is_honoured():
    robot = dhik.Robot.load("scara")
    far = np.eye(4)
    far[:3, 3] = (0.5, 0.3, -0.15)  # an orientation the SCARA cannot take (its tool points down)
    r = robot.ik(far, budget_ms=2)
    assert not r.ok and r.status in ("unreachable", "time_limit")
    assert r.time_us < 500e3


def test_an_unreachable_target():
    robot = dhik.Robot.load("ur5")
    t = np.eye(4)
    t[:3, 3] = (3, 0, 0)
    r = robot.ik(t)
    assert r.status == "unreachable" and not r.ok and not r
    assert np.isfinite(r.q).all() and r.position_error > 1


def test_repr_and_pickle():
    robot = dhik.Robot.load("ur5")
    t = robot.fk(np.full(6, 0.3))
    r = robot.ik(t, record_trace=True, solver="lm", **EXACT)
    text = repr(r)
    assert text.startswith("IkResult(status='converged', q=[") and "iterations=" in text
    copy = pickle.loads(pickle.dumps(r))
    np.testing.assert_array_equal(copy.q, r.q)
    assert (copy.status, copy.iterations, copy.attempts, copy.position_error, copy.time_us) == (
        r.status, r.iterations, r.attempts, r.position_error, r.time_us)
    np.testing.assert_array_equal(copy.trace["position_error"], r.trace["position_error"])
    bad = robot.ik(np.full((4, 4), np.nan))
    assert "input_error='target_not_finite'" in repr(bad) and "message=" in repr(bad)
    bad_copy = pickle.loads(pickle.dumps(bad))
    assert (bad_copy.status, bad_copy.input_error, bad_copy.message) == (bad.status, bad.input_error, bad.message)


def invalid(result, reason, words):
    assert result.status == "invalid_input" and not result.ok, result
    assert result.input_error == reason, result
    assert words in result.message, result.message


def test_invalid_numbers_are_invalid_input():
    robot = dhik.Robot.load("ur5")
    t = robot.fk(np.zeros(6))
    nan_target = t.copy()
    nan_target[0, 3] = np.nan
    invalid(robot.ik(nan_target), "target_not_finite", "NaN")
    inf_target = t.copy()
    inf_target[1, 1] = np.inf
    invalid(robot.ik(inf_target), "target_not_finite", "NaN or an infinity")
    bottom = t.copy()
    bottom[3, 3] = np.nan
    invalid(robot.ik(bottom), "target_not_finite", "NaN")
    bottom[3] = (0, 0, 1, 1)
    invalid(robot.ik(bottom), "target_not_rotation", "bottom row")
    invalid(robot.ik(2 * np.eye(4) + np.diag([0, 0, 0, -1])), "target_not_rotation", "not a rotation")
    invalid(robot.ik(np.diag([1.0, 1, -1, 1])), "target_not_rotation", "det")  # a reflection
    far = t.copy()
    far[0, 3] = 1e12
    invalid(robot.ik(far), "target_too_far", "1e9 m")
    invalid(robot.ik(([0, 0, 0.5], [0, 0, 0, 0])), "target_not_rotation", "norm 0")
    invalid(robot.ik(([0, 0, 0.5], [2, 0, 0, 0])), "target_not_rotation", "norm 2")
    invalid(robot.ik(([0, 0, 0.5], [np.nan, 0, 0, 0])), "target_not_finite", "NaN")
    invalid(robot.ik(t, np.full(6, np.nan)), "start_not_finite", "start")
    invalid(robot.ik(t, tol=0), "tolerance", "tolerances")
    invalid(robot.ik(t, angle_tol=np.nan), "tolerance", "tolerances")
    invalid(robot.ik(t, tol=-1), "tolerance", "tolerances")
    invalid(robot.ik(t, weights=[0] * 6), "weights", "weights")
    invalid(robot.ik(t, weights=[1, 1, 1, -1, 1, 1]), "weights", "weights")
    invalid(robot.ik(t, weights=[np.inf, 1, 1, 1, 1, 1]), "weights", "weights")
    invalid(robot.ik(t, max_iterations=-1), "budget", "max_iterations")
    invalid(robot.ik(t, max_iterations=-(10**30)), "budget", "max_iterations")
    invalid(robot.ik(t, budget_ms=np.nan), "budget", "time budget")
    # an invalid result still holds a usable q: the start when it is one, else the middle of the limits
    np.testing.assert_array_equal(robot.ik(nan_target, np.full(6, 0.1)).q, np.full(6, 0.1))
    np.testing.assert_array_equal(robot.ik(nan_target).q, robot.mid_configuration())
    assert robot.ik(t).input_error == "none" and robot.ik(t).message == ""
