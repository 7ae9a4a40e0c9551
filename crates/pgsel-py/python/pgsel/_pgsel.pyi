# Hand-written stubs of the native module (keep in sync with crates/pgsel-py/src/*.rs).
from __future__ import annotations

import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
F64Array = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

class PgselError(Exception):
    """Base class of every error raised by pgsel."""

class UrdfError(PgselError, ValueError):
    """A URDF that cannot be parsed, an invalid element, or a mesh URI that cannot be resolved."""

class SceneError(PgselError, ValueError):
    """An invalid scene file or dict (the message names the field)."""

class GraspFileError(PgselError, ValueError):
    """A grasp file that does not hold what its format says (the message names the file and row)."""

class IkError(PgselError, ValueError):
    """Bad input to inverse kinematics (an unreachable pose is not an error)."""

class LimitError(PgselError, ValueError):
    """An input over a limit of docs/limits.md (the message says how to raise it)."""

class ArgumentError(PgselError, ValueError):
    """An argument of the wrong shape, with non-finite numbers, or outside its domain."""

class FrameError(ArgumentError):
    """A frame (link) name the robot does not have."""

class PgselIOError(PgselError, OSError):
    """A file that cannot be read."""

class NumericalError(PgselError):
    """A numerical failure, e.g. a mass matrix that is not positive definite."""

class InternalError(PgselError):
    """A bug in pgsel (a Rust panic caught before it reached Python)."""

class Payload:
    """A rigid payload fixed to the TCP link (the held object)."""

    def __init__(self, mass: float, inertia: ArrayLike, pose_in_tcp: Optional[ArrayLike] = None) -> None: ...
    @property
    def mass(self) -> float: ...
    @property
    def inertia(self) -> F64Array:
        """3×3 inertia about the CoM, in the CoM frame's axes."""
    @property
    def pose_in_tcp(self) -> F64Array:
        """4×4 placement of the CoM frame in the TCP frame (``T_GC``)."""

