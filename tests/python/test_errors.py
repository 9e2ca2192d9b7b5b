"""Wrong shapes, lengths, dtypes and arguments raise Python exceptions naming what was expected;
nothing a caller passes crashes the interpreter."""

import copy
import pickle

import numpy as np
import pytest

import dhik

ROBOT = dhik.Robot.load("ur5")
T = ROBOT.fk(np.zeros(6))


@pytest.mark.parametrize("method", ["fk", "fk_frames", "jacobian", "within_limits"])
@pytest.mark.parametrize(
    "q, given",
    [
        (np.zeros(5), "(5,)"),
        (np.zeros(7), "(7,)"),
        (np.zeros((3, 5)), "(3, 5)"),
        (np.zeros((2, 3, 6)), "(2, 3, 6)"),
        (np.zeros(0), "(0,)"),
        (np.float64(1.0), "()"),
        ([[1, 2], [3, 4]], "(2, 2)"),
    ],
)
def test_a_wrong_q_shape_names_both_shapes(method, q, given):
    with pytest.raises(ValueError, match=r"q must have shape \(6,\) or \(N, 6\) for ur5, got " + given.replace("(", r"\(").replace(")", r"\)")):
        getattr(ROBOT, method)(q)


def test_a_wrong_out_array():
    q = np.zeros((5, 6))
    with pytest.raises(ValueError, match=r"out must be a C-contiguous, writeable float64 array of shape \(5, 4, 4\), got \(4, 4, 4\)"):
        ROBOT.fk(q, out=np.empty((4, 4, 4)))
    with pytest.raises(TypeError, match="out must be a float64 numpy array"):
        ROBOT.fk(q, out=np.empty((5, 4, 4), dtype=np.float32))
    with pytest.raises(TypeError, match="out must be a float64 numpy array"):
        ROBOT.fk(q, out=[[0.0] * 4] * 4)
    with pytest.raises(ValueError, match="not C-contiguous or read-only"):
        ROBOT.fk(q, out=np.empty((5, 4, 4), order="F"))
    read_only = np.empty((5, 4, 4))
    read_only.flags.writeable = False
    with pytest.raises(ValueError, match="not C-contiguous or read-only"):
        ROBOT.fk(q, out=read_only)
    buffer = np.zeros(200)
    with pytest.raises(ValueError, match="out must not share memory with q"):
        ROBOT.fk(buffer[:30].reshape(5, 6), out=buffer[10:90].reshape(5, 4, 4))
    with pytest.raises(ValueError, match=r"shape \(6, 6\)"):
        ROBOT.jacobian(q[0], out=np.empty((5, 6, 6)))


def test_too_many_dimensions():
    with pytest.raises(ValueError, match="too many dimensions"):
        ROBOT.fk(np.zeros((1, 1, 1, 6)))


@pytest.mark.parametrize(
    "q, error",
    [
        (["a"] * 6, TypeError),
        (np.array(["1"] * 6), TypeError),  # strings are not numbers, even numeric ones
        (np.zeros(6, dtype=complex), TypeError),
        (None, TypeError),
        (object(), TypeError),
        ([1, 2, [3]], (TypeError, ValueError)),  # ragged
        ({"q": 1}, TypeError),
    ],
)
def test_a_wrong_dtype_raises(q, error):
    with pytest.raises(error):
        ROBOT.fk(q)


def test_int_bool_and_float16_arrays_are_converted():
    np.testing.assert_array_equal(ROBOT.fk(np.zeros(6, dtype=np.int8)), ROBOT.fk(np.zeros(6)))
    np.testing.assert_array_equal(ROBOT.fk(np.zeros(6, dtype=bool)), ROBOT.fk(np.zeros(6)))
    np.testing.assert_array_equal(ROBOT.fk(np.ones(6, dtype=np.float16)), ROBOT.fk(np.ones(6)))
    np.testing.assert_array_equal(ROBOT.fk(np.ones(6, dtype=np.longdouble)), ROBOT.fk(np.ones(6)))


@pytest.mark.parametrize(
    "target, message",
    [
        (np.eye(3), r"target must have shape \(4, 4\), or a pair .*, got \(3, 3\)"),
        (np.zeros(16), r"got \(16,\)"),
        (np.zeros((1, 4, 4)), r"got \(1, 4, 4\)"),
        (([0, 0], [1, 0, 0, 0]), r"target position must have shape \(3,\), got \(2,\)"),
        (([0, 0, 0], [1, 0, 0]), r"target quaternion must have shape \(4,\) \(w, x, y, z\), got \(3,\)"),
    ],
)
def test_a_wrong_target_shape(target, message):
    with pytest.raises(ValueError, match=message):
        ROBOT.ik(target)


