"""dhik from Python: a robot, FK, one IK solve, a batch (the README's Python section).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/quickstart.py
"""

import numpy as np

import dhik

robot = dhik.Robot.load("ur5")  # a built-in (dhik.robots()) or a robot file; SI units inside
print(robot, robot.joint_names)

# One pose: FK gives a 4x4 numpy array, IK the joint values back.
q = np.array([0.3, -1.2, 1.1, -0.4, 0.9, 0.2])
target = robot.fk(q)
result = robot.ik(target)  # solver='auto' (ur5's closed form), tol=1e-6 m, angle_tol=1e-6 rad, budget_ms=5
print(result)
assert result.ok and np.allclose(robot.fk(result.q), target, atol=1e-6)

# A position and a quaternion (w, x, y, z) are a target too.
print(robot.ik(([0.4, 0.1, 0.3], [0.0, 1.0, 0.0, 0.0])).status)

# A batch: (N, 4, 4) or (N, 7) targets, solved on every core with the GIL released.
qs = robot.random_configurations(1000, seed=1)
batch = robot.ik_batch(robot.fk(qs), seed=0)
print(batch, "median", np.median(batch.time_us), "us per solve")
print({name: int((batch.status == code).sum()) for code, name in enumerate(dhik.STATUS_NAMES)})
assert batch.ok.mean() >= 0.99  # 5 ms per target: a busy machine may cut one short (time_limit)

# With an iteration budget instead of a time budget, the same results on any machine, every time.
exact = robot.ik_batch(robot.fk(qs), seed=0, budget_ms=0, max_iterations=20000)
assert exact.ok.all()
