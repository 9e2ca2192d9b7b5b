"""dhik: exact, fast inverse kinematics for serial robots from their Denavit-Hartenberg table.

SI units throughout: metres and radians. A pose is a 4x4 numpy array (base_T_tool); batches add a
leading dimension.

    import dhik
    robot = dhik.Robot.load("ur5")            # a built-in (dhik.robots()), a robot file (YAML) or URDF
    pose = robot.fk([0, -1.57, 0, -1.57, 0, 0])
    result = robot.ik(pose)                   # result.q, result.status, result.ok, ...
    batch = robot.ik_batch(poses)             # (N, 4, 4) or (N, 7): numpy arrays, the GIL released
    every = robot.ik_all(pose)                # every solution: every.q (k, n), every.branch, ...
    sets = robot.ik_all_batch(poses)          # every solution of each: sets.q (M, n), sets.offsets (N + 1,)
    path = robot.path(robot.line(pose, other_pose, 100)[1:], result.q)  # path.ok, path.q (k, n), ...

See help(dhik.Robot.ik), help(dhik.Robot.ik_batch), help(dhik.Robot.ik_all),
help(dhik.Robot.ik_all_batch) and help(dhik.Robot.path).
"""

from ._dhik import (
    INPUT_ERROR_NAMES,
    METHOD_NAMES,
    STATUS_NAMES,
    AllBatchResult,
    BatchResult,
    Error,
    IkResult,
    IkSolutions,
    PathResult,
    Robot,
    __version__,
    batch_random_seed,
    import_urdf,
    robots,
)
from . import _dhik


def _restore(name, state):
    """Rebuilds a pickled dhik object (what the classes' __reduce__ names): a Robot, a result."""
    if name not in ("Robot", "IkResult", "BatchResult", "IkSolutions", "AllBatchResult", "PathResult"):
        raise ValueError(f"not the name of a pickled dhik class: {name!r}")
    return getattr(_dhik, "_restore_" + name)(state)


__all__ = [
    "INPUT_ERROR_NAMES",
    "METHOD_NAMES",
    "STATUS_NAMES",
    "AllBatchResult",
    "BatchResult",
    "Error",
    "IkResult",
    "IkSolutions",
    "PathResult",
    "Robot",
    "__version__",
    "batch_random_seed",
    "import_urdf",
    "robots",
]
