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

# --- icp (bind_icp.cpp) ---

# --- pose (bind_pose.cpp) ---
class RollEstimate:
    theta: float
    resultant: float
    inliers: int

def estimate_inplane_roll(template_angles: npt.ArrayLike, scene_angles: npt.ArrayLike,
                          inlier_band: float = 0.3927) -> RollEstimate: ...
def gradient_angles_at(color: np.ndarray, pixels: npt.ArrayLike, min_magnitude: float = 10.0) -> np.ndarray: ...

class OriginDepth:
    z: float
    inlier_fraction: float
    inliers: int
    valid: int

def depth_from_features(scene_depth_mm: npt.ArrayLike, template_feature_depth_mm: npt.ArrayLike,
                        template_origin_depth_mm: float, tolerance_mm: float = 15.0) -> OriginDepth: ...

class TemplateView:
    T_cam_obj: np.ndarray
    K: np.ndarray
    box_origin_px: np.ndarray
    def __init__(self, T_cam_obj: npt.ArrayLike, K: npt.ArrayLike, box_origin_px: npt.ArrayLike) -> None: ...

def pose_from_match(view: TemplateView, x: float, y: float, K: npt.ArrayLike, roll: float = 0.0,
                    pivot_px: npt.ArrayLike = ..., z_origin: float = ...) -> np.ndarray: ...
def origin_pixel_from_match(view: TemplateView, x: float, y: float, roll: float = 0.0,
                            pivot_px: npt.ArrayLike = ...) -> np.ndarray: ...
def nms_3d(positions: npt.ArrayLike, scores: npt.ArrayLike, class_ids: npt.ArrayLike,
           radius_per_class: npt.ArrayLike) -> list[int]: ...

# --- io (bind_io.cpp) ---

# --- image io (bind_image_io.cpp) ---
def read_color(path: str) -> npt.NDArray[np.uint8]: ...
def read_depth(path: str) -> npt.NDArray[np.uint16]: ...
def write_png(path: str, image: np.ndarray) -> None: ...
def read_opencv_yaml_matrix(path: str, key: str) -> npt.NDArray[np.float64]: ...
