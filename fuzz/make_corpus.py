#!/usr/bin/env python3
"""Writes the binary seed corpora of fuzz_kinematics, fuzz_ik, fuzz_analytic and fuzz_path (layout:
fuzz/fuzz_common.hpp and each target's source) into fuzz/corpus/<target>/. Deterministic; rerun after a layout change.
The robot-file and target-file corpora are plain text files kept by hand in the same folders."""

import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def i16(v, scale):
    return struct.pack("<h", max(-32768, min(32767, int(round(v / scale)))))


def num(v):
    """The shortest exact-enough encoding of a number."""
    specials = {"0": 0, "-0": 1, "1": 2, "-1": 3, "pi": 4, "-pi": 5, "1e300": 6, "-1e300": 7, "inf": 8, "-inf": 9,
                "nan": 10, "denorm": 11}
    if isinstance(v, str):
        return bytes([6, specials[v]])
    if abs(v) <= 32.767 and abs(v / 1e-3 - round(v / 1e-3)) < 1e-9:
        return bytes([0]) + i16(v, 1e-3)
    if abs(v) <= 3276.7 and abs(v / 0.1 - round(v / 0.1)) < 1e-9:
        return bytes([3]) + i16(v, 0.1)
    return bytes([5]) + struct.pack("<d", float(v))


def robot(joints, modified=False, mm=False, deg=False, base=None, tool=None):
    """joints: list of (type, a, alpha, d, theta, limits or None); SI values."""
    flags = (1 if modified else 0) | (2 if mm else 0) | (4 if deg else 0) | (8 if base else 0) | (16 if tool else 0)
    out = bytes([len(joints), flags])
    for t in (base, tool):
        if t:
            out += b"".join(num(v) for v in t)
    for typ, a, alpha, d, theta, lim in joints:
        jf = (1 if typ == "P" else 0) | (2 if lim else 0)
        out += bytes([jf]) + num(a) + num(alpha) + num(d) + num(theta)
        if lim or typ == "P":
            lo, hi = lim if lim else (0, 0)
            out += num(lo) + num(hi)
    return out


D = math.pi / 180
PUMA560 = [("R", 0, -90 * D, 0, 0, None), ("R", 0.4318, 0, 0.14909, 0, None), ("R", -0.02032, 90 * D, 0, 0, None),
           ("R", 0, -90 * D, 0.43307, 0, None), ("R", 0, 90 * D, 0, 0, None), ("R", 0, 0, 0.05625, 0, None)]
IIWA = [("R", 0, (-90 if i % 2 == 0 else 90) * D if i < 6 else 0, d, 0, (-lim * D, lim * D))
        for i, (d, lim) in enumerate([(0.34, 170), (0, 120), (0.4, 170), (0, 120), (0.4, 170), (0, 120), (0.126, 175)])]
SCARA = [("R", 0.25, 0, 0, 0, None), ("R", 0.35, math.pi, 0, 0, None), ("P", 0, 0, 0, 0, (0, 0.3)),
         ("R", 0, 0, 0.1145, 0, None)]
CARTESIAN = [("P", 0, -90 * D, 0, 0, (-1, 1)), ("P", 0, -90 * D, 0, -90 * D, (-1, 1)), ("P", 0, 0, 0, 0, (-1, 1))]
PLANAR6 = [("R", 0.3, 0, 0, 0, (-3, 3))] * 6
ZERO_LINKS = [("R", 0, 0, 0, 0, None)] * 3
ONE_DOF = [("R", 0.5, 0, 0, 0, None)]
LONG = [("R", 0.05, (90 if i % 2 else -90) * D, 0.02, 0, (-2, 2)) for i in range(32)]

ROBOTS = {
    "puma560": robot(PUMA560, mm=True, deg=True),
    "iiwa7": robot(IIWA, mm=True, deg=True),
    "scara": robot(SCARA, mm=True, deg=True),
    "cartesian": robot(CARTESIAN),
    "planar6": robot(PLANAR6, modified=True),
    "zero_links": robot(ZERO_LINKS),
    "one_dof": robot(ONE_DOF),
    "dof32": robot(LONG),
    "puma_base_tool": robot(PUMA560, base=(0.1, 0.2, 0.3, 0.5, 0.1, -0.2), tool=(0, 0, 0.1, 0, 0, math.pi / 2)),
    "huge": robot([("R", 1e4, 1e3, -1e4, -1e3, None), ("P", 0, 0, 0, 0, (-1e4, 1e4))]),
    "rejected_nan": robot([("R", "nan", 0, 0, 0, None)]),
    "rejected_empty": bytes([0, 0]),
}


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def qvec(values):
    return b"".join(num(v) for v in values)


