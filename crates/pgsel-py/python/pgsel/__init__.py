"""pgsel: post-grasp-aware grasp selection.

Ranks candidate grasps by the motion they force on the arm after grasping (collision,
torque, safety, manipulability), on a robot model that matches Pinocchio: forward
kinematics, world-aligned Jacobians, RNEA, CRBA, effective mass and IK.

Arrays in are anything numpy can turn into float64 (lists too); arrays out are new
C-contiguous float64 numpy arrays. Long computations release the GIL. Every error is a
subclass of :class:`PgselError`; those caused by bad input also subclass ``ValueError``.
"""

from ._pgsel import (
    ArgumentError,
    FrameError,
    GraspFileError,
    IkError,
    IkResult,
    InternalError,
    LimitError,
    NumericalError,
    Payload,
    PgselError,
    PgselIOError,
    RankResult,
    Robot,
    Scene,
    SceneError,
    UrdfError,
    __version__,
    limits,
    rank,
    refine,
    set_limits,
)

__all__ = [
    "ArgumentError",
    "FrameError",
    "GraspFileError",
    "IkError",
    "IkResult",
    "InternalError",
    "LimitError",
    "NumericalError",
    "Payload",
    "PgselError",
    "PgselIOError",
    "RankResult",
    "Robot",
    "Scene",
    "SceneError",
    "UrdfError",
    "__version__",
    "grasps",
    "limits",
    "rank",
    "refine",
    "set_limits",
]

from . import grasps  # noqa: E402  (needs the native module above)