class IkResult:
    """The result of :meth:`Robot.ik`."""

    @property
    def q(self) -> F64Array: ...
    @property
    def success(self) -> bool: ...
    @property
    def position_error(self) -> float: ...
    @property
    def orientation_error(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def reason(self) -> Optional[str]:
        """``None`` on success, else ``"unreachable"`` or ``"singular"``."""
    def __bool__(self) -> bool: ...

class Robot:
    """A robot arm: the chain of active joints from the URDF root to the TCP link."""

    @staticmethod
    def panda(
        tcp: Optional[str] = None,
        locked: Optional[Mapping[str, float]] = None,
        base: Optional[ArrayLike] = None,
        gravity: Optional[ArrayLike] = None,
        tcp_offset: Optional[ArrayLike] = None,
    ) -> Robot: ...
    @staticmethod
    def from_urdf(
        path: PathLike,
        tcp: Optional[str] = None,
        locked: Optional[Mapping[str, float]] = None,
        package_dirs: Optional[Mapping[str, PathLike]] = None,
        base: Optional[ArrayLike] = None,
        gravity: Optional[ArrayLike] = None,
        tcp_offset: Optional[ArrayLike] = None,
    ) -> Robot: ...
    @staticmethod
    def from_urdf_string(
        text: str,
        tcp: Optional[str] = None,
        locked: Optional[Mapping[str, float]] = None,
        package_dirs: Optional[Mapping[str, PathLike]] = None,
        base: Optional[ArrayLike] = None,
        gravity: Optional[ArrayLike] = None,
        origin: str = "<string>",
        tcp_offset: Optional[ArrayLike] = None,
    ) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def lower(self) -> F64Array: ...
    @property
    def upper(self) -> F64Array: ...
    @property
    def velocity_limit(self) -> F64Array: ...
    @property
    def effort_limit(self) -> F64Array: ...
    @property
    def frames(self) -> list[str]: ...
    @property
    def tcp(self) -> str: ...
    @property
    def tcp_offset(self) -> F64Array:
        """``T_LG``: the tool centre point in the TCP link (4×4)."""
    @property
    def default_seed(self) -> F64Array:
        """The IK seed :meth:`ik` uses when given none."""
    @property
    def base(self) -> F64Array: ...
    @property
    def gravity_vector(self) -> F64Array: ...
    @property
    def locked(self) -> dict[str, float]: ...
    @property
    def total_mass(self) -> float: ...
    def fk(self, q: ArrayLike, frame: Optional[str] = None) -> F64Array:
        """4×4 world placement of ``frame`` (default: the TCP, ``tcp_offset`` included)."""
    def jacobian(self, q: ArrayLike, frame: Optional[str] = None) -> F64Array:
        """6×dof world-aligned Jacobian at the frame origin (default: at the TCP point), rows
        [linear; angular]."""
    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, payload: Optional[Payload] = None) -> F64Array: ...
    def mass_matrix(self, q: ArrayLike, payload: Optional[Payload] = None) -> F64Array: ...
    def gravity(self, q: ArrayLike, payload: Optional[Payload] = None) -> F64Array: ...
    def effective_mass(
        self,
        q: ArrayLike,
        direction: ArrayLike,
        point_in_tcp: Optional[ArrayLike] = None,
        payload: Optional[Payload] = None,
    ) -> float: ...
    def ik(
        self,
        target: ArrayLike,
        seed: Optional[ArrayLike] = None,
        *,
        position_tolerance: Optional[float] = None,
        orientation_tolerance: Optional[float] = None,
        restarts: Optional[int] = None,
        max_iterations: Optional[int] = None,
        rng_seed: int = 0,
    ) -> IkResult: ...
    def suggested_seed(self) -> Optional[F64Array]:
        """A suggested IK seed for the robot alone, "a typical pose in front of the robot"
        (docs/method.md), or None when no target has an acceptable solution."""
    def __reduce__(self) -> Tuple[Any, ...]: ...

class Scene:
    """A validated scene (robot, object, trajectory, grasps, obstacles, weights, params)."""

    @staticmethod
    def load(path: PathLike) -> Scene: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any], base_dir: Optional[PathLike] = None) -> Scene: ...
    @staticmethod
    def from_text(text: str, format: str = "yaml", base_dir: Optional[PathLike] = None) -> Scene: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def warnings(self) -> list[str]:
        """Warnings about a valid scene (e.g. the object's path passes through an obstacle)."""
    @property
    def ids(self) -> list[str]: ...
    @property
    def file(self) -> str: ...
    @property
    def sha256(self) -> str: ...
    @property
    def weights(self) -> dict[str, float]: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def carried_files(self) -> dict[str, int]:
        """The files the scene read and their sizes: what a pickled scene carries."""
    def __len__(self) -> int: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