def path_seeds():
    """fuzz_path: u8 robot (< 9: a built-in, by builtin_robot_names()'s order), [robot], u8 mode,
    u8 waypoints, [start], waypoints, u8 flags, u8 depth, u8 max_subdivisions, u8 iterations - 1,
    [5 numbers], [6 weights]."""
    builtin = {"iiwa7": 0, "kuka": 1, "panda": 2, "puma260": 3, "puma560": 4, "scara": 5, "stanford": 6, "ur10": 7,
               "ur5": 8}

    def path(name, mode, steps, flags=0, depth=8, subdivisions=63, iterations=39, start=b"", numbers=b"",
             weights=b"", dof=6):
        head = bytes([builtin[name]]) if name in builtin else bytes([11]) + ROBOTS[name]
        body = b"".join(qvec([s] * dof) if mode & 2 else qvec(s) for s in steps)
        return (head + bytes([mode, len(steps)]) + start + body + bytes([flags, depth, subdivisions, iterations]) +
                numbers + weights)

    write("fuzz_path", "puma560_steps", path("puma560", 2, [5, 5, -3, 4]))
    write("fuzz_path", "ur5_kept_labelled", path("ur5", 2, [20, 20, 20], flags=8 | 32))
    write("fuzz_path", "iiwa7_arm_angle", path("iiwa7", 2, [3, 3, 3], flags=3, dof=7))
    write("fuzz_path", "panda_mid_limits_smooth", path("panda", 2, [4, 4, 4, 4, 4], flags=1 | 4, dof=7))
    write("fuzz_path", "stanford_keep_branch", path("stanford", 2, [10, -10, 10], flags=16))
    write("fuzz_path", "scara_position_only", path("scara", 2 | 8, [5, 5], weights=qvec([1, 1, 1, 0, 0, 0]), dof=4))
    write("fuzz_path", "planar6_raw_poses", path("planar6", 0, [[0.5, 0.3, 0, 0, 0, 0.2], [0.6, 0.2, 0, 0, 0, 0.4]]))
    write("fuzz_path", "puma560_nan_step", path("puma560", 2 | 4, [5], numbers=qvec(["nan", 0.005, 1e-6, 1e-6, 0.5])))
    write("fuzz_path", "puma560_depth0", path("puma560", 2 | 16, [30, 30], depth=0))
    write("fuzz_path", "puma560_start_outside", path("puma560", 1 | 2, [5], start=qvec([10, 0, 0, 0, 0, 0])))


