"""Support-plane constraint for objects resting on a table (tabletop-robotics prior).

An object standing on a flat support has its rest axis (the axis of revolution of an
upright part, or the normal of the face it stands on) along the support's normal. The
depth sensor measures the support around the object over many more pixels than the object
itself, so its normal is far better determined than the object's tilt from the object's
own few, noisy edges and depths. The steps:

1. :func:`ring_pixels`: pixels of a ring around the object's rendered silhouette (the
   silhouette dilated by ``inner_px`` is excluded, so neither the object nor its depth
   shadow enters), inside the silhouette's box grown by ``outer_px``.
2. :func:`fit_plane`: RANSAC then least squares over the inliers, robust to other objects
   and holes in the ring.
3. :func:`align_axis`: the minimal rotation (about ``a x n``) turning the object's rest axis
   onto the plane normal (the sign of the normal closest to the axis).
4. :class:`SupportPlaneRefinement`: that rotation about the centroid of the visible surface
   (so the depth placed by the depth refinement is kept), then the edge search with
   rotation only about the normal (the DoF the support leaves) plus the image shift.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional, Tuple

import numpy as np

from .. import _core
from .._util import subsample_evenly
from ..geometry import backproject, rodrigues
from ..io.mesh import Mesh
from .checks import HypothesisChecks
from .edges import EdgeSearch
from .hypothesis import PoseHypothesis
from .refine import DepthRefinement
from .scene import Scene, render_crop

__all__ = ["SupportPlaneRefinement", "align_axis", "fit_plane", "ring_pixels", "scene_points"]

#: Ring pixels used for the plane fit at most, and the fewest a plane must rest on.
MAX_RING_POINTS = 4000
MIN_PLANE_INLIERS = 200


def ring_pixels(mask: np.ndarray, inner_px: int = 8, outer_px: int = 40) -> Tuple[np.ndarray, np.ndarray]:
    """(ys, xs) of the ring around the silhouette ``mask`` (HxW bool) described in the
    module doc. Empty arrays when the mask is empty."""
    mask = np.asarray(mask, bool)
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    H, W = mask.shape
    y0, y1 = max(0, ys.min() - outer_px), min(H, ys.max() + outer_px + 1)
    x0, x1 = max(0, xs.min() - outer_px), min(W, xs.max() + outer_px + 1)
    crop = _core.dilate_mask(np.ascontiguousarray(mask[y0:y1, x0:x1]), int(inner_px))
    ry, rx = np.nonzero(~crop)
    return ry + y0, rx + x0


def scene_points(depth_mm: np.ndarray, K: np.ndarray, ys: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """Camera-frame points (metres) of the pixels (ys, xs) that have a depth."""
    z = depth_mm[ys, xs].astype(np.float64) * 1e-3
    ok = z > 0
    return backproject(np.stack([xs[ok], ys[ok]], 1).astype(np.float64), z[ok], K)


def fit_plane(
    P: np.ndarray, threshold: float = 0.004, iterations: int = 300, seed: int = 0
) -> Optional[Tuple[np.ndarray, float, np.ndarray]]:
    """Robust plane n.x + d = 0 through the points P ((N, 3), metres): RANSAC (``iterations``
    samples of 3 points, seeded) with inlier distance ``threshold`` (metres), then least
    squares (smallest singular vector) over the inliers, twice. Returns (unit normal
    pointing towards the camera (n_z < 0), d, inlier mask), or None with fewer than 3 points
    or no plane found.

    Written here rather than taken from PCL's ``SampleConsensusModelPlane``: the consensus
    of a noisy depth ring is not unique, so another sampler settles on another of the
    equally supported planes and moves the bundled demo's pose."""
    P = np.asarray(P, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) < 3:
        return None
    if not np.all(np.isfinite(P)):
        raise ValueError("P: points contain NaN or infinity")
    rng = np.random.default_rng(seed)
    best, best_count = None, 0
    for _ in range(iterations):
        a, b, c = P[rng.choice(len(P), 3, replace=False)]
        n = np.cross(b - a, c - a)
        nn = np.linalg.norm(n)
        if nn < 1e-12:
            continue
        n /= nn
        count = int(np.count_nonzero(np.abs((P - a) @ n) <= threshold))
        if count > best_count:
            best, best_count = (n, -float(n @ a)), count
    if best is None:
        return None
    n, d = best
    for _ in range(2):
        inl = np.abs(P @ n + d) <= threshold
        if inl.sum() < 3:
            return None
        c = P[inl].mean(0)
        n = np.linalg.svd(P[inl] - c, full_matrices=False)[2][-1]
        d = -float(n @ c)
    if n[2] > 0:
        n, d = -n, -d
    return n, d, np.abs(P @ n + d) <= threshold


