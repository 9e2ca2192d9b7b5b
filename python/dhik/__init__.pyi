# Type stubs of the dhik package (the compiled module dhik._dhik, re-exported by __init__.py).
# SI units: metres and radians. A pose is a (4, 4) float64 array; batches add a leading dimension.
# Names that start with _ are for type checkers only: they do not exist at runtime.
import os
from typing import Literal, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

#: The names of IkResult.status_code and BatchResult.status values, by code.
STATUS_NAMES: Tuple[str, ...]
#: The names of BatchResult.input_error values, by code ('none' = 0).
INPUT_ERROR_NAMES: Tuple[str, ...]
#: The names of AllBatchResult.method values, by code: ('closed_form', 'numerical').
METHOD_NAMES: Tuple[str, ...]

_ArrayLike = npt.ArrayLike
_FloatArray = npt.NDArray[np.float64]
_SolverName = Literal["lm", "auto", "jacobian", "parallel"]
_KinematicClass = Literal["general", "spherical_wrist", "three_parallel", "planar", "scara", "spherical_shoulder_wrist"]
_Status = Literal["converged", "iteration_limit", "time_limit", "unreachable", "non_finite", "invalid_input"]
#: A (4, 4) pose, or (position (3,), quaternion (w, x, y, z) (4,)).
_Target = Union[_ArrayLike, Tuple[_ArrayLike, _ArrayLike]]

class Error(ValueError):
    """A robot file, a model or a file of targets is wrong; str(e) is the CLI's message."""

    file: str | None
    line: int | None
    joint: int | None
    field: str | None
    value: str | None
    message: str

def robots() -> list[str]:
    """The names of the built-in robots, sorted."""

def batch_random_seed(seed: int, index: int) -> int:
    """The random seed ik_batch gives the target with global index `index` (first_index + i)."""

class _UrdfImport(TypedDict):
    robot: Robot
    base: str
    tip: str
    residual_position: float
    residual_orientation: float
    snapped: list[str]

def import_urdf(
    path: Union[str, bytes, os.PathLike[str], None] = None,
    *,
    xml: str | None = None,
    file: str = "<string>",
    base: str | None = None,
    tip: str | None = None,
    convention: Literal["standard", "modified"] = "standard",
    units: Literal["m-rad", "mm-deg"] = "m-rad",
    snap: bool = True,
    snap_angle: float = 1e-05,
    snap_length: float = 1e-05,
    max_offset: float = 0.0,
) -> _UrdfImport:
    """Robot.from_urdf, with the links used, the FK residual and what was snapped."""

class _Trace(TypedDict):
    iteration: npt.NDArray[np.int32]
    position_error: _FloatArray
    orientation_error: _FloatArray
    alpha: _FloatArray