def main():
    path_seeds()
    dofs = {"puma560": 6, "iiwa7": 7, "scara": 4, "cartesian": 3, "planar6": 6, "zero_links": 3, "one_dof": 1,
            "dof32": 32, "puma_base_tool": 6, "huge": 2}
    # fuzz_kinematics: robot, u8 step, q, u8 units.
    for name, r in ROBOTS.items():
        n = dofs.get(name, 1)
        write("fuzz_kinematics", name, r + bytes([0]) + qvec([0.1 * (i + 1) for i in range(n)]) + bytes([1]))
    write("fuzz_kinematics", "puma560_specials", ROBOTS["puma560"] + bytes([1]) +
          qvec(["nan", "inf", "1e300", "-0", "denorm", "pi"]) + bytes([2]))

    # fuzz_ik: robot, u8 mode, target..., [seed], [weights], [tolerances], u64 random seed, u8 paper options.
    def ik(name, mode, target=b"", seed=b"", weights=b"", tol=b"", popts=0):
        return ROBOTS[name] + bytes([mode]) + target + seed + weights + tol + struct.pack("<Q", 12345) + bytes([popts])

    for name in ["puma560", "iiwa7", "scara", "cartesian", "planar6", "zero_links", "one_dof", "dof32"]:
        n = dofs[name]
        # A reachable target from FK, default seed.
        write("fuzz_ik", name + "_reachable", ik(name, 0, qvec([0.3 * ((-1) ** i) for i in range(n)])))
    write("fuzz_ik", "puma_xyzabc", ik("puma560", 1, qvec([0.45, 0.2, 0.2, 0, 1.0, -0.5])))
    write("fuzz_ik", "puma_far", ik("puma560", 1 | 64, qvec([5, 0, 0, 0, 0, 0])))
    write("fuzz_ik", "puma_nan_target", ik("puma560", 1, qvec(["nan", 0, 0, 0, 0, 0])))
    write("fuzz_ik", "puma_huge_target", ik("puma560", 1, qvec(["1e300", 0, 0, 0, 0, 0])))
    write("fuzz_ik", "puma_raw_matrix", ik("puma560", 2, qvec([1, 0, 0, 0, 2, 0, 0, 0, 1, 0.3, 0.1, 0.2])))
    write("fuzz_ik", "puma_reflection", ik("puma560", 2, qvec([1, 0, 0, 0, 1, 0, 0, 0, -1, 0.3, 0.1, 0.2])))
    write("fuzz_ik", "puma_quaternion", ik("puma560", 3, qvec([0.5, 0.5, 0.5, 0.5, 0.3, 0.1, 0.4])))
    write("fuzz_ik", "puma_zero_quaternion", ik("puma560", 3, qvec([0, 0, 0, 0, 0.3, 0.1, 0.4])))
    write("fuzz_ik", "puma_seed", ik("puma560", 1 | 4, qvec([0.45, 0.2, 0.2, 0, 1.0, -0.5]), qvec([0.1] * 6)))
    write("fuzz_ik", "puma_seed_wrong_size",
          ik("puma560", 1 | 4 | 8, qvec([0.45, 0.2, 0.2, 0, 1.0, -0.5]), bytes([1]) + qvec([0.1] * 7)))
    write("fuzz_ik", "puma_weights", ik("puma560", 1 | 16, qvec([0.45, 0.2, 0.2, 0, 1.0, -0.5]), b"",
                                        qvec([1, 1, 1, 0, 0, 1])))
    write("fuzz_ik", "puma_zero_tolerance", ik("puma560", 1 | 32, qvec([0.45, 0.2, 0.2, 0, 1.0, -0.5]), b"", b"",
                                               qvec([0, 1e-3])))
    write("fuzz_ik", "scara_position_only", ik("scara", 1 | 128, qvec([0.3, 0.2, -0.1, 0, 0, 0]), popts=4 | 8))
    write("fuzz_ik", "iiwa_timed", ik("iiwa7", 0 | 64, qvec([0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5]), popts=2))

    # fuzz_analytic: u8 class, u8 flags, u8 shape, [base] [tool], per joint a alpha d theta [limits], q, [start],
    # [u8 snap: the configuration moved to a singular one].
    def analytic(kind, flags, shape, joints, q, base=None, tool=None, start=None, snap=None):
        out = bytes([kind, flags | (2 if base else 0) | (4 if tool else 0), shape])
        for t in (base, tool):
            if t:
                out += b"".join(num(v) for v in t)
        # Every row's four numbers first, then the limits (prismatic joints always, revolute ones
        # with flag bit 3): the harness forces the class's parameters before it reads any limit.
        for typ, a, alpha, d, theta, lim in joints:
            out += num(a) + num(alpha) + num(d) + num(theta)
        for typ, a, alpha, d, theta, lim in joints:
            if typ == "P" or (flags & 8):
                lo, hi = lim if lim else (-3, 3)
                out += num(lo) + num(hi)
        out += qvec(q)
        if start is not None:
            out += qvec(start)
        if snap is not None:
            out += bytes([snap])
        return out

    ur5 = [("R", 0, 90 * D, 0.089159, 0, None), ("R", -0.425, 0, 0, 0, None), ("R", -0.39225, 0, 0, 0, None),
           ("R", 0, 90 * D, 0.10915, 0, None), ("R", 0, -90 * D, 0.09465, 0, None), ("R", 0, 0, 0.0823, 0, None)]
    stanford = [("R", 0, -90 * D, 0.412, 0, None), ("R", 0, 90 * D, 0.154, 0, None), ("P", 0, 0, 0, -90 * D, (0.3, 1.27)),
                ("R", 0, -90 * D, 0, 0, None), ("R", 0, 90 * D, 0, 0, None), ("R", 0, 0, 0.263, 0, None)]
    q6 = [0.3, -0.4, 0.5, -0.6, 0.7, -0.8]
    write("fuzz_analytic", "puma560", analytic(0, 0, 0, PUMA560, q6))
    write("fuzz_analytic", "puma560_off_class", analytic(0, 16, 0, PUMA560, q6))
    write("fuzz_analytic", "puma560_base_tool_start", analytic(0, 32, 0, PUMA560, q6, base=(0.1, 0.2, 0.3, 0.5, 0.1, -0.2),
                                                               tool=(0, 0, 0.1, 0, 0, 1.5), start=[0.1] * 6))
    write("fuzz_analytic", "puma560_wrist_singular", analytic(0, 0, 0, PUMA560, [0.3, -0.4, 0.5, -0.6, 0, -0.8]))
    write("fuzz_analytic", "stanford", analytic(0, 8, 4, stanford, [0.3, -0.4, 0.5, -0.6, 0.7, -0.8]))
    write("fuzz_analytic", "ur5", analytic(1, 8 | 128, 4, ur5, q6))
    write("fuzz_analytic", "ur5_numerical", analytic(1, 64, 4, ur5, q6))
    write("fuzz_analytic", "ur5_modified_off_class", analytic(1, 1 | 16, 0, ur5, q6))
    write("fuzz_analytic", "ur5_q2_held", analytic(1, 8 | 64, 4 | 8 | (1 << 4), ur5, q6))
    write("fuzz_analytic", "iiwa7_q3_held", analytic(2, 8, 2, IIWA, [0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5]))
    write("fuzz_analytic", "iiwa7_q1_held", analytic(2, 8, 0, IIWA, [0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5]))
    write("fuzz_analytic", "scara", analytic(4, 0, 1 | (2 << 1) | (1 << 4), SCARA, [0.3, -0.4, 0.1, 0.5]))
    write("fuzz_analytic", "scara_q1_held", analytic(4, 0, 1 | (2 << 1) | (1 << 4) | 128, SCARA, [0.3, -0.4, 0.1, 0.5]))
    write("fuzz_analytic", "planar2r_tool", analytic(3, 0, 0, [("R", 0.4, 0, 0, 0, None), ("R", 0.3, 0, 0, 0, None)],
                                                     [0.3, 0.9], tool=(0.1, 0.05, 0, 0, 0, 0.3)))
    # Singular configurations (the trailing snap byte): puma560's wrist centre onto axis 1, ur5's
    # joint 3 (an elbow) and iiwa7's joint 4 to a minimum of the smallest singular value, iiwa7's
    # shoulder axes 1 and 3 in line, stanford's wrist in line.
    no_offset = [PUMA560[0], PUMA560[1][:3] + (0,) + PUMA560[1][4:]] + PUMA560[2:]  # d2 = 0: axis 1 reachable
    write("fuzz_analytic", "puma560_no_offset_snap_wrist_centre_on_axis1", analytic(0, 0, 0, no_offset, q6, snap=1))
    write("fuzz_analytic", "ur5_snap_elbow", analytic(1, 128, 4, ur5, q6, snap=2 | (2 << 2)))
    write("fuzz_analytic", "iiwa7_snap_elbow", analytic(2, 8, 2, IIWA, [0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5],
                                                        snap=2 | (3 << 2)))
    write("fuzz_analytic", "iiwa7_snap_shoulder_in_line", analytic(2, 8, 2, IIWA, [0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5],
                                                                   snap=3 | 4))
    write("fuzz_analytic", "stanford_snap_wrist_in_line", analytic(0, 8, 4, stanford, q6, snap=3))
    write("fuzz_analytic", "planar3r_modified", analytic(3, 1, 1, [("R", 0.2, 0, 0.1, 0, None), ("R", 0.4, 0, 0, 0, None),
                                                                  ("R", 0.3, 0, 0, 0, None)], [0.3, 0.9, -0.4]))


if __name__ == "__main__":
    main()
