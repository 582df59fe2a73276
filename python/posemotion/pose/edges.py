"""Dense edge search: a local pose search that maximises the agreement of gradient
orientations between a render of the hypothesis and the scene.

LINEMOD's similarity over ~63 features is flat across neighbouring views, so the matched
template's orientation is a few degrees off. The edge score compares unquantised
orientations (modulo pi, as LINEMOD's eq. 3.1) at *every* edge pixel of the render:
mean |cos(theta_render - theta_scene)|, 0 where the scene has no gradient.

The search is coordinate descent over a small rotation (about chosen axes through the
object origin), an image-plane shift and, optionally, a move along the viewing ray (the
depth of an RGB-only hypothesis: the object's image size changes, its projected origin
does not), with shrinking steps. Each render
gives an *edge model*: its edge pixels lifted into the object frame, each with a point one
pixel along its edge. Projected at a nearby pose, the model predicts where the edge lands
and how it is turned (exact for in-plane motion, first order otherwise), so the candidate
moves are ranked without rendering them; only the best ``tries`` are rendered, and every
accepted score is a real render's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..geometry import backproject, project, rigid_inverse, rodrigues, transform_points
from ..io.mesh import Mesh
from .hypothesis import PoseHypothesis
from .scene import Scene, render_crop

__all__ = ["EdgeModel", "EdgeSearch", "render_edges"]

#: Render gradients weaker than this are no edge (the render is noise-free).
RENDER_EDGE_MAGNITUDE = 30.0
#: Background pixels around the render's crop, so the silhouette's gradients are seen.
CROP_PAD_PX = 3


@dataclass
class EdgeModel:
    """Edge pixels of one render lifted into the object frame (module doc)."""

    points: np.ndarray  # (n, 3) edge points, object frame
    along: np.ndarray  # (n, 3) the points one pixel along each edge
    count: int  # edge pixels of the render (the score's denominator)

    def predicted_score(self, T_cam_obj: np.ndarray, scene: Scene) -> float:
        """The edge score at a nearby pose, predicted without rendering."""
        p = project(self.points, T_cam_obj, scene.K)
        q = project(self.along, T_cam_obj, scene.K)
        t = q - p
        theta = np.arctan2(-t[:, 0], t[:, 1])  # the gradient is normal to the edge's direction
        with np.errstate(invalid="ignore"):
            px = np.rint(p).astype(np.int64)
            c = scene.alignment_at(theta, px)
        return float(np.nansum(c) / self.count)


def _neighbour_max(a: np.ndarray) -> np.ndarray:
    """Per pixel, the maximum over itself and its 4 neighbours (wrapping at the border,
    which the padding keeps empty)."""
    return np.maximum.reduce([a, np.roll(a, 1, 0), np.roll(a, -1, 0), np.roll(a, 1, 1), np.roll(a, -1, 1)])


def render_edges(r) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edge pixels of the crop render ``r``: (image pixels (n, 2) int32, render gradient
    orientations (n,) radians, depth (n,) metres, 0 where none). Edge pixels are the
    silhouette and the ring just outside it (padded by ``CROP_PAD_PX``) with a gradient of
    at least ``RENDER_EDGE_MAGNITUDE``; a ring pixel takes the largest depth among its 4
    neighbours (the object's side of the edge)."""
    x0, y0, w, hh = r.bbox
    if w == 0:
        return np.zeros((0, 2), np.int32), np.zeros(0), np.zeros(0)
    pad = CROP_PAD_PX
    img = np.zeros((hh + 2 * pad, w + 2 * pad, 3), np.uint8)
    img[pad : pad + hh, pad : pad + w] = r.color
    m = np.zeros(img.shape[:2], bool)
    m[pad : pad + hh, pad : pad + w] = r.mask > 0
    ys, xs = np.nonzero(_neighbour_max(m))
    pc = np.stack([xs, ys], 1).astype(np.int32)  # padded-crop coordinates
    theta = _core.gradient_angles_at(img, pc, RENDER_EDGE_MAGNITUDE)
    use = np.isfinite(theta)
    theta, pc = theta[use], pc[use]
    d = np.zeros(img.shape[:2], np.float64)
    d[pad : pad + hh, pad : pad + w] = np.where(r.mask > 0, r.depth, 0.0)
    dn = _neighbour_max(d)
    z = np.where(d[pc[:, 1], pc[:, 0]] > 0, d[pc[:, 1], pc[:, 0]], dn[pc[:, 1], pc[:, 0]])
    return pc + np.array([x0 - pad, y0 - pad], np.int32), theta, z


