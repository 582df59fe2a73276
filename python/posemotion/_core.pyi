"""Type stubs of the private extension posemotion._core (keep in step with python/bindings).

One section per binding file; each area edits only its own section.
"""
import numpy as np
import numpy.typing as npt

__version__: str
PYBIND11_VERSION: int

# --- geometry (bind_geometry.cpp) ---
ORTHONORMAL_TOLERANCE: float

def skew(w: npt.ArrayLike) -> np.ndarray: ...
def vee(S: npt.ArrayLike) -> np.ndarray: ...
def validate_pose(H: npt.ArrayLike, name: str = "H") -> np.ndarray: ...
def rigid_inverse(H: npt.ArrayLike) -> np.ndarray: ...
def rodrigues(axis: npt.ArrayLike, angle: float) -> np.ndarray: ...
def so3_log(R: npt.ArrayLike) -> np.ndarray: ...
def axis_angle(R: npt.ArrayLike) -> tuple[np.ndarray, float]: ...
def se3_exp(xi: npt.ArrayLike) -> np.ndarray: ...
def se3_log(H: npt.ArrayLike) -> np.ndarray: ...

# --- motion (bind_motion.cpp) ---
from typing import Sequence, Union, overload

_Limit = Union[float, Sequence[float], npt.ArrayLike]
_Times = Union[float, npt.ArrayLike]
MOTION_ANGLE_TOLERANCE: float
MOTION_POSITION_TOLERANCE: float

class MotionLimits:
    def __init__(self, *, linear_velocity: _Limit, linear_acceleration: _Limit, linear_jerk: _Limit,
                 angular_velocity: _Limit, angular_acceleration: _Limit, angular_jerk: _Limit) -> None: ...
    @property
    def linear_velocity(self) -> float | np.ndarray: ...
    @property
    def linear_acceleration(self) -> float | np.ndarray: ...
    @property
    def linear_jerk(self) -> float | np.ndarray: ...
    @property
    def angular_velocity(self) -> float | np.ndarray: ...
    @property
    def angular_acceleration(self) -> float | np.ndarray: ...
    @property
    def angular_jerk(self) -> float | np.ndarray: ...

class ScrewParameters:
    axis: np.ndarray
    angle: float
    pitch: float
    r: np.ndarray
    r90: np.ndarray
    axis_point: np.ndarray
    def r_at(self, phi: float) -> np.ndarray: ...

class SoftMotionProfile:
    def __init__(self, distance: float, v_max: float, a_max: float, j_max: float) -> None: ...
    distance: float
    t_j: float
    t_a: float
    t_v: float
    duration: float
    v_max: float
    a_max: float
    j_max: float
    switch_times: list[float]
    @overload
    def position(self, t: float) -> float: ...
    @overload
    def position(self, t: npt.ArrayLike) -> np.ndarray: ...
    @overload
    def velocity(self, t: float) -> float: ...
    @overload
    def velocity(self, t: npt.ArrayLike) -> np.ndarray: ...
    @overload
    def acceleration(self, t: float) -> float: ...
    @overload
    def acceleration(self, t: npt.ArrayLike) -> np.ndarray: ...
    @overload
    def jerk(self, t: float) -> float: ...
    @overload
    def jerk(self, t: npt.ArrayLike) -> np.ndarray: ...

class Motion:
    kind: str
    duration: float
    screw: ScrewParameters
    profile: SoftMotionProfile
    twist_log: np.ndarray
    direction: np.ndarray
    length: float
    profile_limits: tuple[float, float, float]
    limits_searched: bool
    start_pose: np.ndarray
    end_pose: np.ndarray
    def pose(self, t: _Times) -> np.ndarray: ...
    def twist(self, t: _Times) -> np.ndarray: ...
    def acceleration(self, t: _Times) -> np.ndarray: ...
    def jerk(self, t: _Times) -> np.ndarray: ...

def plan_motion(H_start: npt.ArrayLike, H_end: npt.ArrayLike, limits: MotionLimits) -> Motion: ...

class MotionSequence:
    def __init__(self, poses: Sequence[npt.ArrayLike], limits: MotionLimits | Sequence[MotionLimits],
                 rest: float | Sequence[float] = 2.0, start_time: float = 0.0) -> None: ...
    motions: list[Motion]
    start_times: list[float]
    start_time: float
    end_time: float
    duration: float
    def pose(self, t: _Times) -> np.ndarray: ...
    def twist(self, t: _Times) -> np.ndarray: ...
    def acceleration(self, t: _Times) -> np.ndarray: ...
    def jerk(self, t: _Times) -> np.ndarray: ...

def benchmark_motion(H_start: npt.ArrayLike, H_end: npt.ArrayLike, limits: MotionLimits,
                     plans: int = 100000, samples: int = 1000000) -> dict[str, float]: ...
def benchmark_profile(distance: float, v_max: float, a_max: float, j_max: float,
                      iterations: int = 1000000) -> tuple[float, float]: ...

# --- linemod (bind_linemod.cpp) ---

# --- render (bind_render.cpp) ---

# --- icp (bind_icp.cpp) ---

# --- pose (bind_pose.cpp) ---

# --- io (bind_io.cpp) ---
