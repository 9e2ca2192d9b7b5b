"""URDF in, from Python: Robot.from_urdf and dhik.import_urdf against an FK of the URDF chain itself,
computed here from the XML with numpy (origins, rpy and axes multiplied out), not by the converter."""

import os
import pickle
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import dhik

URDF = os.path.join(os.path.dirname(__file__), "..", "data", "urdf")


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def axis_angle(axis, angle):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def urdf_chain(path, tip):
    """The joints from the root link to `tip`: (type, origin 4x4, axis) each, root first."""
    root = ET.parse(path).getroot()
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    chain = []
    link = tip
    while link in by_child:
        j = by_child[link]
        o = j.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        origin = np.eye(4)
        origin[:3, :3] = rpy_matrix(*rpy)
        origin[:3, 3] = xyz
        a = j.find("axis")
        axis = [float(v) for v in a.get("xyz").split()] if a is not None else [1.0, 0, 0]
        chain.append((j.get("type"), origin, axis))
        link = j.find("parent").get("link")
    return chain[::-1]


def urdf_fk(chain, q):
    t = np.eye(4)
    k = 0
    for kind, origin, axis in chain:
        t = t @ origin
        if kind == "fixed":
            continue
        m = np.eye(4)
        if kind == "prismatic":
            m[:3, 3] = np.asarray(axis) / np.linalg.norm(axis) * q[k]
        else:
            m[:3, :3] = axis_angle(axis, q[k])
        t = t @ m
        k += 1
    return t


@pytest.mark.parametrize(
    "name, tip",
    [("ur5.urdf", "tool0"), ("panda.urdf", "panda_hand_tcp"), ("stanford.urdf", None), ("scara_lift.urdf", None)],
)
def test_fk_matches_the_urdf_chain(name, tip):
    path = os.path.join(URDF, name)
    exact = dhik.import_urdf(path, tip=tip, snap=False)
    snapped = dhik.import_urdf(path, tip=tip)
    chain = urdf_chain(path, exact["tip"])
    rng = np.random.default_rng(7)
    for info, tolerance in ((exact, 1e-12), (snapped, 1e-5)):
        robot = info["robot"]
        assert robot.dof == sum(1 for kind, _, _ in chain if kind != "fixed")
        lo, hi = robot.lower, robot.upper
        for _ in range(20):
            q = rng.uniform(np.maximum(lo, -3), np.minimum(hi, 3))
            assert np.abs(robot.fk(q) - urdf_fk(chain, q)).max() < tolerance
        # What it reports it deviates by is at most what is seen here, give or take.
        assert info["residual_position"] <= tolerance and info["residual_orientation"] <= tolerance
    assert exact["snapped"] == []


def test_path_and_text_give_the_same_robot_and_options_are_used():
    path = os.path.join(URDF, "ur5.urdf")
    with open(path) as f:
        text = f.read()
    a = dhik.Robot.from_urdf(path)
    b = dhik.Robot.from_urdf(xml=text, file="mine.urdf")
    q = np.array([0.3, -1.2, 1.1, -0.4, 0.9, 0.2])
    assert np.array_equal(a.fk(q), b.fk(q))
    assert a.fk(q).tobytes() == dhik.Robot.load(path).fk(q).tobytes()
    assert b.source.startswith("mine.urdf") or "mine.urdf" in b.source
    assert dhik.Robot.from_urdf(path, convention="modified").convention == "modified"
    # A shorter chain: its tip is the given link, the wrist's last frame.
    short = dhik.import_urdf(path, tip="wrist_3_link")
    assert short["tip"] == "wrist_3_link" and short["base"] == "base_link"
    chain = urdf_chain(path, "wrist_3_link")
    assert np.abs(short["robot"].fk(q) - urdf_fk(chain, q)).max() < 1e-5
    # Units change how the robot is printed and read, not its SI numbers.
    mm = dhik.Robot.from_urdf(path, units="mm-deg")
    assert np.abs(mm.fk(q) - a.fk(q)).max() < 1e-15
    assert mm.units == {"length": "mm", "angle": "deg"}
    # A robot from URDF pickles (for multiprocessing and dask) as any other, bit for bit.
    back = pickle.loads(pickle.dumps(mm))
    assert back.fk(q).tobytes() == mm.fk(q).tobytes() and back.units == mm.units


def test_bad_urdf_arguments_are_named():
    path = os.path.join(URDF, "ur5.urdf")
    with pytest.raises(ValueError, match="path or its text"):
        dhik.Robot.from_urdf()
    with pytest.raises(ValueError, match="path or its text"):
        dhik.import_urdf(path, xml="<robot/>")
    with pytest.raises(ValueError, match="convention must be 'standard' or 'modified', got 'craig'"):
        dhik.Robot.from_urdf(path, convention="craig")
    with pytest.raises(ValueError, match="units must be 'm-rad' or 'mm-deg', got 'si'"):
        dhik.Robot.from_urdf(path, units="si")
    with pytest.raises(TypeError, match="tip must be a link's name"):
        dhik.Robot.from_urdf(path, tip=3)
    with pytest.raises(TypeError, match="snap_angle must be a number"):
        dhik.Robot.from_urdf(path, snap_angle="small")
    with pytest.raises(TypeError, match="xml must be a str"):
        dhik.Robot.from_urdf(xml=b"<robot/>")
    with pytest.raises(ValueError, match="xml holds a character that UTF-8 cannot encode"):
        dhik.Robot.from_urdf(xml='<robot name="\udcff"/>')
    with pytest.raises(dhik.Error, match="snap_angle") as e:
        dhik.Robot.from_urdf(path, snap_angle=1.0)
    assert e.value.field == "snap_angle"
    with pytest.raises(dhik.Error, match="no link of this name") as e:
        dhik.Robot.from_urdf(path, tip="nope")
    assert e.value.field == "tip" and e.value.file == path
    with pytest.raises(dhik.Error, match="not a well-formed XML") as e:
        dhik.Robot.from_urdf(xml="<robot", file="t.urdf")
    assert e.value.file == "t.urdf" and e.value.line == 1
    with pytest.raises(dhik.Error, match="cannot open"):
        dhik.Robot.from_urdf(os.path.join(URDF, "missing.urdf"))
    # The panda has two fingers below its hand: the tip must be named, and the error lists them.
    with pytest.raises(dhik.Error, match="panda_leftfinger") as e:
        dhik.Robot.from_urdf(os.path.join(URDF, "panda.urdf"))