def test_wrong_ik_arguments():
    with pytest.raises(ValueError, match=r"q0 must have shape \(6,\) for ur5, got \(3,\)"):
        ROBOT.ik(T, np.zeros(3))
    with pytest.raises(ValueError, match=r"q0 must have shape \(6,\) for ur5, got \(2, 6\)"):
        ROBOT.ik(T, np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"weights must have shape \(6,\) .*, got \(3,\)"):
        ROBOT.ik(T, weights=[1, 1, 1])
    with pytest.raises(TypeError, match="target"):
        ROBOT.ik()
    with pytest.raises(TypeError, match="at most 2 positional"):
        ROBOT.ik(T, None, 1e-6)
    with pytest.raises(TypeError, match="multiple values for argument 'target'"):
        ROBOT.ik(T, target=T)
    with pytest.raises(TypeError, match="unexpected keyword argument 'tolerance'"):
        ROBOT.ik(T, tolerance=1e-3)
    with pytest.raises(TypeError, match="unexpected keyword argument 'candidates'.*solver 'lm' takes"):
        ROBOT.ik(T, solver="lm", candidates=4)
    with pytest.raises(ValueError, match="solver must be 'lm', 'auto', 'jacobian' or 'parallel', got 'ikfast'"):
        ROBOT.ik(T, solver="ikfast")
    with pytest.raises(TypeError, match="solver must be a str"):
        ROBOT.ik(T, solver=1)
    with pytest.raises(TypeError, match="tol must be a number"):
        ROBOT.ik(T, tol="1e-6")
    with pytest.raises(TypeError, match="budget_ms must be a number"):
        ROBOT.ik(T, budget_ms="5")
    with pytest.raises(TypeError, match="max_iterations must be an integer"):
        ROBOT.ik(T, max_iterations=1.5)
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64\)"):
        ROBOT.ik(T, seed=-1)
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64\)"):
        ROBOT.ik(T, seed=2**64)
    with pytest.raises(TypeError, match="seed must be an integer"):
        ROBOT.ik(T, seed=1.0)
    assert ROBOT.ik(T, seed=2**64 - 1, tol=np.float32(1e-6), max_iterations=np.int64(1000)).ok


@pytest.mark.parametrize(
    "options, error, message",
    [
        ({"threads": 0}, ValueError, r"threads must be in \[1, 256\], got 0"),
        ({"threads": 10**6}, ValueError, "threads must be in"),
        ({"threads": 1.5}, TypeError, "threads must be an integer"),
        ({"damping_initial": -1}, ValueError, r"damping_initial must be in \(0"),
        ({"progress_ratio": float("nan")}, ValueError, "progress_ratio"),
        ({"deterministic": "yes"}, TypeError, "deterministic must be True or False"),
        ({"solver": "jacobian", "attenuation": "linear"}, ValueError, "attenuation must be"),
        ({"solver": "jacobian", "fd_step": 0}, ValueError, "fd_step"),
        ({"solver": "jacobian", "paper_tol": float("inf")}, ValueError, "paper_tol"),
        ({"solver": "parallel", "candidates": 0}, ValueError, r"candidates must be in \[1, 1024\]"),
        ({"solver": "parallel", "candidates": -(2**70)}, ValueError, "candidates must be in"),
        ({"solver": "parallel", "sigma": -0.1}, ValueError, "sigma"),
        ({"solver": "jacobian", "candidates": 4}, TypeError, "unexpected keyword argument 'candidates'"),
    ],
)
def test_solver_options_are_checked(options, error, message):
    with pytest.raises(error, match=message):
        ROBOT.ik(T, **options)


def test_wrong_batch_arguments():
    targets = np.tile(T, (3, 1, 1))
    with pytest.raises(ValueError, match=r"targets must have shape \(N, 4, 4\) or \(N, 7\) .*, got \(3, 3, 3\)"):
        ROBOT.ik_batch(np.zeros((3, 3, 3)))
    with pytest.raises(ValueError, match=r"got \(4, 4\)"):
        ROBOT.ik_batch(T)  # one pose is not a batch
    with pytest.raises(ValueError, match=r"got \(3, 6\)"):
        ROBOT.ik_batch(np.zeros((3, 6)))
    with pytest.raises(ValueError, match=r"q0 must have shape \(6,\) or \(3, 6\) for ur5 and 3 targets, got \(2, 6\)"):
        ROBOT.ik_batch(targets, np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"threads must be in \[0, 256\], got -1"):
        ROBOT.ik_batch(targets, threads=-1)
    with pytest.raises(ValueError, match="first_index"):
        ROBOT.ik_batch(targets, first_index=-5)
    with pytest.raises(TypeError):
        ROBOT.ik_batch(targets, threads="2")
    with pytest.raises(TypeError, match="unexpected keyword argument 'bogus'"):
        ROBOT.ik_batch(targets, bogus=1)
    with pytest.raises(TypeError):
        ROBOT.ik_batch(np.array([["x"] * 7]))


