"""Geometric and photometric checks of a pose hypothesis, and its score.

* **Feature depth** (depth given; Hinterstoisser et al., ACCV 2012): the origin depth from
  the template's features by eq. 3.26 (``_core.depth_from_features``: median of the
  per-feature offsets, mean of the inliers), then the fraction of the template's features
  whose expected depth (training depth shifted to the found origin depth) is met by the
  scene within the tolerance somewhere in a 5x5 window (silhouette features sit on depth
  edges, where one pixel of misplacement reads the background).
* **Colour** (meshes with vertex colours): at up to 200 pixels of the rendered silhouette
  the scene's hue is compared with the render's. A pixel agrees when both are unsaturated
  (saturation < 0.25: grey, white or black) or both are saturated with hues within 30
  degrees.
* **Dense depth agreement** (after refinement), occlusion-aware: a rendered model pixel whose
  measured depth lies more than the tolerance in front of the model is occluded, not a
  contradiction, and is left out. The agreement is the share of the other model pixels
  whose scene depth is within half the tolerance, over at least ``MIN_VISIBLE_SHARE`` of the
  silhouette (a hypothesis hidden almost entirely behind a surface has little support, not
  full agreement).
* **Score** = similarity / 100 x depth fraction x colour fraction (a factor is 1 when its
  check does not apply), so a geometrically inconsistent strong match ranks below a weaker
  consistent one; with ``score_checks=False`` the checks only gate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Tuple

import numpy as np

from .. import _core
from ..io.mesh import Mesh
from .hypothesis import PoseHypothesis
from .scene import Scene, render_crop, sample_image
from .settings import EstimatorSettings
from .templates import TemplateGeometry, rotate_about

__all__ = ["HypothesisChecks", "color_agreement", "HUE_TOLERANCE_DEG", "SATURATION_GREY"]

DEPTH_WINDOW_PX = 2
#: The dense depth agreement counts at least this share of the silhouette as visible.
MIN_VISIBLE_SHARE = 0.25
COLOR_SAMPLES = 200
SATURATION_GREY = 0.25
HUE_TOLERANCE_DEG = 30.0


def color_agreement(scene_rgb: np.ndarray, model_rgb: np.ndarray) -> float:
    """Fraction of (N, 3) uint8 RGB pixel pairs whose colours agree (module doc)."""
    if len(scene_rgb) == 0:
        return 0.0
    hs, ss = _core.rgb_to_hue_saturation(np.ascontiguousarray(scene_rgb, dtype=np.uint8))
    hm, sm = _core.rgb_to_hue_saturation(np.ascontiguousarray(model_rgb, dtype=np.uint8))
    grey_s, grey_m = ss < SATURATION_GREY, sm < SATURATION_GREY
    dh = np.abs((hs - hm + 180.0) % 360.0 - 180.0)
    agree = (grey_s & grey_m) | (~grey_s & ~grey_m & (dh < HUE_TOLERANCE_DEG))
    return float(agree.mean())


def _window_depth_fraction(depth: np.ndarray, xy: np.ndarray, expected_mm: np.ndarray, tol_mm: float) -> float:
    """Fraction of features whose expected depth is met within ``tol_mm`` somewhere in a
    (2 DEPTH_WINDOW_PX + 1)^2 window around them."""
    r = DEPTH_WINDOW_PX
    ok = np.zeros(len(xy), bool)
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            zs, inside = sample_image(depth, xy + np.array([dx, dy]))
            zs = zs.astype(np.float64)
            ok |= inside & (zs > 0) & (np.abs(zs - expected_mm) <= tol_mm)
    return float(ok.mean()) if len(ok) else 0.0


@dataclass(frozen=True)
class VisibleDepth:
    """Per silhouette pixel (``ys``, ``xs`` of the crop) of a render against the scene depth:
    ``residual`` (scene - model, metres), ``seen`` (not occluded), ``agree`` (within half the
    tolerance); ``share``: the occlusion-aware agreement of the module doc."""

    ys: np.ndarray
    xs: np.ndarray
    residual: np.ndarray
    seen: np.ndarray
    agree: np.ndarray
    share: float


def visible_depth(r, depth: np.ndarray, tol: float) -> VisibleDepth:
    """The crop render ``r`` against ``depth`` (HxW uint16 mm) with tolerance ``tol`` (metres)."""
    ys, xs = np.nonzero(r.mask)
    x0, y0 = r.offset
    zs = depth[ys + y0, xs + x0].astype(np.float64) * 1e-3
    res = zs - r.depth[ys, xs].astype(np.float64)
    seen = ~((zs > 0) & (res < -tol))
    agree = (zs > 0) & (np.abs(res) <= 0.5 * tol)
    share = float(agree.sum()) / max(float(seen.sum()), MIN_VISIBLE_SHARE * len(xs)) if len(xs) else 0.0
    return VisibleDepth(ys, xs, res, seen, agree, share)


class HypothesisChecks:
    """The checks and the score of a hypothesis (module doc) for a set of meshes."""

    def __init__(self, meshes: Mapping[str, Mesh], settings: EstimatorSettings):
        self.meshes = meshes
        self.settings = settings
        self.diameter = {c: float(m.diameter) for c, m in meshes.items()}
        self.colored = {c: m.colors is not None for c, m in meshes.items()}

    def tolerance(self, class_id: str) -> float:
        """Depth-check tolerance in metres for a class."""
        return self.settings.depth_tolerance_for(self.diameter[class_id])

    def feature_depth(
        self, class_id: str, g: TemplateGeometry, scene: Scene, corner: np.ndarray, roll: float
    ) -> Tuple[float, float]:
        """(origin depth z in metres or NaN, fraction of features whose depth agrees) of the
        template placed at ``corner`` with ``roll`` (eq. 3.26)."""
        if scene.depth is None or not len(g.depth_xy):
            return float("nan"), float("nan")
        tol_mm = 1000.0 * self.tolerance(class_id)
        xy = rotate_about(g.depth_xy, g.pivot, roll) + corner
        zs, inside = sample_image(scene.depth, xy)
        zs = zs.astype(np.float64)
        zs[~inside] = 0
        if not np.any(zs > 0):
            return float("nan"), 0.0
        z_train_mm = 1000.0 * g.T_cam_obj[2, 3]
        od = _core.depth_from_features(zs, g.depth_mm, z_train_mm, tol_mm)
        expected = g.depth_mm + (1000.0 * od.z - z_train_mm)
        return od.z, _window_depth_fraction(scene.depth, xy, expected, tol_mm)

    def color_fraction(self, class_id: str, T_cam_obj: np.ndarray, scene: Scene) -> float:
        """Colour agreement of the render at ``T_cam_obj`` with the scene (NaN without colours)."""
        if not self.colored[class_id]:
            return float("nan")
        r = render_crop(self.meshes[class_id], T_cam_obj, scene.K, scene.size, color=True)
        ys, xs = np.nonzero(r.mask)
        if len(xs) == 0:
            return 0.0
        pick = np.linspace(0, len(xs) - 1, min(COLOR_SAMPLES, len(xs))).astype(int)
        ys, xs = ys[pick], xs[pick]
        x0, y0 = r.offset
        return color_agreement(scene.color[ys + y0, xs + x0], r.color[ys, xs])

    def depth_agreement(
        self, class_id: str, T_cam_obj: np.ndarray, depth: np.ndarray, K: np.ndarray
    ) -> Tuple[float, float]:
        """(occlusion-aware agreement of the module doc, median |residual| in metres over the
        agreeing pixels) of the render at ``T_cam_obj`` with ``depth`` (HxW uint16 mm)."""
        r = render_crop(self.meshes[class_id], T_cam_obj, K, (depth.shape[1], depth.shape[0]))
        d = visible_depth(r, depth, self.tolerance(class_id))
        if not len(d.seen):
            return 0.0, float("nan")
        return d.share, (float(np.median(np.abs(d.residual[d.agree]))) if d.agree.any() else float("nan"))

    def score(self, h: PoseHypothesis) -> float:
        """The hypothesis's score (module doc)."""
        s = h.similarity / 100.0
        if self.settings.score_checks:
            for f in (h.depth_fraction, h.color_fraction):
                if not math.isnan(f):
                    s *= f
        return float(s)