def align_axis(R: np.ndarray, axis_obj: np.ndarray, normal: np.ndarray) -> Tuple[np.ndarray, float]:
    """(R', tilt in degrees): R' = Q R with Q the minimal rotation turning R axis_obj onto
    whichever of +-normal is closer; tilt = the angle Q turns."""
    a = R @ (np.asarray(axis_obj, float) / np.linalg.norm(axis_obj))
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    if a @ n < 0:
        n = -n
    k = np.cross(a, n)
    s, c = float(np.linalg.norm(k)), float(np.clip(a @ n, -1.0, 1.0))
    if s < 1e-12:
        return R.copy(), 0.0
    angle = math.atan2(s, c)
    return rodrigues(k / s, angle) @ R, math.degrees(angle)


class SupportPlaneRefinement:
    """The support-plane step (module doc, step 4) for classes with a known rest axis."""

    def __init__(self, meshes: Mapping[str, Mesh], checks: HypothesisChecks, edges: EdgeSearch, depth: DepthRefinement):
        self.meshes = meshes
        self.checks = checks
        self.edges = edges
        self.depth = depth
        self.settings = checks.settings

    def support_normal(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene) -> Optional[np.ndarray]:
        """Normal (camera frame, towards the camera) of the plane fitted to the scene depth in
        a ring around the silhouette at ``T_cam_obj``; None when fewer than 200 ring points,
        or under half of them, lie on one plane."""
        depth = scene.require_depth("support-plane refinement")
        W, H = scene.size
        r = render_crop(self.meshes[class_id], T_cam_obj, scene.K, scene.size)
        ys, xs = np.nonzero(r.mask)
        if len(xs) == 0:
            return None
        mask = np.zeros((H, W), bool)
        x0, y0 = r.offset
        mask[ys + y0, xs + x0] = True
        size = max(ys.max() - ys.min(), xs.max() - xs.min()) + 1
        ry, rx = ring_pixels(mask, inner_px=max(4, size // 8), outer_px=max(20, size // 2))
        P = subsample_evenly(scene_points(depth, scene.K, ry, rx), MAX_RING_POINTS)
        fit = fit_plane(P, threshold=max(0.002, 0.25 * self.checks.tolerance(class_id)))
        if fit is None or fit[2].sum() < max(MIN_PLANE_INLIERS, 0.5 * len(P)):
            return None
        return fit[0]

    def refine(self, h: PoseHypothesis, scene: Scene) -> PoseHypothesis:
        """Turn the class's rest axis onto the support normal and re-run the edge search about
        it; sets ``h.support_tilt_deg`` (NaN when no plane was found or the tilt exceeds
        ``max_support_tilt_deg``) and re-scores ``h``."""
        h.support_tilt_deg = float("nan")
        axis = self.settings.rest_axes.get(h.class_id)
        if axis is None:
            return h
        n = self.support_normal(h.class_id, h.T_cam_obj, scene)
        if n is None:
            return h
        R, tilt = align_axis(h.T_cam_obj[:3, :3], np.asarray(axis, dtype=np.float64), n)
        if tilt > self.settings.max_support_tilt_deg:
            return h
        h.support_tilt_deg = tilt
        # pivot: the centroid of the visible surface, which the depth refinement has placed
        # (turning about the model origin would move the measured surface in depth)
        T = h.T_cam_obj.copy()
        src = self.depth.visible_model_points(h.class_id, T, scene.K, scene.size)
        c = T[:3, :3] @ src.mean(0) + T[:3, 3] if len(src) else T[:3, 3].copy()
        Q = R @ T[:3, :3].T
        T[:3, :3] = R
        T[:3, 3] = c + Q @ (h.T_cam_obj[:3, 3] - c)
        h.T_cam_obj = T
        es = self.edges.refine(h, scene, steps_deg=(2.0, 1.0, 0.5), steps_px=(2.0, 1.0, 0.5), axes=[n])
        if not math.isnan(h.edge_score):
            h.edge_score = es
        depth = scene.require_depth("support-plane refinement")
        frac, _ = self.checks.depth_agreement(h.class_id, h.T_cam_obj, depth, scene.K)
        if not math.isnan(h.depth_fraction):
            h.depth_fraction = frac
        h.score = self.checks.score(h)
        return h
