"""Occlusion-aware verification of a refined hypothesis against an RGB-D frame.

One colour render of the hypothesis is compared with the scene over the part of the object
the scene does not hide. A model pixel (or edge pixel) whose measured depth lies more than
the check tolerance in front of the model is occluded by something else: it is neither
support nor contradiction, and is left out (the visibility test of BOP's VSD, Hodan et
al. 2018, with the tolerance of the depth check). Three agreements in [0, 1]:

* **depth**: the share of the unoccluded model pixels whose depth agrees within half the
  tolerance (:meth:`~posemotion.pose.checks.HypothesisChecks.depth_agreement`);
* **edges**: mean |cos| of the unquantised gradient orientation of the render against the
  scene's at the unoccluded edge pixels of the render (as the dense edge search scores,
  :mod:`.edges`);
* **colour**: the hue agreement of :func:`~posemotion.pose.checks.color_agreement` over
  the unoccluded silhouette (NaN for a mesh without colours).

A fourth, **silhouette**, looks just outside the render: an object stands out from what
is behind it, so at the ring of pixels ``SILHOUETTE_RING_PX`` outside its silhouette the
measured depth lies beyond the model's (the largest model depth within the ring's outer
radius) by more than the tolerance. A ring pixel whose depth is within the tolerance
continues the model's surface and contradicts the pose; one in front by more than the
tolerance is an occluder and one without depth is unknown, both are left out. A pose that
lies inside a surface, such as a false match on the floor or a thin object that ICP has
turned flat into the table, has almost no support there, although its depth and edges
agree.

Each is taken over at least ``MIN_VISIBLE_SHARE`` of its pixels, so a hypothesis hidden
almost entirely behind a surface has little support rather than full agreement. The
verification score is LINEMOD's similarity / 100 x depth x edges x silhouette: with depth, a
wrong view at the right place contradicts the measured surface along its silhouette and
misses the scene's edges, while the similarity alone is flat across neighbouring views.

Seeds are screened before ICP with the tolerance widened ``tolerance_scale`` times
(``EstimatorSettings.verify_screen_tolerance``): an unrefined seed is off by up to half
the template views' spacing and the residual roll, which on a thin object (a glue bottle
seen edge-on) throws most of its pixels out of the final tolerance although ICP would
bring it home; the screening asks whether a seed is within ICP's reach, the final
verification whether it is right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _core
from .checks import MIN_VISIBLE_SHARE, HypothesisChecks, color_agreement, visible_depth
from .edges import render_edges
from .hypothesis import PoseHypothesis
from .scene import Scene, sample_image

__all__ = ["Agreement", "Verification", "SILHOUETTE_RING_PX"]

#: The silhouette ring: pixels more than the first and at most the second distance (pixels,
#: chessboard) outside the render's silhouette.
SILHOUETTE_RING_PX = (2, 5)


@dataclass(frozen=True)
class Agreement:
    """The agreements of the module doc and the unoccluded share of the silhouette."""

    depth: float
    edges: float
    color: float
    visible: float
    silhouette: float


class Verification:
    """The module doc's verification for the meshes of ``checks``."""

    def __init__(self, checks: HypothesisChecks):
        self.checks = checks

    def agreement(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene, tolerance_scale: float = 1.0) -> Agreement:
        """The agreements of the render at ``T_cam_obj`` with ``scene`` (which needs depth),
        with the class's depth tolerance times ``tolerance_scale`` (module doc)."""
        depth = scene.require_depth("verification")
        r = self.checks.render(class_id, T_cam_obj, scene.K, scene.size, color=True)
        if r.bbox[2] == 0:
            return Agreement(0.0, 0.0, 0.0, 0.0, 0.0)
        tol = self.checks.tolerance(class_id) * float(tolerance_scale)
        d = visible_depth(r, depth, tol)
        color = math.nan
        if self.checks.colored[class_id]:
            x0, y0 = r.offset
            ys, xs = d.ys[d.seen], d.xs[d.seen]
            color = color_agreement(scene.color[ys + y0, xs + x0], r.color[ys, xs])
        edges = self._edges(r, depth, scene, tol)
        return Agreement(d.share, edges, color, float(d.seen.mean()), self._silhouette(r, depth, tol))

    @staticmethod
    def _silhouette(r, depth: np.ndarray, tol: float) -> float:
        """Silhouette agreement (module doc) of the crop render ``r`` with ``depth``."""
        inner, outer = SILHOUETTE_RING_PX
        p = outer + 1
        hh, w = r.mask.shape
        mask = np.zeros((hh + 2 * p, w + 2 * p), bool)
        mask[p : p + hh, p : p + w] = r.mask > 0
        z_model = np.zeros(mask.shape)
        z_model[p : p + hh, p : p + w] = np.where(r.mask > 0, r.depth, 0.0)
        ring = _core.dilate_mask(mask, outer) & ~_core.dilate_mask(mask, inner)
        ys, xs = np.nonzero(ring)
        x0, y0 = r.offset
        px = np.stack([xs - p + x0, ys - p + y0], 1)
        zs = sample_image(depth, px)[0] * 1e-3  # 0 outside the image
        zm = _core.max_filter(z_model, outer)[ys, xs]
        known = zs > 0
        support = known & (zs > zm + tol)
        contradiction = known & (np.abs(zs - zm) <= tol)
        n_support = float(support.sum())
        return n_support / max(n_support + float(contradiction.sum()), MIN_VISIBLE_SHARE * len(xs), 1.0)

    @staticmethod
    def _edges(r, depth: np.ndarray, scene: Scene, tol: float) -> float:
        """Edge agreement over the unoccluded edge pixels of the render ``r``."""
        px, theta, z_edge = render_edges(r)
        if not len(theta):
            return 0.0
        zs = sample_image(depth, px)[0] * 1e-3  # 0 outside the image
        seen = ~((zs > 0) & (zs < z_edge - tol))
        c = scene.alignment_at(theta[seen], px[seen])
        c[~np.isfinite(c)] = 0.0
        return float(c.sum()) / max(float(seen.sum()), MIN_VISIBLE_SHARE * len(theta))

    def rescore(self, h: PoseHypothesis, scene: Scene, tolerance_scale: float = 1.0) -> PoseHypothesis:
        """Set ``h``'s agreements and its verification score (module doc), in place."""
        a = self.agreement(h.class_id, h.T_cam_obj, scene, tolerance_scale)
        h.depth_fraction, h.edge_score = a.depth, a.edges
        if not math.isnan(a.color):
            h.color_fraction = a.color
        h.score = float(h.similarity / 100.0 * a.depth * a.edges * a.silhouette)
        return h
