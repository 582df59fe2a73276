"""Type stubs of the private extension posemotion._core (keep in step with python/bindings).

One section per binding file; each area edits only its own section.
"""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str
PYBIND11_VERSION: int
MAX_IMAGE_PIXELS: int  # largest image an entry point accepts (pixels)
MAX_POINTS: int  # largest point set an entry point accepts
MAX_THREADS: int  # largest num_threads

# --- geometry (bind_geometry.cpp) ---
ORTHONORMAL_TOLERANCE: float

def skew(w: npt.ArrayLike) -> np.ndarray: ...
def vee(S: npt.ArrayLike) -> np.ndarray: ...
def validate_pose(H: npt.ArrayLike, name: str = "H") -> np.ndarray: ...
def project_to_so3(M: npt.ArrayLike) -> np.ndarray: ...
def rigid_inverse(H: npt.ArrayLike) -> np.ndarray: ...
def rodrigues(axis: npt.ArrayLike, angle: float) -> np.ndarray: ...
def so3_log(R: npt.ArrayLike) -> np.ndarray: ...
def axis_angle(R: npt.ArrayLike) -> tuple[np.ndarray, float]: ...
def se3_exp(xi: npt.ArrayLike) -> np.ndarray: ...
def se3_log(H: npt.ArrayLike) -> np.ndarray: ...
def validate_intrinsics(K: npt.ArrayLike, name: str = "K") -> npt.NDArray[np.float64]: ...
def project_points(points: npt.ArrayLike, T_cam_obj: npt.ArrayLike, K: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
def backproject_pixels(pixels: npt.ArrayLike, z: npt.ArrayLike, K: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
def rotation_angle(R_a: npt.ArrayLike, R_b: npt.ArrayLike) -> float: ...
def rotation_angles(R_a: npt.ArrayLike, R_b: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
def rgb_to_hue_saturation(rgb: npt.NDArray[np.uint8]) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def dilate_mask(mask: Union[npt.NDArray[np.bool_], npt.NDArray[np.uint8]], radius: int) -> npt.NDArray[np.bool_]: ...
def max_filter(image: npt.NDArray[np.float64], radius: int) -> npt.NDArray[np.float64]: ...

# --- motion (bind_motion.cpp) ---

_Limit = Union[float, Sequence[float], npt.ArrayLike]
_Times = Union[float, npt.ArrayLike]
MOTION_ANGLE_TOLERANCE: float
MOTION_POSITION_TOLERANCE: float

class MotionLimits:
    def __init__(
        self,
        *,
        linear_velocity: _Limit,
        linear_acceleration: _Limit,
        linear_jerk: _Limit,
        angular_velocity: _Limit,
        angular_acceleration: _Limit,
        angular_jerk: _Limit,
        point: npt.ArrayLike | None = None,
    ) -> None: ...
    @property
    def point(self) -> np.ndarray: ...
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
    duration_lower_bound: float
    switch_times: list[float]
    start_pose: np.ndarray
    end_pose: np.ndarray
    limits: MotionLimits
    starts_at_rest: bool
    def stop_at(self, t: float) -> Motion: ...
    def replan(self, t: float, H_goal: npt.ArrayLike) -> Motion: ...
    def pose(self, t: _Times) -> np.ndarray: ...
    def twist(self, t: _Times) -> np.ndarray: ...
    def acceleration(self, t: _Times) -> np.ndarray: ...
    def jerk(self, t: _Times) -> np.ndarray: ...
    def sample(self, t: _Times) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...

def plan_motion(
    H_start: npt.ArrayLike,
    H_end: npt.ArrayLike,
    limits: MotionLimits,
    *,
    twist: npt.ArrayLike | None = None,
    acceleration: npt.ArrayLike | None = None,
) -> Motion: ...

class JerkProfile:
    duration: float
    switch_times: list[float]
    jerks: list[float]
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

def plan_profile_to_rest(
    p0: float, v0: float, a0: float, target: float, v_max: float, a_max: float, j_max: float
) -> JerkProfile: ...
def plan_profile_stop(p0: float, v0: float, a0: float, v_max: float, a_max: float, j_max: float) -> JerkProfile: ...

class MotionSequence:
    def __init__(
        self,
        poses: Sequence[npt.ArrayLike],
        limits: MotionLimits | Sequence[MotionLimits],
        rest: float | Sequence[float] = 2.0,
        start_time: float = 0.0,
    ) -> None: ...
    motions: list[Motion]
    start_times: list[float]
    start_time: float
    end_time: float
    duration: float
    def pose(self, t: _Times) -> np.ndarray: ...
    def twist(self, t: _Times) -> np.ndarray: ...
    def acceleration(self, t: _Times) -> np.ndarray: ...
    def jerk(self, t: _Times) -> np.ndarray: ...
    def sample(self, t: _Times) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...

def benchmark_motion(
    H_start: npt.ArrayLike, H_end: npt.ArrayLike, limits: MotionLimits, plans: int = 100000, samples: int = 1000000
) -> dict[str, float]: ...
def benchmark_profile(
    distance: float, v_max: float, a_max: float, j_max: float, iterations: int = 1000000
) -> tuple[float, float]: ...

# --- linemod (bind_linemod.cpp) ---
class LinemodMatch:
    x: int
    y: int
    width: int
    height: int
    similarity: float
    raw: int
    class_id: str
    template_id: int

class LinemodLearnResult:
    added: bool
    template_id: int
    best_similarity: float
    reason: str

def linemod_color_name(label: int) -> str: ...
def _linemod_image_address(image: np.ndarray, kind: str) -> int: ...

class LinemodDetector:
    def __init__(
        self,
        modalities: Sequence[str] = ("color_gradient",),
        T: Sequence[int] = (5, 8),
        num_features: int = 63,
        *,
        min_features: int = 0,
        weak_threshold: float = 10.0,
        strong_threshold: float = 55.0,
        max_depth_mm: int = 2000,
        depth_jump_mm: int = 50,
        opencv_parity: bool = False,
        num_threads: int = 1,
        nms_iou: float = 0.5,
    ) -> None: ...
    @property
    def modalities(self) -> list[str]: ...
    @property
    def T(self) -> list[int]: ...
    @property
    def num_features(self) -> int: ...
    @property
    def opencv_parity(self) -> bool: ...
    num_threads: int
    @property
    def class_ids(self) -> list[str]: ...
    def num_templates(self, class_id: str | None = None) -> int: ...
    def add_template(
        self,
        class_id: str,
        color: np.ndarray,
        mask: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        T_cam_obj: npt.ArrayLike | None = None,
    ) -> int: ...
    def match(
        self,
        color: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        threshold: float = 80.0,
        class_ids: str | Sequence[str] | None = None,
        nms: bool = True,
    ) -> list[LinemodMatch]: ...
    def similarity(
        self,
        template_id: int,
        color: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        *,
        x: int,
        y: int,
    ) -> LinemodMatch: ...
    def learn(
        self,
        class_id: str,
        color: np.ndarray,
        mask: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        t_low: float = 70.0,
        t_high: float = 90.0,
        T_cam_obj: npt.ArrayLike | None = None,
    ) -> LinemodLearnResult: ...
    def quantize(
        self, color: np.ndarray, depth: np.ndarray | None = None, K: npt.ArrayLike | None = None
    ) -> dict[str, np.ndarray]: ...
    def template_info(self, template_id: int) -> dict[str, Any]: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def load(path: str) -> LinemodDetector: ...
    def save_opencv(self, directory: str) -> None: ...
    @staticmethod
    def load_opencv(directory: str) -> LinemodDetector: ...
    def merge(self, other: LinemodDetector) -> None: ...
    def copy(self, templates: bool = True) -> LinemodDetector: ...
    def __getstate__(self) -> bytes: ...
    def __setstate__(self, arg0: bytes) -> None: ...
    def __len__(self) -> int: ...

# --- render (bind_render.cpp) ---
RENDER_DEFAULT_GREY: int
RENDER_AMBIENT: float

class Renderer:
    def __init__(self, mesh: Mesh) -> None: ...
    @property
    def face_count(self) -> int: ...
    @property
    def closed_outward(self) -> bool: ...
    def render(
        self,
        T_cam_obj: npt.ArrayLike,
        K: npt.ArrayLike,
        size: Tuple[int, int],
        znear: float = 0.01,
        cull_back: bool = False,
        auto_cull: bool = False,
        shade: bool = True,
        normals: bool = True,
        color: bool = True,
    ) -> Dict[str, Any]: ...
    def render_many(
        self,
        T_cam_obj: npt.ArrayLike,
        K: npt.ArrayLike,
        size: Tuple[int, int],
        znear: float = 0.01,
        cull_back: bool = False,
        auto_cull: bool = False,
        shade: bool = True,
        normals: bool = True,
        color: bool = True,
        threads: int = 0,
    ) -> List[Dict[str, Any]]: ...

def icosphere_directions(subdivisions: int) -> np.ndarray: ...
def look_at_origin(position: npt.ArrayLike, inplane: float = 0.0) -> np.ndarray: ...
def sample_views(
    method: str,
    n: int,
    subdivisions: int,
    min_elevation: float,
    max_elevation: float,
    radii: Sequence[float],
    inplane: Sequence[float],
) -> Dict[str, np.ndarray]: ...

# --- icp (bind_icp.cpp) ---

class IcpResult:
    @property
    def T_target_source(self) -> np.ndarray: ...
    converged: bool
    iterations: int
    rmse: float
    fitness: float
    num_correspondences: int
    reason: str

def icp(
    source: npt.ArrayLike,
    target: npt.ArrayLike,
    T_init: Optional[npt.ArrayLike] = None,
    method: str = "point_to_plane",
    target_normals: Optional[npt.ArrayLike] = None,
    max_iterations: int = 50,
    max_distance: float = 0.02,
    *,
    source_normals: Optional[npt.ArrayLike] = None,
    max_normal_angle: float = ...,
    rotation_tolerance: float = 1e-6,
    translation_tolerance: float = 1e-6,
    kernel: str = "none",
    kernel_scale: float = 0.01,
    min_correspondences: int = 10,
    num_threads: int = 0,
    normal_neighbours: int = 20,
    source_covariances: Optional[npt.ArrayLike] = None,
    target_covariances: Optional[npt.ArrayLike] = None,
    covariance_neighbours: int = 20,
    covariance_epsilon: float = 1e-3,
) -> IcpResult: ...
def estimate_covariances(
    points: npt.ArrayLike, k: int = 20, epsilon: float = 1e-3, num_threads: int = 0
) -> np.ndarray: ...
def icp_projective(
    source: npt.ArrayLike,
    depth: np.ndarray,
    K: npt.ArrayLike,
    T_init: npt.ArrayLike,
    depth_scale: float = 0.001,
    method: str = "point_to_plane",
    window: int = 1,
    max_iterations: int = 30,
    max_distance: float = 0.02,
    *,
    source_normals: Optional[npt.ArrayLike] = None,
    max_normal_angle: float = ...,
    rotation_tolerance: float = 1e-6,
    translation_tolerance: float = 1e-6,
    kernel: str = "none",
    kernel_scale: float = 0.01,
    min_correspondences: int = 10,
    num_threads: int = 0,
    passes: Optional[Sequence[float]] = None,
) -> IcpResult: ...
def depth_to_points(
    depth: np.ndarray, K: npt.ArrayLike, depth_scale: float = 0.001, organized: bool = False
) -> np.ndarray: ...
def estimate_normals_knn(
    points: npt.ArrayLike, k: int = 20, viewpoint: npt.ArrayLike = (0.0, 0.0, 0.0), num_threads: int = 0
) -> np.ndarray: ...
def estimate_normals_organized(
    points: np.ndarray, viewpoint: npt.ArrayLike, max_depth_jump: float = 0.05
) -> np.ndarray: ...
def voxel_downsample(
    points: npt.ArrayLike, voxel_size: float, normals: Optional[npt.ArrayLike] = None
) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]: ...
def nearest_distances(query: npt.ArrayLike, points: npt.ArrayLike, num_threads: int = 0) -> npt.NDArray[np.float64]: ...

# --- pose (bind_pose.cpp) ---
class RollEstimate:
    theta: float
    resultant: float
    inliers: int

def estimate_inplane_roll(
    template_angles: npt.ArrayLike, scene_angles: npt.ArrayLike, inlier_band: float = 0.3927
) -> RollEstimate: ...
def gradient_angles_at(color: np.ndarray, pixels: npt.ArrayLike, min_magnitude: float = 10.0) -> np.ndarray: ...
def gradient_angle_image(color: np.ndarray, min_magnitude: float = 10.0) -> np.ndarray: ...
def gradient_doubled_image(color: np.ndarray, min_magnitude: float = 10.0) -> npt.NDArray[np.float32]: ...
def align_corners_and_rolls(
    scene_orientations: np.ndarray,
    feature_xy: Sequence[npt.ArrayLike],
    feature_angles: Sequence[npt.ArrayLike],
    pivots: npt.ArrayLike,
    corners: npt.ArrayLike,
    radius: int = 3,
    roll_iterations: int = 6,
    threads: int = 0,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def align_corner_and_roll(
    scene_angles: np.ndarray,
    feature_xy: npt.ArrayLike,
    feature_angles: npt.ArrayLike,
    pivot: npt.ArrayLike,
    corner: npt.ArrayLike,
    radius: int = 3,
    roll_iterations: int = 6,
) -> Tuple[np.ndarray, float, float]: ...

class OriginDepth:
    z: float
    inlier_fraction: float
    inliers: int
    valid: int

def depth_from_features(
    scene_depth_mm: npt.ArrayLike,
    template_feature_depth_mm: npt.ArrayLike,
    template_origin_depth_mm: float,
    tolerance_mm: float = 15.0,
) -> OriginDepth: ...

class ColorSampleBank:
    """The colour check from surface samples taken once per template set (thread-safe)."""

    def __init__(
        self,
        renderer: Renderer,
        samples: int = 200,
        grey_saturation: float = 0.25,
        hue_tolerance_deg: float = 30.0,
        resolution: float = 1.0,
    ) -> None: ...
    def agreements(
        self,
        template_ids: npt.ArrayLike,
        T_train: npt.ArrayLike,
        K_train: npt.ArrayLike,
        T_cam_obj: npt.ArrayLike,
        K: npt.ArrayLike,
        color: npt.NDArray[np.uint8],
        threads: int = 0,
    ) -> npt.NDArray[np.float64]: ...
    def __len__(self) -> int: ...

def color_agreements(
    renderer: Renderer,
    T_cam_obj: npt.ArrayLike,
    K: npt.ArrayLike,
    color: npt.NDArray[np.uint8],
    samples: int = 200,
    grey_saturation: float = 0.25,
    hue_tolerance_deg: float = 30.0,
    resolution: float = 1.0,
    threads: int = 0,
) -> npt.NDArray[np.float64]: ...
def verify_agreements(
    renderer: Renderer,
    T_cam_obj: npt.ArrayLike,
    K: npt.ArrayLike,
    color: npt.NDArray[np.uint8],
    depth: npt.NDArray[np.uint16],
    doubled: npt.NDArray[np.float32],
    tolerance: float,
    colored: bool = True,
    min_visible_share: float = 0.25,
    ring_inner: int = 2,
    ring_outer: int = 5,
    threads: int = 0,
) -> npt.NDArray[np.float64]: ...
def refine_depth(
    check: Renderer,
    model: Renderer,
    T_cam_obj: npt.ArrayLike,
    K: npt.ArrayLike,
    depth: npt.NDArray[np.uint16],
    tolerance: float,
    gate: float,
    gate_schedule: Sequence[float] = ...,
    model_points: int = 1000,
    window: int = 2,
    max_iterations: int = 15,
    max_turn_deg: float = 10.0,
    ray_shift_iterations: int = 2,
    min_visible_share: float = 0.25,
    compare_agreement: bool = True,
    max_ray_shift: float = ...,
    threads: int = 0,
) -> Dict[str, npt.NDArray[Any]]: ...
def visible_model_points(
    model: Renderer,
    T_cam_obj: npt.ArrayLike,
    K: npt.ArrayLike,
    size: Tuple[int, int],
    depth: Optional[npt.NDArray[np.uint16]] = None,
    tolerance: float = 0.01,
    max_points: int = 1000,
) -> npt.NDArray[np.float64]: ...
def color_agreement(
    scene_rgb: npt.NDArray[np.uint8],
    model_rgb: npt.NDArray[np.uint8],
    grey_saturation: float = 0.25,
    hue_tolerance_deg: float = 30.0,
) -> float: ...
def feature_depth_check(
    depth: npt.NDArray[np.uint16],
    xy: npt.ArrayLike,
    feature_depth_mm: npt.ArrayLike,
    z_train_mm: float,
    tolerance_mm: float,
    window: int = 2,
) -> tuple[float, float]: ...

class TemplateView:
    T_cam_obj: np.ndarray
    K: np.ndarray
    box_origin_px: np.ndarray
    def __init__(self, T_cam_obj: npt.ArrayLike, K: npt.ArrayLike, box_origin_px: npt.ArrayLike) -> None: ...

def pose_from_match(
    view: TemplateView,
    x: float,
    y: float,
    K: npt.ArrayLike,
    roll: float = 0.0,
    pivot_px: npt.ArrayLike = ...,
    z_origin: float = ...,
) -> np.ndarray: ...
def origin_pixel_from_match(
    view: TemplateView, x: float, y: float, roll: float = 0.0, pivot_px: npt.ArrayLike = ...
) -> np.ndarray: ...
def nms_3d(
    positions: npt.ArrayLike, scores: npt.ArrayLike, class_ids: npt.ArrayLike, radius_per_class: npt.ArrayLike
) -> list[int]: ...

# --- io (bind_io.cpp: meshes, images, point sets) ---

class Mesh:
    def __init__(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        colors: Optional[npt.ArrayLike] = None,
    ) -> None: ...
    @staticmethod
    def load(path: str, scale: float = 1.0) -> Mesh: ...
    @property
    def vertices(self) -> np.ndarray: ...
    @property
    def faces(self) -> np.ndarray: ...
    @property
    def normals(self) -> Optional[np.ndarray]: ...
    @property
    def colors(self) -> Optional[np.ndarray]: ...
    def diameter(self) -> float: ...
    def cluster_vertices(self, cell: float) -> Mesh: ...
    def is_closed_oriented(self) -> bool: ...
    def signed_volume(self) -> float: ...
    def save_ply(self, path: str, binary: bool = True, scale: float = 1.0) -> None: ...

def read_color(path: str) -> npt.NDArray[np.uint8]: ...
def read_depth(path: str) -> npt.NDArray[np.uint16]: ...
def write_png(path: str, image: np.ndarray) -> None: ...
def read_opencv_yaml_matrix(path: str, key: str) -> npt.NDArray[np.float64]: ...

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

# --- training (bind_training.cpp; cpp/training/train_views.hpp) ---
def train_views(
    detector: LinemodDetector,
    renderer: Renderer,
    class_id: str,
    K: npt.ArrayLike,
    size: Tuple[int, int],
    views: npt.ArrayLike,
    threads: int = 0,
    pad_px: int = 6,
    cull_back: bool = False,
    auto_cull: bool = True,
    shade: bool = True,
) -> Tuple[List[int], List[str]]: ...