class RankResult:
    """The result of :func:`rank` (input order; NaN where the JSON has null)."""

    @property
    def costs(self) -> F64Array:
        """(N, 4) [collision, torque, safety, manipulability]."""
    @property
    def zscores(self) -> F64Array: ...
    @property
    def score(self) -> F64Array: ...
    @property
    def rank(self) -> F64Array: ...
    @property
    def pareto(self) -> npt.NDArray[np.bool_]: ...
    @property
    def feasible(self) -> npt.NDArray[np.bool_]: ...
    @property
    def min_clearance(self) -> F64Array: ...
    @property
    def order(self) -> npt.NDArray[np.int64]: ...
    @property
    def ids(self) -> list[str]: ...
    @property
    def reasons(self) -> list[Optional[dict[str, Any]]]: ...
    @property
    def branches(self) -> list[dict[str, Any]]: ...
    @property
    def best(self) -> Optional[int]: ...
    @property
    def winners(self) -> dict[str, Optional[int]]: ...
    @property
    def weights(self) -> dict[str, float]: ...
    @property
    def sensitivity(self) -> dict[str, Any]: ...
    @property
    def pose_sensitivity(self) -> Optional[dict[str, Any]]: ...
    @property
    def dt(self) -> float: ...
    @property
    def joint_names(self) -> list[str]: ...
    def trajectory(self, i: int) -> Tuple[F64Array, F64Array]:
        """(t, q): t of shape (N,), q of shape (N, dof)."""
    def approach(self, i: int) -> Optional[Tuple[F64Array, F64Array]]:
        """(distance, q) of the approach (distance from params.approach.distance down to
        0, q of shape (R, dof), its last row trajectory(i)[1][0]); None when off or not
        reached."""
    def retreat(self, i: int) -> Optional[Tuple[F64Array, F64Array]]:
        """(distance, q) of the retreat (from 0 up to params.retreat.distance, its first
        row the trajectory's last); None when off or the transport failed."""
    def series(self, i: int) -> dict[str, Any]:
        """Per-sample clearance, torque_norm, effort_ratio, effective_mass and
        manipulability arrays of shape (N,) (NaN where not computed), with t and the
        clearance_link / clearance_obstacle lists."""
    def plot_svg(
        self,
        path: Optional[PathLike] = None,
        pareto: Optional[Union[str, Tuple[str, str]]] = None,
    ) -> str:
        """The standard-score bar charts as SVG text (pgsel rank --plot)."""
    def write_mcap(
        self, path: PathLike, grasps: str = "best:5", scene: Optional[Scene] = None
    ) -> list[dict[str, Any]]:
        """Write a Foxglove recording (pgsel rank --mcap); returns the time windows."""
    def write_report(
        self,
        path: PathLike,
        pareto: Optional[Union[str, Tuple[str, str]]] = None,
        scene: Optional[Scene] = None,
    ) -> None:
        """Write the self-contained HTML report (pgsel rank --report)."""
    def to_dict(self, trajectories: bool = False) -> dict[str, Any]: ...
    def to_json(self, trajectories: bool = False) -> str: ...
    def __len__(self) -> int: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

def rank(
    scene: Scene,
    weights: Optional[Union[Mapping[str, float], Sequence[float], ArrayLike]] = None,
    *,
    threads: Optional[int] = None,
    pose_sensitivity: Optional[bool] = None,
) -> RankResult:
    """Rank every grasp of the scene; the GIL is released while it computes.
    `pose_sensitivity` overrides the scene's `params.pose_sensitivity.enabled`."""

def refine(
    scene: Scene,
    grasp: str = "best",
    budget: int = 300,
    position_radius: float = 0.01,
    angle_radius: float = 10.0,
) -> dict[str, Any]:
    """Refine one grasp on its grasp manifold (docs/refine.md); the JSON document of
    `pgsel refine --format json` as a dict. The GIL is released while it computes."""

def _rank_lines(
    items: Sequence[Union[Scene, str, os.PathLike[str]]],
    weights: Optional[Union[Mapping[str, float], Sequence[float], ArrayLike]] = None,
    threads: Optional[int] = None,
    trajectories: bool = False,
) -> list[str]: ...

def _load_grasps(
    path: str | os.PathLike[str],
    format: str,
    hand_to_tcp: ArrayLike | None = None,
    object_id: int | None = None,
    segment: int | None = None,
    min_score: float | None = None,
    top: int | None = None,
) -> dict[str, Any]: ...

def _sample_grasps(spec_json: str, shape_json: str | None = None) -> dict[str, Any]: ...

def limits() -> dict[str, int]:
    """The limits in force (docs/limits.md), name -> value."""

def set_limits(*, reset: bool = False, **values: int) -> None:
    """Set limits for this process, e.g. ``set_limits(samples=5_000_000)``; ``reset=True``
    restores the defaults (with the ``PGSEL_LIMIT_*`` environment variables applied)."""
