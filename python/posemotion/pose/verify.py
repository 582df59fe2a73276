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

Each is taken over at least ``MIN_VISIBLE_SHARE`` of its pixels, so a hypothesis hidden
almost entirely behind a surface has little support rather than full agreement. The
verification score is LINEMOD's similarity / 100 x depth x edges: with depth, a wrong view
at the right place contradicts the measured surface along its silhouette and misses the
scene's edges, while the similarity alone is flat across neighbouring views.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import MIN_VISIBLE_SHARE, HypothesisChecks, color_agreement, visible_depth
from .edges import render_edges
from .hypothesis import PoseHypothesis
from .scene import Scene, sample_image

__all__ = ["Agreement", "Verification"]


@dataclass(frozen=True)
class Agreement:
    """The three agreements of the module doc and the unoccluded share of the silhouette."""

    depth: float
    edges: float
    color: float
    visible: float


class Verification:
    """The module doc's verification for the meshes of ``checks``."""

    def __init__(self, checks: HypothesisChecks):
        self.checks = checks

    def agreement(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene) -> Agreement:
        """The agreements of the render at ``T_cam_obj`` with ``scene`` (which needs depth)."""
        depth = scene.require_depth("verification")
        r = self.checks.render(class_id, T_cam_obj, scene.K, scene.size, color=True)
        if r.bbox[2] == 0:
            return Agreement(0.0, 0.0, 0.0, 0.0)
        tol = self.checks.tolerance(class_id)
        d = visible_depth(r, depth, tol)
        color = math.nan
        if self.checks.colored[class_id]:
            x0, y0 = r.offset
            ys, xs = d.ys[d.seen], d.xs[d.seen]
            color = color_agreement(scene.color[ys + y0, xs + x0], r.color[ys, xs])
        return Agreement(d.share, self._edges(r, depth, scene, tol), color, float(d.seen.mean()))

    @staticmethod
    def _edges(r, depth: np.ndarray, scene: Scene, tol: float) -> float:
        """Edge agreement over the unoccluded edge pixels of the render ``r``."""
        px, theta, z_edge = render_edges(r)
        if not len(theta):
            return 0.0
        zs = sample_image(depth, px)[0] * 1e-3  # 0 outside the image
        seen = ~((zs > 0) & (zs < z_edge - tol))
        c = np.abs(np.cos(theta[seen] - scene.angles_at(px[seen])))
        c[~np.isfinite(c)] = 0.0
        return float(c.sum()) / max(float(seen.sum()), MIN_VISIBLE_SHARE * len(theta))

    def rescore(self, h: PoseHypothesis, scene: Scene) -> PoseHypothesis:
        """Set ``h``'s agreements and its verification score (module doc), in place."""
        a = self.agreement(h.class_id, h.T_cam_obj, scene)
        h.depth_fraction, h.edge_score = a.depth, a.edges
        if not math.isnan(a.color):
            h.color_fraction = a.color
        h.score = float(h.similarity / 100.0 * a.depth * a.edges)
        return h
