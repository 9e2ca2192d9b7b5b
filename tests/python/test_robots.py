"""Loading robots, their attributes, pickling, and file errors with the CLI's messages."""

import os
import pickle
import subprocess
import warnings

import numpy as np
import pytest

import dhik
from conftest import BUILTINS, random_q

DATA = os.path.join(os.path.dirname(__file__), "..", "data")


def test_attributes_of_a_builtin():
    robot = dhik.Robot.load("scara")
    assert robot.name == "scara" and robot.dof == 4 and robot.convention == "standard"
    assert robot.joint_types == ["revolute", "revolute", "prismatic", "revolute"]
    assert robot.joint_names == ["j1", "j2", "j3", "j4"]
    # continuous joints (no limits) are -inf/+inf; the prismatic joint's limits are [0, 300] mm
    np.testing.assert_array_equal(robot.lower, [-np.inf, -np.inf, 0.0, -np.inf])
    np.testing.assert_array_equal(robot.upper, [np.inf, np.inf, 0.3, np.inf])
    np.testing.assert_array_equal(robot.continuous, [True, True, False, True])
    assert robot.units == {"length": "mm", "angle": "deg"}
    np.testing.assert_allclose(robot.dh_table()[:, 0], [0.25, 0.35, 0, 0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(robot.dh_table()[:, 1], [0, np.pi, 0, 0], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(robot.base, np.eye(4))
    np.testing.assert_array_equal(robot.mid_configuration(), [0, 0, 0.15, 0])
    assert robot.reach_bound == pytest.approx(0.25 + 0.35 + 0.3 + 0.1145)
    assert repr(robot) == "dhik.Robot('scara', dof=4, convention='standard')"


def test_limits_of_a_builtin_in_si():
    robot = dhik.Robot.load("ur5")
    np.testing.assert_allclose(robot.lower, np.full(6, -2 * np.pi), rtol=1e-15)
    np.testing.assert_allclose(robot.upper, np.full(6, 2 * np.pi), rtol=1e-15)
    assert robot.within_limits(np.zeros(6))
    assert not robot.within_limits(np.full(6, 7.0))
    assert not robot.within_limits(np.full(6, np.nan))
    np.testing.assert_array_equal(robot.within_limits(np.array([np.zeros(6), np.full(6, 7.0)])), [True, False])


def test_every_builtin_loads(robot):
    assert robot.name in BUILTINS
    assert robot.dof == len(robot.joint_names) == len(robot.joint_types) == len(robot.dh_table())
    assert robot.source
    assert np.all(robot.lower <= robot.upper)


def test_from_yaml_and_from_a_file(tmp_path):
    text = """
name: two_link
units: {length: m, angle: rad}
convention: modified
tool: {xyz: [0, 0, 0.1], abc: [0, 0, 0]}
joints:
  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0, limits: [-3, 3], name: shoulder}
  - {type: revolute, a: 0.5, alpha: 0, d: 0, theta: 0}
"""
    robot = dhik.Robot.from_yaml(text)
    assert robot.name == "two_link" and robot.convention == "modified"
    assert robot.joint_names == ["shoulder", "j2"]
    np.testing.assert_array_equal(robot.lower, [-3, -np.inf])
    np.testing.assert_allclose(robot.fk([0, 0])[:3, 3], [0.5, 0, 0.1], rtol=0, atol=1e-15)
    path = tmp_path / "two_link.yaml"
    path.write_text(text)
    for p in (path, str(path), bytes(path)):
        assert dhik.Robot.load(p).fingerprint == robot.fingerprint


def test_pickle_gives_the_same_robot(robot):
    copy = pickle.loads(pickle.dumps(robot))
    assert copy.fingerprint == robot.fingerprint
    assert (copy.name, copy.source, copy.joint_names, copy.units) == (robot.name, robot.source, robot.joint_names, robot.units)
    qs = random_q(robot, np.random.default_rng(3), 20)
    np.testing.assert_array_equal(copy.fk(qs), robot.fk(qs))
    np.testing.assert_array_equal(copy.base, robot.base)
    np.testing.assert_array_equal(copy.tool, robot.tool)


def test_a_bad_file_raises_dhik_error_with_the_cli_message():
    path = os.path.join(DATA, "bad_missing_field.yaml")
    with pytest.raises(dhik.Error) as info:
        dhik.Robot.load(path)
    e = info.value
    assert isinstance(e, ValueError)
    assert str(e).endswith("bad_missing_field.yaml:6: joint 2: field 'd': missing field")
    assert (e.line, e.joint, e.field) == (6, 2, "d")
    assert e.file.endswith("bad_missing_field.yaml")
    cli = os.environ.get("DHIK_CLI")
    if cli:  # the very message the CLI prints
        run = subprocess.run([cli, "show", path], capture_output=True, text=True)
        assert run.returncode == 2
        assert run.stderr.strip() == "dhik: error: " + str(e)


@pytest.mark.parametrize(
    "text, where",
    [
        ("units: {length: mm, angle: deg}\njoints:\n  - {type: revolute, a: .nan, alpha: 0, d: 0, theta: 0}\n", "field 'a'"),
        ("units: {length: mm, angle: deg}\njoints: []\n", "joints"),
        ("units: {length: furlong, angle: deg}\njoints:\n  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n", "length"),
        ("joints: [\n", "<string>"),
        ("\0\xff", "<string>"),
    ],
)
def test_bad_yaml_raises_dhik_error(text, where):
    with pytest.raises(dhik.Error, match="") as info:
        dhik.Robot.from_yaml(text)
    assert where in str(info.value)


def test_unknown_robot_and_missing_file():
    with pytest.raises(dhik.Error, match="neither a built-in robot"):
        dhik.Robot.load("nosuchrobot")
    with pytest.raises(dhik.Error):
        dhik.Robot.load("/nonexistent/dir/robot.yaml")
    with pytest.raises(TypeError):
        dhik.Robot.load(42)
    # A str UTF-8 cannot hold (a lone surrogate) or no str: named, not "incompatible function arguments".
    with pytest.raises(ValueError, match="text holds a character that UTF-8 cannot encode"):
        dhik.Robot.from_yaml("name: x\udcff")
    with pytest.raises(TypeError, match="text must be a str, got 3"):
        dhik.Robot.from_yaml(3)
    with pytest.raises(TypeError):
        dhik.Robot()


def test_a_robot_cannot_be_changed():
    robot = dhik.Robot.load("ur5")
    with pytest.raises(AttributeError):
        robot.dof = 3
    lower = robot.lower
    lower[:] = 0  # a copy: the robot's limits stay
    assert robot.lower[0] == pytest.approx(-2 * np.pi)


def test_values_in_the_other_angle_unit_load_with_a_warning(tmp_path):
    text = ("units: {length: m, angle: rad}\njoints:\n"
            "  - {type: revolute, a: 0, alpha: 0, d: 0.3, theta: 0, limits: [-170, 170]}\n"
            "  - {type: revolute, a: 0.4, alpha: 0, d: 0, theta: 0, limits: [-2.9, 2.9]}\n")
    with pytest.warns(UserWarning, match=r"^mine.yaml: joint 1 \(j1\): limits \[-170, 170\] rad reach 27.1 turns") as told:
        robot = dhik.Robot.from_yaml(text, file="mine.yaml")
    assert told[0].filename == __file__  # the caller's line
    assert robot.dof == 2 and robot.upper[0] == 170  # loaded as written
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.warns(UserWarning, match="if they are in degrees, the file's units.angle should be deg"):
        dhik.Robot.load(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # turned into an error, the warning raises
        with pytest.raises(UserWarning):
            dhik.Robot.from_yaml(text)
        for name in dhik.robots():
            dhik.Robot.load(name)  # no warning for a built-in
