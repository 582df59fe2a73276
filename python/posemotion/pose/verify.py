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

The agreements are computed in C++ (``_core.verify_agreements``): the hypotheses of one
class in one call on every core, one render each.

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
from typing import Dict, List, Sequence

import numpy as np

from .. import _core
from .checks import MIN_VISIBLE_SHARE, HypothesisChecks
from .hypothesis import PoseHypothesis
from .scene import Scene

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

    def agreements(
        self, class_id: str, T_cam_obj: Sequence[np.ndarray], scene: Scene, tolerance_scale: float = 1.0
    ) -> List[Agreement]:
        """The agreements of the renders at the poses ``T_cam_obj`` of ``class_id`` with
        ``scene`` (which needs depth), with the class's depth tolerance times
        ``tolerance_scale`` (module doc); one C++ call on every core."""
        depth = scene.require_depth("verification")
        if not len(T_cam_obj):
            return []
        rows = _core.verify_agreements(
            self.checks.check_meshes[class_id].renderer,
            np.asarray(T_cam_obj, dtype=np.float64).reshape(-1, 4, 4),
            scene.K,
            scene.color,
            depth,
            scene.doubled,
            self.checks.tolerance(class_id) * float(tolerance_scale),
            colored=self.checks.colored[class_id],
            min_visible_share=MIN_VISIBLE_SHARE,
            ring_inner=SILHOUETTE_RING_PX[0],
            ring_outer=SILHOUETTE_RING_PX[1],
        )
        return [Agreement(*(float(v) for v in row)) for row in rows]

    def agreement(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene, tolerance_scale: float = 1.0) -> Agreement:
        """The agreements of the render at ``T_cam_obj`` with ``scene`` (which needs depth),
        with the class's depth tolerance times ``tolerance_scale`` (module doc)."""
        return self.agreements(class_id, [T_cam_obj], scene, tolerance_scale)[0]

    @staticmethod
    def _apply(h: PoseHypothesis, a: Agreement) -> PoseHypothesis:
        h.depth_fraction, h.edge_score = a.depth, a.edges
        if not math.isnan(a.color):
            h.color_fraction = a.color
        h.score = float(h.similarity / 100.0 * a.depth * a.edges * a.silhouette)
        return h

    def rescore(self, h: PoseHypothesis, scene: Scene, tolerance_scale: float = 1.0) -> PoseHypothesis:
        """Set ``h``'s agreements and its verification score (module doc), in place."""
        return self._apply(h, self.agreement(h.class_id, h.T_cam_obj, scene, tolerance_scale))

    def rescore_all(
        self, hyps: Sequence[PoseHypothesis], scene: Scene, tolerance_scale: float = 1.0
    ) -> List[PoseHypothesis]:
        """:meth:`rescore` of every hypothesis, each class's in one call; order kept."""
        by_class: Dict[str, List[PoseHypothesis]] = {}
        for h in hyps:
            by_class.setdefault(h.class_id, []).append(h)
        for cid, group in by_class.items():
            for h, a in zip(group, self.agreements(cid, [h.T_cam_obj for h in group], scene, tolerance_scale)):
                self._apply(h, a)
        return list(hyps)
