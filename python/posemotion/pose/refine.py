"""Refinement of hypotheses against the scene depth.

1. Shift along the viewing ray so that the median depth residual of the visible surface is
   zero (eq. 3.26 over the whole visible surface; the image position is kept).
2. Projective point-to-plane ICP (``icp_projective`` with ``passes``) of the visible model
   points the scene does not occlude, with a shrinking correspondence gate (coarse capture,
   then precision). It is kept only when it does not lower the (occlusion-aware) dense depth
   agreement and turns the object by at most ``max_icp_rotation_deg``: on a smooth or noisy
   depth map, or a small object on a large plane, ICP slides, and the template's orientation
   is then the better one.

Both steps run in C++ (``_core.refine_depth``): the hypotheses of one class in one call on
the detector's threads with the GIL released.
"""

from __future__ import annotations

import math
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

from .. import _core
from ..io.mesh import Mesh
from .checks import MIN_VISIBLE_SHARE, HypothesisChecks
from .hypothesis import PoseHypothesis
from .scene import Scene

__all__ = ["DepthRefinement", "ICP_GATE_SCHEDULE"]

#: Correspondence gates of the ICP passes, as fractions of the class's gate (the passes
#: share the depth region and its normals).
ICP_GATE_SCHEDULE = (1.0, 0.5, 0.25)
#: ICP: association window (pixels) and iterations per pass; ray-shift iterations.
ICP_WINDOW_PX = 2
ICP_ITERATIONS = 15
RAY_SHIFT_ITERATIONS = 2
#: The largest ray shift made, as a fraction of the object's diameter: beyond it the median
#: residual lies on something else (an occluder hiding most of the object).
MAX_RAY_SHIFT_DIAMETERS = 0.5
#: The coarse refinement (``refine_all(coarse=True)``): one pass at the full gate, of at
#: most this many iterations, on at most this many model points.
COARSE_GATE_SCHEDULE = (1.0,)
COARSE_ITERATIONS = 6
COARSE_POINTS = 300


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
        rendered depth back-projected and moved into the object frame, spread evenly down to
        ``refine_points``. With the scene ``depth`` (HxW uint16 mm), pixels where the scene
        lies more than the check tolerance in front of the model are occluded and left out."""
        return _core.visible_model_points(
            self.meshes[class_id].renderer,
            np.asarray(T_cam_obj, dtype=np.float64),
            K,
            (int(size[0]), int(size[1])),
            depth,
            self.checks.tolerance(class_id),
            self.settings.refine_points,
        )

    def refine(self, h: PoseHypothesis, scene: Scene, max_turn_deg: Optional[float] = None) -> PoseHypothesis:
        """Refine ``h`` in place against ``scene.depth`` (module doc) and re-score it.
        ``max_turn_deg``: the largest ICP turn kept (default ``max_icp_rotation_deg``)."""
        return self.refine_all([h], scene, max_turn_deg)[0]

    def refine_all(
        self,
        hyps: Sequence[PoseHypothesis],
        scene: Scene,
        max_turn_deg: Optional[float] = None,
        threads: int = 0,
        coarse: bool = False,
    ) -> List[PoseHypothesis]:
        """:meth:`refine` of each of ``hyps`` in place, each class's in one C++ call on
        ``threads`` threads (0: all cores; the results do not depend on it); order kept.
        ``coarse``: a cheaper ICP (``COARSE_*``: one pass, fewer iterations and points),
        good enough to rank hypotheses before the full refinement of the best."""
        max_turn = self.settings.max_icp_rotation_deg if max_turn_deg is None else float(max_turn_deg)
        depth = scene.require_depth("depth refinement")
        by_class: Dict[str, List[PoseHypothesis]] = {}
        for h in hyps:
            by_class.setdefault(h.class_id, []).append(h)
        for cid, group in by_class.items():
            r = _core.refine_depth(
                self.checks.check_meshes[cid].renderer,
                self.meshes[cid].renderer,
                np.array([h.T_cam_obj for h in group], dtype=np.float64).reshape(-1, 4, 4),
                scene.K,
                depth,
                self.checks.tolerance(cid),
                self.settings.icp_distance_for(self.checks.diameter[cid]),
                list(COARSE_GATE_SCHEDULE if coarse else ICP_GATE_SCHEDULE),
                min(COARSE_POINTS, self.settings.refine_points) if coarse else self.settings.refine_points,
                ICP_WINDOW_PX,
                COARSE_ITERATIONS if coarse else ICP_ITERATIONS,
                max_turn,
                RAY_SHIFT_ITERATIONS,
                MIN_VISIBLE_SHARE,
                not coarse,  # a coarse result is verified anyway: no agreement renders
                MAX_RAY_SHIFT_DIAMETERS * self.checks.diameter[cid],
                threads,
            )
            for i, h in enumerate(group):
                h.T_cam_obj, h.refined = r["T_cam_obj"][i].copy(), True
                if not math.isnan(r["icp_rmse"][i]):
                    h.icp_rmse, h.icp_fitness = float(r["icp_rmse"][i]), float(r["icp_fitness"][i])
                if r["icp_accepted"][i]:
                    h.icp_accepted = True
                if not math.isnan(h.depth_fraction) and not math.isnan(r["depth_fraction"][i]):
                    h.depth_fraction = float(r["depth_fraction"][i])
                h.score = self.checks.score(h)
        return list(hyps)
