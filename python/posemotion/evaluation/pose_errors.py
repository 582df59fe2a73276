"""How far one pose estimate is from the ground truth and from the measured depth.

Made for a ground truth whose depth is not trusted (an ArUco board's, as in the bundled
bearing frame, whose model surface lies about 37 mm in front of the sensor's depth) and
for bodies of revolution, whose spin about their axis no camera or gripper can see:

* ``axis_rotation_deg``: the angle between the estimated and the true symmetry axes;
* ``reprojection_px``: the mean image distance of the model's points after the spin about
  the axis that best explains the ground truth (a spin maps the model onto itself but
  moves each point), beside the plain point-to-same-point distance;
* ``depth_residual_mm``: |median(measured - rendered)| over the estimate's silhouette, the
  surface's offset against the sensor (the median of absolute residuals, also reported,
  adds the sensor's noise, which no pose can remove);
* the full rotation and translation errors, for information.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import project, rotation_angle_deg, se3_exp, validate_intrinsics, validate_pose
from ..io.mesh import Mesh
from ..render import render
from .metrics import translation_error

__all__ = [
    "MAX_DEPTH_RESIDUAL_MM",
    "MAX_REPROJECTION_PX",
    "MAX_ROTATION_DEG",
    "PoseErrors",
    "depth_residual_mm",
    "depth_residuals_mm",
    "pose_errors",
]

#: Default acceptance bounds of :meth:`PoseErrors.passes`: degrees, pixels, millimetres.
MAX_ROTATION_DEG = 3.0
MAX_REPROJECTION_PX = 3.0
MAX_DEPTH_RESIDUAL_MM = 3.0

#: The default symmetry axis (model frame): model y, the bundled bearing housing's.
DEFAULT_AXIS = (0.0, 1.0, 0.0)


def _vector_angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two vectors, degrees: atan2(|a x b|, a.b) keeps full precision near 0."""
    return math.degrees(math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b)))


@dataclass(frozen=True)
class PoseErrors:
    """How an estimate ``T_est`` compares with the ground truth and with the measured depth."""

    rotation_deg: float  # full rotation error (not symmetry-aware)
    axis_rotation_deg: float  # angle between the estimated and true symmetry axes (acceptance)
    translation_mm: float  # against the ArUco ground truth (its depth is ~37 mm off)
    reprojection_px: float  # mean pixel distance of the model's points, best spin about the axis (acceptance)
    reprojection_plain_px: float  # the same without the spin (point-to-same-point)
    depth_residual_mm: float  # |median(measured - rendered)| depth over the estimate's silhouette
    depth_residual_abs_mm: float  # median |measured - rendered|: offset plus the sensor's noise
    depth_residual_gt_mm: float  # the same for the ground-truth pose
    depth_pixels: int  # pixels where both the render and the sensor have depth

    def passes(
        self,
        max_axis_rotation_deg: float = MAX_ROTATION_DEG,
        max_reprojection_px: float = MAX_REPROJECTION_PX,
        max_depth_residual_mm: float = MAX_DEPTH_RESIDUAL_MM,
    ) -> bool:
        """Whether all three acceptance measures are within their bounds (degrees, pixels, mm)."""
        return (
            self.axis_rotation_deg <= max_axis_rotation_deg
            and self.reprojection_px <= max_reprojection_px
            and self.depth_residual_mm <= max_depth_residual_mm
        )


def depth_residuals_mm(mesh: Mesh, T_cam_obj: np.ndarray, K: np.ndarray, depth_mm: np.ndarray) -> np.ndarray:
    """measured - rendered depth (mm) at the pixels of the rendered silhouette where the sensor
    has a measurement (empty if there are none)."""
    H, W = depth_mm.shape
    r = render(mesh, T_cam_obj, K, (W, H), crop=True, normals=False, color=False)
    x0, y0 = r.offset
    rendered = r.depth_mm.astype(np.float64)
    measured = depth_mm[y0 : y0 + rendered.shape[0], x0 : x0 + rendered.shape[1]].astype(np.float64)
    both = (rendered > 0) & (measured > 0)
    return measured[both] - rendered[both]


def depth_residual_mm(mesh: Mesh, T_cam_obj: np.ndarray, K: np.ndarray, depth_mm: np.ndarray) -> tuple[float, int]:
    """How far the pose's visible surface lies from the measured one: |median(measured -
    rendered)| (mm) over the rendered silhouette, and the number of pixels (``nan, 0`` if
    none). The signed median is the surface's offset, the way the ground truth's 37 mm was
    measured; the median of absolute residuals would add the sensor's noise (about +-25 mm
    on this metal part), which no pose can remove."""
    r = depth_residuals_mm(mesh, T_cam_obj, K, depth_mm)
    if r.size == 0:
        return float("nan"), 0
    return float(abs(np.median(r))), int(r.size)


def pose_errors(T_est, T_gt, mesh: Mesh, K, depth_mm: np.ndarray, axis=DEFAULT_AXIS) -> PoseErrors:
    """The measures of the module doc for an estimate ``T_est`` against ``T_gt`` (4x4, metres);
    ``mesh`` in metres, ``depth_mm`` the frame's HxW uint16 depth, ``axis`` the model's axis of
    revolution (model frame)."""
    T_est = validate_pose(np.asarray(T_est, float), "T_est")
    T_gt = validate_pose(np.asarray(T_gt, float), "T_gt")
    K = validate_intrinsics(K)
    depth_mm = np.asarray(depth_mm)
    if depth_mm.ndim != 2 or depth_mm.dtype != np.uint16:
        raise ValueError(f"depth_mm: expected an HxW uint16 image, got {depth_mm.dtype} {depth_mm.shape}")
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    axis_angle = _vector_angle_deg(T_est[:3, :3] @ a, T_gt[:3, :3] @ a)
    X = mesh.vertices
    uv_gt = project(X, T_gt, K)

    def reprojection(T, pts=slice(None)):
        return float(np.linalg.norm(project(X[pts], T, K) - uv_gt[pts], axis=1).mean())

    reproj_plain = reprojection(T_est)
    # A spin about the axis of revolution maps the model onto itself but moves each point:
    # compare the model's points after the spin that best explains the ground truth
    # (a 5-degree grid on a subset, then 0.05 degree steps around the best).
    sub = slice(None, None, max(1, len(X) // 2000))

    def spin(phi):
        return T_est @ se3_exp(np.r_[a * phi, 0.0, 0.0, 0.0])

    grid = np.radians(np.arange(0.0, 360.0, 5.0))
    best = grid[int(np.argmin([reprojection(spin(p), sub) for p in grid]))]
    fine = best + np.radians(np.arange(-5.0, 5.0001, 0.05))
    best = fine[int(np.argmin([reprojection(spin(p), sub) for p in fine]))]
    reproj = min(reprojection(spin(best)), reproj_plain)
    res, n = depth_residual_mm(mesh, T_est, K, depth_mm)
    res_gt, _ = depth_residual_mm(mesh, T_gt, K, depth_mm)
    r_all = depth_residuals_mm(mesh, T_est, K, depth_mm)
    res_abs = float(np.median(np.abs(r_all))) if r_all.size else float("nan")
    return PoseErrors(
        rotation_deg=rotation_angle_deg(T_est, T_gt),
        axis_rotation_deg=axis_angle,
        translation_mm=1000.0 * translation_error(T_est, T_gt),
        reprojection_px=reproj,
        reprojection_plain_px=reproj_plain,
        depth_residual_mm=res,
        depth_residual_abs_mm=res_abs,
        depth_residual_gt_mm=res_gt,
        depth_pixels=n,
    )
