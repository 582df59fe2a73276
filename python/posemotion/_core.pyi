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

# --- motion (bind_motion.cpp) ---

# --- linemod (bind_linemod.cpp) ---

# --- render (bind_render.cpp) ---

# --- icp (bind_icp.cpp; also binds the point-set readers of cpp/io/point_cloud.hpp) ---
from typing import Optional, Tuple, Union

class IcpResult:
    @property
    def T_target_source(self) -> np.ndarray: ...
    converged: bool
    iterations: int
    rmse: float
    fitness: float
    num_correspondences: int
    reason: str

def icp(source: npt.ArrayLike, target: npt.ArrayLike, T_init: Optional[npt.ArrayLike] = None,
        method: str = "point_to_plane", target_normals: Optional[npt.ArrayLike] = None,
        max_iterations: int = 50, max_distance: float = 0.02, *,
        source_normals: Optional[npt.ArrayLike] = None, max_normal_angle: float = ...,
        rotation_tolerance: float = 1e-6, translation_tolerance: float = 1e-6,
        kernel: str = "none", kernel_scale: float = 0.01, min_correspondences: int = 10,
        num_threads: int = 0, normal_neighbours: int = 20) -> IcpResult: ...
def icp_projective(source: npt.ArrayLike, depth: np.ndarray, K: npt.ArrayLike, T_init: npt.ArrayLike,
                   depth_scale: float = 0.001, method: str = "point_to_plane", window: int = 1,
                   max_iterations: int = 30, max_distance: float = 0.02, *,
                   source_normals: Optional[npt.ArrayLike] = None, max_normal_angle: float = ...,
                   rotation_tolerance: float = 1e-6, translation_tolerance: float = 1e-6,
                   kernel: str = "none", kernel_scale: float = 0.01, min_correspondences: int = 10,
                   num_threads: int = 0) -> IcpResult: ...
def depth_to_points(depth: np.ndarray, K: npt.ArrayLike, depth_scale: float = 0.001,
                    organized: bool = False) -> np.ndarray: ...
def estimate_normals_knn(points: npt.ArrayLike, k: int = 20, viewpoint: npt.ArrayLike = ...,
                         num_threads: int = 0) -> np.ndarray: ...
def estimate_normals_organized(points: np.ndarray, viewpoint: npt.ArrayLike,
                               max_depth_jump: float = 0.05) -> np.ndarray: ...
def voxel_downsample(points: npt.ArrayLike, voxel_size: float,
                     normals: Optional[npt.ArrayLike] = None) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]: ...

class PointCloudData:
    @property
    def points(self) -> np.ndarray: ...
    @property
    def normals(self) -> Optional[np.ndarray]: ...
    @property
    def colors(self) -> Optional[np.ndarray]: ...
    organized: bool
    width: int
    height: int
    def __len__(self) -> int: ...

def read_point_cloud(path: str) -> PointCloudData: ...

# --- pose (bind_pose.cpp) ---

# --- io (bind_io.cpp) ---
