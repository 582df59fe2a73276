"""Refinement of a hypothesis against the scene depth.

1. Shift along the viewing ray so that the median depth residual of the visible surface is
   zero (eq. 3.26 over the whole visible surface; the image position is kept).
2. Projective point-to-plane ICP (``_core.icp_projective``) of the visible model points the
   scene does not occlude, with a shrinking correspondence gate (coarse capture, then
   precision). It is kept only when it does not lower the (occlusion-aware) dense depth
   agreement and turns the object by at most ``max_icp_rotation_deg``: on a smooth or noisy
   depth map, or a small object on a large plane, ICP slides, and the template's orientation
   is then the better one.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional

import numpy as np

from .. import _core
from .._util import subsample_evenly
from ..geometry import backproject, rigid_inverse, rotation_angle, transform_points
from ..io.mesh import Mesh
from .checks import HypothesisChecks
from .hypothesis import PoseHypothesis
from .scene import Scene, render_crop

__all__ = ["DepthRefinement"]

#: Correspondence gates of the ICP passes, as fractions of the class's gate (one
#: ``_core.icp_projective`` call: the passes share the depth region and its normals).
ICP_GATE_SCHEDULE = (1.0, 0.5, 0.25)


class DepthRefinement:
    """The depth refinement (module doc) for a set of meshes."""

    def __init__(self, meshes: Mapping[str, Mesh], checks: HypothesisChecks):
        self.meshes = meshes
        self.checks = checks
        self.settings = checks.settings

    def visible_model_points(
        self, class_id: str, T_cam_obj: np.ndarray, K: np.ndarray, size, depth: Optional[np.ndarray] = None
    ) -> np.ndarray:
        """Model points (object frame, metres) of the surface visible at ``T_cam_obj``: the
        rendered depth back-projected and moved into the object frame, sub-sampled to
        ``refine_points``. With the scene ``depth`` (HxW uint16 mm), pixels where the scene
        lies more than the check tolerance in front of the model are occluded and left out."""
        r = render_crop(self.meshes[class_id], T_cam_obj, K, size)
        ys, xs = np.nonzero(r.mask)
        x0, y0 = r.offset
        if depth is not None and len(xs):
            zs = depth[ys + y0, xs + x0].astype(np.float64) * 1e-3
            seen = (zs <= 0) | (zs >= r.depth[ys, xs] - self.checks.tolerance(class_id))
            ys, xs = ys[seen], xs[seen]
        if len(xs) == 0:
            return np.zeros((0, 3))
        pixels = np.stack([xs + x0, ys + y0], 1).astype(np.float64)
        P = backproject(pixels, r.depth[ys, xs].astype(np.float64), K)
        P = subsample_evenly(P, self.settings.refine_points)
        return transform_points(rigid_inverse(T_cam_obj), P)

    def ray_shift(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene) -> np.ndarray:
        """``T_cam_obj`` moved along its viewing ray onto the measured visible surface (step 1)."""
        depth = scene.require_depth("depth refinement")
        T = T_cam_obj.copy()
        for _ in range(2):
            r = self.checks.render(class_id, T, scene.K, scene.size)
            ys, xs = np.nonzero(r.mask)
            if len(xs) == 0:
                break
            x0, y0 = r.offset
            zs = depth[ys + y0, xs + x0].astype(np.float64) * 1e-3
            zm = r.depth[ys, xs].astype(np.float64)
            ok = zs > 0
            if ok.sum() < 10:
                break
            d = zs[ok] - zm[ok]
            near = np.abs(d - np.median(d)) <= self.checks.tolerance(class_id)
            shift = float(np.median(d[near])) if near.any() else 0.0
            T[:3, 3] *= (T[2, 3] + shift) / T[2, 3]
        return T

    def refine(self, h: PoseHypothesis, scene: Scene, max_turn_deg: Optional[float] = None) -> PoseHypothesis:
        """Refine ``h`` in place against ``scene.depth`` (module doc) and re-score it.
        ``max_turn_deg``: the largest ICP turn kept (default ``max_icp_rotation_deg``)."""
        max_turn = self.settings.max_icp_rotation_deg if max_turn_deg is None else float(max_turn_deg)
        depth = scene.require_depth("depth refinement")
        T1 = self.ray_shift(h.class_id, h.T_cam_obj, scene)
        frac1, _ = self.checks.depth_agreement(h.class_id, T1, depth, scene.K)
        h.T_cam_obj, h.refined = T1, True
        src = self.visible_model_points(h.class_id, T1, scene.K, scene.size, depth)
        if len(src) >= 10:
            gate = self.settings.icp_distance_for(self.checks.diameter[h.class_id])
            try:
                res = _core.icp_projective(
                    src, depth, scene.K, T1, max_distance=gate, window=2, max_iterations=15, passes=ICP_GATE_SCHEDULE
                )
            except ValueError:  # a pass without enough correspondences
                res = None
            if res is not None:
                T = res.T_target_source
                h.icp_rmse, h.icp_fitness = float(res.rmse), float(res.fitness)
                frac2, _ = self.checks.depth_agreement(h.class_id, T, depth, scene.K)
                turn = math.degrees(rotation_angle(T, T1))
                if frac2 >= frac1 and turn <= max_turn:
                    h.T_cam_obj, frac1 = T, frac2
                    h.icp_accepted = True
        if not math.isnan(h.depth_fraction):
            h.depth_fraction = frac1
        h.score = self.checks.score(h)
        return h