# Each argument named in its own error (pybind11's "incompatible function arguments" before, and a
# message naming max_iterations and time_budget_s for a NaN budget_ms), and a NaN tolerance refused
# (within_limits(q far outside, tolerance=nan) was True).
def test_arguments_are_named_in_their_errors():
    pose = ROBOT.fk(np.zeros(6))
    with pytest.raises(ValueError, match="tolerance must be finite and >= 0, got nan"):
        ROBOT.within_limits(np.full(6, 100.0), tolerance=float("nan"))
    with pytest.raises(ValueError, match="tolerance must be finite and >= 0, got -1"):
        ROBOT.within_limits(np.zeros(6), tolerance=-1)
    assert not ROBOT.within_limits(np.full(6, 100.0), tolerance=1e-9)
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64\), got -1"):
        ROBOT.random_configurations(3, seed=-1)
    with pytest.raises(ValueError, match=r"count must be in \[0, 2\*\*57\), got -1"):
        ROBOT.random_configurations(-1)
    assert ROBOT.random_configurations(2, seed=2**64 - 1).shape == (2, 6)
    for call in (ROBOT.ik_batch, ROBOT.ik_all_batch):
        with pytest.raises(ValueError, match=r"threads must be in \[0, 256\], got 1099511627776"):
            call(pose[None], threads=2**40)
        with pytest.raises(TypeError, match="threads must be an integer"):
            call(pose[None], threads=1.5)
    # A NaN budget is refused as a NaN tolerance is: invalid_input, with a message that names no
    # other argument and no C++ field.
    for result in (ROBOT.ik(pose, budget_ms=float("nan")), ROBOT.ik_all(pose, budget_ms=float("nan"))):
        assert result.status == "invalid_input" and result.message == "the time budget must be a number, not NaN"
    assert ROBOT.ik(pose, budget_ms=-1).ok  # 0 or less: no time limit


def test_hostile_numbers_in_a_batch_do_not_crash():
    rng = np.random.default_rng(1)
    targets = rng.standard_normal((200, 4, 4)) * 10.0 ** rng.integers(-300, 300, size=(200, 1, 1))
    targets[::7] = np.nan
    targets[::11] = np.inf
    r = ROBOT.ik_batch(targets, budget_ms=1)
    assert (np.array(dhik.STATUS_NAMES)[r.status] == "invalid_input").all()
    rows = rng.standard_normal((200, 7)) * 1e200
    rows[::3, 3:] = [1, 0, 0, 0]
    r = ROBOT.ik_batch(rows, budget_ms=1, q0=np.full(6, 1e308))
    assert len(r) == 200


def test_huge_batches_fail_cleanly():
    huge = np.broadcast_to(T, (2**40, 4, 4))  # a view: no memory behind it
    with pytest.raises((MemoryError, ValueError)):
        ROBOT.ik_batch(huge)
    with pytest.raises((MemoryError, ValueError)):
        ROBOT.fk(np.broadcast_to(np.zeros(6), (2**50, 6)))
    with pytest.raises(ValueError, match=r"count must be in \[0, 2\*\*57\)"):
        ROBOT.random_configurations(-1)
    with pytest.raises((MemoryError, ValueError)):
        ROBOT.random_configurations(2**60)


def test_pickled_state_is_checked():
    with pytest.raises((ValueError, TypeError)):
        dhik._restore("Robot", (2,))
    with pytest.raises((ValueError, TypeError, RuntimeError)):
        dhik._restore("Robot", (1, b"x", b"", "standard", "m", "rad", np.eye(4), np.eye(4), []))
    with pytest.raises(ValueError, match="not the name of a pickled dhik class: 'Error'"):
        dhik._restore("Error", ())


CLASSES = [dhik.Robot, dhik.IkResult, dhik.BatchResult, dhik.IkSolutions, dhik.AllBatchResult, dhik.PathResult]