class EdgeSearch:
    """Edge score and local edge search for a set of meshes (module doc)."""

    def __init__(self, meshes: Mapping[str, Mesh]):
        self.meshes = meshes

    def model(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene) -> Tuple[float, Optional[EdgeModel]]:
        """(edge score at ``T_cam_obj``, edge model) from one render; the model is None when
        the render has fewer than 10 edge pixels."""
        r = render_crop(self.meshes[class_id], T_cam_obj, scene.K, scene.size, color=True)
        px, theta, z = render_edges(r)
        if len(theta) < 10:
            return 0.0, None
        c = scene.alignment_at(theta, px)
        c[~np.isfinite(c)] = 0.0
        ok = z > 0
        u = px[ok].astype(np.float64)
        tangent = np.stack([-np.sin(theta[ok]), np.cos(theta[ok])], 1)
        T_obj_cam = rigid_inverse(T_cam_obj)

        def lift(uv):
            return transform_points(T_obj_cam, backproject(uv, z[ok], scene.K))

        return float(c.mean()), EdgeModel(lift(u), lift(u + tangent), len(theta))

    def score(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene) -> float:
        """Edge score (module doc) of the render at ``T_cam_obj``."""
        return self.model(class_id, T_cam_obj, scene)[0]

    def refine(
        self,
        h: PoseHypothesis,
        scene: Scene,
        steps_deg: Sequence[float] = (4.0, 2.0, 1.0, 0.5),
        steps_px: Sequence[float] = (2.0, 2.0, 1.0, 0.5),
        axes=None,
        tries: int = 4,
        depth: bool = False,
    ) -> float:
        """Local search over a small rotation (about ``axes``, unit vectors in the camera
        frame, default its x, y, z; about the object origin), an image-plane shift and, with
        ``depth``, a move along the viewing ray; updates ``h.T_cam_obj`` and returns the
        final edge score.

        Per step size, the moves (+-step about each axis, +-step px along x and y, the depth
        times 1 +- step px / r with r = f (diameter / 2) / z the object's image radius, so
        its rim moves by about the pixel step) are ranked by the current edge model's
        prediction; the best ``tries`` are rendered in that order and the first that truly
        improves is taken; the step shrinks when none does. The prediction is good for
        shifts, in-plane turns and depth and rough for tilts (the silhouette changes), so
        the first few ranked moves are tried even when none is predicted to gain.
        """
        T = h.T_cam_obj.copy()
        best, model = self.model(h.class_id, T, scene)
        K = scene.K
        f = math.sqrt(K[0, 0] * K[1, 1])
        half_diameter = 0.5 * float(self.meshes[h.class_id].diameter)
        rot_axes = [np.asarray(a, float) / np.linalg.norm(a) for a in (np.eye(3) if axes is None else axes)]
        n_moves = len(rot_axes) + (3 if depth else 2)
        for sd, sp in zip(steps_deg, steps_px):
            while model is not None:
                z = T[2, 3]
                moves: list[tuple[float, int, np.ndarray]] = []
                for k in range(n_moves):
                    for sign in (1.0, -1.0):
                        C = T.copy()
                        if k < len(rot_axes):
                            C[:3, :3] = rodrigues(rot_axes[k], sign * math.radians(sd)) @ T[:3, :3]
                        elif k < len(rot_axes) + 2:
                            C[k - len(rot_axes), 3] += sign * sp * z / f
                        else:
                            C[:3, 3] *= 1.0 + sign * sp * z / (f * half_diameter)
                        moves.append((model.predicted_score(C, scene), len(moves), C))
                moves.sort(key=lambda mv: (-mv[0], mv[1]))
                taken = False
                for _, _, C in moves[:tries]:
                    sc, m = self.model(h.class_id, C, scene)
                    if sc > best + 1e-6:
                        best, T, model, taken = sc, C, m, True
                        break
                if not taken:
                    break
        h.T_cam_obj = T
        return best