class IkResult:
    """The result of Robot.ik."""

    @property
    def q(self) -> _FloatArray: ...
    @property
    def status(self) -> _Status: ...
    @property
    def status_code(self) -> int: ...
    @property
    def ok(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def attempts(self) -> int: ...
    @property
    def position_error(self) -> float: ...
    @property
    def orientation_error(self) -> float: ...
    @property
    def time_us(self) -> float: ...
    @property
    def within_limits(self) -> bool: ...
    @property
    def input_error(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def trace(self) -> _Trace | None: ...
    def __bool__(self) -> bool: ...

class BatchResult:
    """The result of Robot.ik_batch: numpy arrays, one entry per target."""

    @property
    def q(self) -> _FloatArray: ...
    @property
    def status(self) -> npt.NDArray[np.uint8]: ...
    @property
    def ok(self) -> npt.NDArray[np.bool_]: ...
    @property
    def iterations(self) -> npt.NDArray[np.int32]: ...
    @property
    def attempts(self) -> npt.NDArray[np.int32]: ...
    @property
    def position_error(self) -> _FloatArray: ...
    @property
    def orientation_error(self) -> _FloatArray: ...
    @property
    def time_us(self) -> _FloatArray: ...
    @property
    def within_limits(self) -> npt.NDArray[np.bool_]: ...
    @property
    def input_error(self) -> npt.NDArray[np.uint8]: ...
    def __len__(self) -> int: ...

class AllBatchResult:
    """The result of Robot.ik_all_batch: every solution of every target, one row per solution
    (target by target, in Robot.ik_all's order), and one entry per target."""

    @property
    def target(self) -> npt.NDArray[np.int64]: ...
    @property
    def q(self) -> _FloatArray: ...
    @property
    def within_limits(self) -> npt.NDArray[np.bool_]: ...
    @property
    def position_error(self) -> _FloatArray: ...
    @property
    def orientation_error(self) -> _FloatArray: ...
    @property
    def distance(self) -> _FloatArray: ...
    @property
    def singular(self) -> npt.NDArray[np.bool_]: ...
    @property
    def branch(self) -> npt.NDArray[np.int8]: ...
    @property
    def family(self) -> npt.NDArray[np.int32]: ...
    @property
    def free_joints(self) -> npt.NDArray[np.uint32]: ...
    @property
    def offsets(self) -> npt.NDArray[np.int64]:
        """(N + 1,): target i's rows are offsets[i]:offsets[i + 1]."""
    @property
    def status(self) -> npt.NDArray[np.uint8]: ...
    @property
    def input_error(self) -> npt.NDArray[np.uint8]: ...
    @property
    def method(self) -> npt.NDArray[np.uint8]: ...
    @property
    def ok(self) -> npt.NDArray[np.bool_]: ...
    @property
    def complete(self) -> npt.NDArray[np.bool_]: ...
    @property
    def truncated(self) -> npt.NDArray[np.bool_]: ...
    @property
    def distinct(self) -> npt.NDArray[np.int32]: ...
    @property
    def iterations(self) -> npt.NDArray[np.int32]: ...
    @property
    def attempts(self) -> npt.NDArray[np.int32]: ...
    @property
    def time_us(self) -> _FloatArray: ...
    def solutions(self, i: int) -> dict[str, npt.NDArray[np.generic]]:
        """_Target i's rows (views of q, within_limits, position_error, ..., free_joints), by field name."""
    def __len__(self) -> int: ...

class IkSolutions:
    """The result of Robot.ik_all: every solution of one target, one entry (row) per solution, those
    within the limits first, each group sorted by distance from the start."""

    @property
    def q(self) -> _FloatArray: ...
    @property
    def within_limits(self) -> npt.NDArray[np.bool_]: ...
    @property
    def position_error(self) -> _FloatArray: ...
    @property
    def orientation_error(self) -> _FloatArray: ...
    @property
    def distance(self) -> _FloatArray: ...
    @property
    def singular(self) -> npt.NDArray[np.bool_]: ...
    @property
    def branch(self) -> npt.NDArray[np.int8]:
        """(k, 3): shoulder, elbow, wrist signs (+1, -1; 0 = no such branch)."""
    @property
    def family(self) -> npt.NDArray[np.int32]: ...
    @property
    def free_joints(self) -> npt.NDArray[np.uint32]: ...
    @property
    def status(self) -> _Status: ...
    @property
    def ok(self) -> bool: ...
    @property
    def input_error(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def method(self) -> Literal["closed_form", "numerical"]: ...
    @property
    def kinematic_class(self) -> _KinematicClass: ...
    @property
    def complete(self) -> bool: ...
    @property
    def truncated(self) -> bool: ...
    @property
    def distinct(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def attempts(self) -> int: ...
    @property
    def time_us(self) -> float: ...
    def nearest(self) -> int | None:
        """The index of the solution nearest the start within the limits, or None."""
    def __len__(self) -> int: ...
    def __bool__(self) -> bool: ...

_PathStatus = Literal["complete", "discontinuous", "invalid_input"]
_PathIssue = Literal["none", "unreachable", "joint_limit", "singularity", "other_branch", "step_too_large", "subdivision_limit"]
_SecondaryGoal = Literal["near_start", "mid_limits", "manipulability", "arm_angle"]

class PathResult:
    """The result of Robot.path: one entry (row) per waypoint reached (and per subdivision with
    keep_subdivisions), in order; where it stopped and why."""

    @property
    def q(self) -> _FloatArray: ...
    @property
    def position_error(self) -> _FloatArray: ...
    @property
    def orientation_error(self) -> _FloatArray: ...
    @property
    def max_step(self) -> _FloatArray:
        """(k,): the largest joint step from the previous point (rad or m)."""
    @property
    def max_step_joint(self) -> npt.NDArray[np.int32]:
        """(k,): max_step's joint (0-based), -1 none."""
    @property
    def subdivisions(self) -> npt.NDArray[np.int32]: ...
    @property
    def waypoint(self) -> npt.NDArray[np.int32]:
        """(k,): the waypoint each row reaches or, with keep_subdivisions, lies before."""
    @property
    def fraction(self) -> _FloatArray:
        """(k,): where the row lies on the way from the previous waypoint to its own (1 at it)."""
    @property
    def branch(self) -> npt.NDArray[np.int8]:
        """(k, 3): with branch_labels, shoulder, elbow, wrist signs (+1, -1; 0 = none or singular)."""
    @property
    def point_status(self) -> npt.NDArray[np.uint8]:
        """(k,): indices into STATUS_NAMES."""
    @property
    def status(self) -> _PathStatus: ...
    @property
    def ok(self) -> bool: ...
    @property
    def failed_index(self) -> int | None: ...
    @property
    def issue(self) -> _PathIssue: ...
    @property
    def joint(self) -> int | None:
        """The joint (0-based) the issue is about, or None."""
    @property
    def message(self) -> str: ...
    @property
    def branch_changes(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def time_us(self) -> float: ...
    def __len__(self) -> int: ...
    def __bool__(self) -> bool: ...

class Robot:
    """A serial robot from its Denavit-Hartenberg table: immutable, SI units inside."""

    @staticmethod
    def load(name_or_path: Union[str, bytes, os.PathLike[str]]) -> Robot: ...
    @staticmethod
    def from_urdf(
        path: Union[str, bytes, os.PathLike[str], None] = None,
        *,
        xml: str | None = None,
        file: str = "<string>",
        base: str | None = None,
        tip: str | None = None,
        convention: Literal["standard", "modified"] = "standard",
        units: Literal["m-rad", "mm-deg"] = "m-rad",
        snap: bool = True,
        snap_angle: float = 1e-05,
        snap_length: float = 1e-05,
        max_offset: float = 0.0,
    ) -> Robot: ...
    @staticmethod
    def from_yaml(text: str, file: str = "<string>") -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def convention(self) -> Literal["standard", "modified"]: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def joint_types(self) -> list[Literal["revolute", "prismatic"]]: ...
    @property
    def lower(self) -> _FloatArray:
        """Lower limits (n,); -inf for continuous joints."""
    @property
    def upper(self) -> _FloatArray:
        """Upper limits (n,); +inf for continuous joints."""
    @property
    def continuous(self) -> npt.NDArray[np.bool_]: ...
    @property
    def base(self) -> _FloatArray: ...
    @property
    def tool(self) -> _FloatArray: ...
    @property
    def units(self) -> dict[str, str]: ...
    @property
    def reach_bound(self) -> float: ...
    @property
    def kinematic_class(self) -> _KinematicClass: ...
    @property
    def fingerprint(self) -> int: ...
    def dh_table(self) -> _FloatArray:
        """(n, 4): a (m), alpha (rad), d (m), theta (rad) per joint."""
    def mid_configuration(self) -> _FloatArray: ...
    def random_configurations(self, count: int, seed: int = 0) -> _FloatArray: ...
    def within_limits(self, q: _ArrayLike, tolerance: float = 0.0) -> Union[bool, npt.NDArray[np.bool_]]: ...
    def fk(self, q: _ArrayLike, *, out: _FloatArray | None = None) -> _FloatArray:
        """(n,) -> (4, 4); (N, n) -> (N, 4, 4); into `out` when given."""
    def fk_frames(self, q: _ArrayLike, *, out: _FloatArray | None = None) -> _FloatArray:
        """(n,) -> (n + 1, 4, 4); (N, n) -> (N, n + 1, 4, 4)."""
    def jacobian(self, q: _ArrayLike, *, out: _FloatArray | None = None) -> _FloatArray:
        """(n,) -> (6, n); (N, n) -> (N, 6, n)."""
    def ik(
        self,
        target: _Target,
        q0: _ArrayLike | None = None,
        *,
        tol: float = 1e-6,
        angle_tol: float = 1e-6,
        budget_ms: float | None = None,
        max_iterations: int | None = None,
        weights: _ArrayLike | None = None,
        seed: int = 0,
        solver: _SolverName = "auto",
        record_trace: bool = False,
        **solver_options: object,
    ) -> IkResult:
        """Inverse kinematics of one pose; see help(dhik.Robot.ik) for the options."""
    def ik_batch(
        self,
        targets: _ArrayLike,
        q0: _ArrayLike | None = None,
        *,
        threads: int = 0,
        seed: int = 0,
        first_index: int = 0,
        tol: float = 1e-6,
        angle_tol: float = 1e-6,
        budget_ms: float | None = None,
        max_iterations: int | None = None,
        weights: _ArrayLike | None = None,
        solver: _SolverName = "auto",
        **solver_options: object,
    ) -> BatchResult:
        """Many targets, (N, 4, 4) or (N, 7) (x y z qw qx qy qz), on several threads, the GIL released."""
    def ik_all(
        self,
        target: _Target,
        q0: _ArrayLike | None = None,
        *,
        tol: float = 1e-6,
        angle_tol: float = 1e-6,
        copies: bool = True,
        hold_joint: int | None = None,
        hold_value: float | None = None,
        arm_angle: float | None = None,
        max_attempts: int = 50,
        budget_ms: float | None = None,
        max_iterations: int | None = None,
        seed: int = 0,
    ) -> IkSolutions:
        """Every solution of one pose (closed form where the kinematic class has one); help(dhik.Robot.ik_all)."""
    def ik_all_batch(
        self,
        targets: _ArrayLike,
        q0: _ArrayLike | None = None,
        *,
        threads: int = 0,
        tol: float = 1e-6,
        angle_tol: float = 1e-6,
        copies: bool = True,
        hold_joint: int | None = None,
        hold_value: float | _ArrayLike | None = None,
        arm_angle: float | _ArrayLike | None = None,
        max_attempts: int = 50,
        budget_ms: float | None = None,
        max_iterations: int | None = None,
        seed: int = 0,
        first_index: int = 0,
    ) -> AllBatchResult:
        """Every solution of many poses on several threads, the GIL released; help(dhik.Robot.ik_all_batch)."""
    def path(
        self,
        poses: _ArrayLike,
        start: _ArrayLike,
        *,
        max_joint_step: float | None = None,
        max_prismatic_step: float | None = None,
        max_depth: int = 8,
        tol: float = 1e-6,
        angle_tol: float = 1e-6,
        weights: _ArrayLike | None = None,
        secondary: _SecondaryGoal = "near_start",
        branch_labels: bool = False,
        keep_branch: bool = False,
        smooth: bool = True,
        keep_subdivisions: bool = False,
        max_subdivisions: int = 1000000,
    ) -> PathResult:
        """Follows (N, 4, 4) or (N, 7) poses continuously from start (n,), or says where and why it cannot."""
    def line(self, start_pose: _Target, end_pose: _Target, steps: int) -> _FloatArray:
        """(steps + 1, 4, 4): the straight line between two poses, positions linear, orientations slerped."""
    def branch_of(self, q: _ArrayLike) -> Tuple[int, int, int]:
        """(shoulder, elbow, wrist) of q: +1 / -1, 0 where there is none."""
    def arm_angle(self, q: _ArrayLike) -> float | _FloatArray:
        """A 7-DoF arm's arm angle (rad): a float for q (n,), (N,) for q (N, n); help(dhik.Robot.arm_angle)."""
    @property
    def has_arm_angle(self) -> bool: ...