# cls.__new__(cls) made an instance whose C++ object was never constructed: a method on it read
# unconstructed memory (a segfault, or garbage such as dof = 12297829382465990684).
@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_no_instance_without_its_cpp_object(cls):
    for make in (lambda: cls.__new__(cls), lambda: cls(), lambda: type("Sub", (cls,), {}).__new__(cls)):
        with pytest.raises(TypeError, match=f"dhik.{cls.__name__} has no constructor"):
            make()


def test_every_object_pickles_and_copies_at_every_protocol():
    robot = dhik.Robot.load("puma560")
    q = np.array([0.3, -0.5, 0.4, 0.2, 0.6, -0.1])
    pose = robot.fk(q)
    objects = [robot, robot.ik(pose), robot.ik_batch(pose[None]), robot.ik_all(pose), robot.ik_all_batch(pose[None]),
               robot.path(robot.line(pose, robot.fk(q + 0.05), 4)[1:], q)]
    for original in objects:
        for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
            again = pickle.loads(pickle.dumps(original, protocol=protocol))
            assert type(again) is type(original) and repr(again) == repr(original)
        assert repr(copy.deepcopy(original)) == repr(original) and repr(copy.copy(original)) == repr(original)
    again = pickle.loads(pickle.dumps(robot))
    np.testing.assert_array_equal(again.fk(q), robot.fk(q))


GARBAGE = [
    None, True, 0, -1, 2**70, -(2**70), 1.5, float("nan"), float("inf"), 1j, "", "ur5", b"\xff", [], [[]], [1, [2]],
    {}, object(), np.zeros(0), np.zeros((0, 0)), np.zeros((0, 4, 4)), np.zeros((0, 7)), np.full(6, np.nan),
    np.full((4, 4), np.inf), np.zeros((2, 2, 2, 2)), np.array(["x"] * 6), np.zeros(6, dtype=object),
    np.zeros(6, dtype=complex), np.zeros((3, 6), dtype=np.float32)[:, ::2], np.broadcast_to(np.eye(4), (3, 4, 4)),
    np.eye(4)[::-1], np.full(7, 1e308), (np.zeros(3), np.zeros(4)), ([0, 0, 0], [1, 0, 0]), (1, 2),
]
ALLOWED = (TypeError, ValueError, OverflowError, MemoryError)


# record_trace takes any object's truth value, as `if` does: numpy warns about an empty array's.
@pytest.mark.filterwarnings("ignore:The truth value of an empty array:DeprecationWarning")
def test_garbage_anywhere_raises_a_python_error_or_answers():
    calls = [
        lambda g: ROBOT.fk(g),
        lambda g: ROBOT.fk_frames(g),
        lambda g: ROBOT.jacobian(g),
        lambda g: ROBOT.within_limits(g),
        lambda g: ROBOT.ik(g),
        lambda g: ROBOT.ik(T, g),
        lambda g: ROBOT.ik_batch(g),
        lambda g: ROBOT.ik_batch(np.tile(T, (2, 1, 1)), g),
        lambda g: ROBOT.ik_all(g),
        lambda g: ROBOT.ik_all(T, g),
        lambda g: ROBOT.ik(T, solver="auto", hold_joint=g),
        lambda g: ROBOT.ik(T, solver="auto", hold_value=g),
        lambda g: ROBOT.random_configurations(g),
        lambda g: ROBOT.fk(np.zeros(6), out=g),
        lambda g: dhik.Robot.load(g),
        lambda g: dhik.Robot.from_yaml(g),
        lambda g: dhik.batch_random_seed(g, 1),
    ]
    keywords = ["tol", "angle_tol", "budget_ms", "max_iterations", "weights", "seed", "solver", "record_trace",
                "threads", "candidates", "attenuation", "paper_tol"]
    for g in GARBAGE:
        for call in calls:
            try:
                call(g)
            except ALLOWED:
                pass
        for k in keywords:
            for method in (ROBOT.ik, ROBOT.ik_batch):
                target = T if method is ROBOT.ik else np.tile(T, (2, 1, 1))
                try:
                    r = method(target, **{k: g}, max_iterations=50) if k != "max_iterations" else method(target, **{k: g})
                except ALLOWED:
                    continue
                assert r is not None
        for k in ["tol", "angle_tol", "copies", "hold_joint", "hold_value", "max_attempts", "budget_ms",
                  "max_iterations", "seed"]:
            try:
                r = ROBOT.ik_all(T, **{k: g})
            except ALLOWED:
                continue
            assert r is not None
