"""Poses from a detector whose template sets were registered from real frames (no mesh).

Orientation (eq. 3.6-3.9): the matched set's registered ``T_cam_obj`` composed with the
residual in-plane roll theta_p, estimated from the template's unquantised gradient
orientations against the scene's (``_core.align_corners_and_rolls``, the corner searched a
few pixels around the match). Position (eq. 3.26): the features' depths stored at
registration minus their offsets to the virtual origin give the origin's depth in the new
frame (``_core.depth_from_features``); the origin lies on the ray through its pixel
(``_core.pose_from_match``). Without depth the template's distance is used.

With a mesh in the registration's object frame, :class:`posemotion.pose.PoseEstimator`
(checks, ICP refinement) is the tool instead; :class:`RegisteredPoseEstimator` picks it.
"""

from __future__ import annotations

from typing import List, Optional, Sequence

import numpy as np

from .. import _core
from ..io.mesh import Mesh
from ..pose import PoseEstimator, PoseHypothesis
from ..pose.scene import Scene, sample_image
from ..pose.templates import TemplateLibrary, rotate_about

__all__ = ["RegisteredPoseEstimator"]

ALIGN_RADIUS_PX = 3
ROLL_ITERATIONS = 6


class RegisteredPoseEstimator:
    """Pose hypotheses, best first, from a detector of registered sets (module doc).

    ``mesh``: optional, in the object frame of the registration (then the estimate is
    :class:`~posemotion.pose.PoseEstimator`'s, with ICP); ``depth_tolerance_mm``: inlier
    band of eq. 3.26's feature depths."""

    def __init__(self, detector, mesh: Optional[Mesh] = None, *, depth_tolerance_mm: float = 15.0):
        if not hasattr(detector, "match") or not hasattr(detector, "template_info"):
            raise ValueError(f"detector: expected a posemotion.linemod.Detector, got {type(detector).__name__}")
        if not (depth_tolerance_mm > 0):
            raise ValueError(f"depth_tolerance_mm: expected a positive number, got {depth_tolerance_mm!r}")
        self.detector = detector
        self.templates = TemplateLibrary(detector)
        self.depth_tolerance_mm = float(depth_tolerance_mm)
        self.full: Optional[PoseEstimator] = None
        if mesh is not None:
            self.full = PoseEstimator(detector, {c: mesh for c in detector.class_ids})

    def estimate(
        self,
        color: np.ndarray,
        depth: Optional[np.ndarray] = None,
        K=None,
        *,
        threshold: float = 80.0,
        class_ids: Optional[Sequence[str]] = None,
        max_hypotheses: int = 5,
    ) -> List[PoseHypothesis]:
        """Hypotheses of the best ``max_hypotheses`` matches at >= ``threshold`` percent."""
        if self.full is not None:
            return self.full.estimate(color, depth, K, class_ids=class_ids, threshold=threshold)
        scene = Scene(color, depth, K)
        matches = self.detector.match(
            scene.color, depth=scene.depth, K=scene.K, threshold=threshold, class_ids=class_ids
        )
        return [self._hypothesis(m, scene) for m in matches[:max_hypotheses]]

    def _hypothesis(self, m, scene: Scene) -> PoseHypothesis:
        g = self.templates[m.template_id]
        corner = np.array([m.x, m.y], dtype=np.float64)
        roll = 0.0
        if len(g.grad_xy) >= 3:
            cs, rolls, _ = _core.align_corners_and_rolls(
                scene.doubled,
                [g.grad_xy],
                [g.grad_angle],
                g.pivot[None],
                corner[None],
                ALIGN_RADIUS_PX,
                ROLL_ITERATIONS,
            )
            corner, roll = np.asarray(cs[0], dtype=np.float64), float(rolls[0])
        z, fraction = float("nan"), float("nan")
        if scene.depth is not None and len(g.depth_xy):
            zs, inside = sample_image(scene.depth, rotate_about(g.depth_xy, g.pivot, roll) + corner)
            zs = np.where(inside, zs.astype(np.float64), 0.0)
            if np.any(zs > 0):
                od = _core.depth_from_features(zs, g.depth_mm, 1000.0 * g.T_cam_obj[2, 3], self.depth_tolerance_mm)
                z, fraction = float(od.z), float(od.inlier_fraction)
        T = _core.pose_from_match(g.view, float(corner[0]), float(corner[1]), scene.K, roll, g.pivot, z)
        h = PoseHypothesis(
            m.class_id, T, m.similarity / 100.0, int(m.template_id), similarity=float(m.similarity), roll=roll, match=m
        )
        h.depth_fraction = fraction
        return h
