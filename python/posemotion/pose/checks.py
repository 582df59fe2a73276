"""Geometric and photometric checks of a pose hypothesis, and its score.

* **Feature depth** (depth given; Hinterstoisser et al., ACCV 2012): the origin depth from
  the template's features by eq. 3.26 (``_core.feature_depth_check``: median of the
  per-feature offsets, mean of the inliers), then the fraction of the template's features
  whose expected depth (training depth shifted to the found origin depth) is met by the
  scene within the tolerance somewhere in a 5x5 window (silhouette features sit on depth
  edges, where one pixel of misplacement reads the background).
* **Colour** (meshes with vertex colours): at up to 200 points of the seen surface the
  scene's hue is compared with the model's. The points are taken once per template set from
  its training render of a mesh clustered at ``COLOR_CELL_FRACTION`` of the diameter
  (evenly spread silhouette pixels lifted to the object frame, with their hue and
  saturation; ``_core.ColorSampleBank``), and each hypothesis projects its set's points: a
  hypothesis differs from its set's training pose by a roll about the viewing ray, a shift
  and a distance, which keep the seen surface and its hue, and a render per hypothesis
  would cost several times more, most of the work after the match on RGB-only frames. The
  sampled agreement is as close to a full-resolution render of the full mesh as a render of
  the clustered mesh at a quarter resolution (``tests/benchmarks/bench_color_check.py``). A
  pixel agrees when both are unsaturated (saturation < 0.25: grey, white or black) or both
  are saturated with hues within 30 degrees.
* **Dense depth agreement** (after refinement), occlusion-aware: a rendered model pixel whose
  measured depth lies more than the tolerance in front of the model is occluded, not a
  contradiction, and is left out. The agreement is the share of the other model pixels
  whose scene depth is within half the tolerance, over at least ``MIN_VISIBLE_SHARE`` of the
  silhouette (a hypothesis hidden almost entirely behind a surface has little support, not
  full agreement).
* **Renders**: every check renders the class's *check mesh*, the model simplified by vertex
  clustering in cubes of ``CHECK_CELL_FRACTION`` x its diameter (``Mesh.simplified``), when
  that removes at least a third of the faces. Scanned models carry far more faces than a
  check resolves, and a render costs about 50 ns per face; on the LM-O models the clustered
  render's silhouette overlaps the full one by IoU 0.98-0.99 with a 90th-percentile depth
  difference of 0.3-0.7 mm, well inside the depth tolerance.
* **Score** = similarity / 100 x depth fraction x colour fraction (a factor is 1 when its
  check does not apply), so a geometrically inconsistent strong match ranks below a weaker
  consistent one; with ``score_checks=False`` the checks only gate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Mapping, Sequence, Tuple

import numpy as np

from .. import _core
from ..io.mesh import Mesh
from .hypothesis import PoseHypothesis
from .scene import Scene, render_crop
from .settings import EstimatorSettings
from .templates import TemplateGeometry, rotate_about

__all__ = ["HypothesisChecks", "color_agreement", "HUE_TOLERANCE_DEG", "SATURATION_GREY"]

DEPTH_WINDOW_PX = 2
#: The dense depth agreement counts at least this share of the silhouette as visible.
MIN_VISIBLE_SHARE = 0.25
COLOR_SAMPLES = 200
#: The check meshes' clustering cube, as a fraction of the object's diameter.
CHECK_CELL_FRACTION = 1.0 / 40.0
#: The colour samples' clustering cube (fraction of the diameter) and training-render scale:
#: at half resolution the samples agree with a full render of the full mesh as closely as at
#: full resolution and cost half as much to take (``tests/benchmarks/bench_color_check.py``).
COLOR_CELL_FRACTION = 1.0 / 20.0
COLOR_SAMPLE_RESOLUTION = 0.5
SATURATION_GREY = 0.25
HUE_TOLERANCE_DEG = 30.0


def color_agreement(scene_rgb: np.ndarray, model_rgb: np.ndarray) -> float:
    """Fraction of (N, 3) uint8 RGB pixel pairs whose colours agree (module doc)."""
    return float(
        _core.color_agreement(
            np.ascontiguousarray(scene_rgb, dtype=np.uint8),
            np.ascontiguousarray(model_rgb, dtype=np.uint8),
            SATURATION_GREY,
            HUE_TOLERANCE_DEG,
        )
    )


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


def _check_mesh(mesh: Mesh, cell_fraction: float) -> Mesh:
    """``mesh`` clustered in cubes of ``cell_fraction`` x its diameter for the checks' renders,
    or ``mesh`` itself when clustering keeps more than two thirds of its faces (module doc)."""
    if len(mesh.faces) == 0 or not mesh.diameter > 0:
        return mesh
    coarse = mesh.simplified(cell_fraction * float(mesh.diameter))
    return coarse if 0 < len(coarse.faces) <= 2 * len(mesh.faces) // 3 else mesh


class HypothesisChecks:
    """The checks and the score of a hypothesis (module doc) for a set of meshes."""

    def __init__(self, meshes: Mapping[str, Mesh], settings: EstimatorSettings):
        self.meshes = meshes
        self.settings = settings
        self.diameter = {c: float(m.diameter) for c, m in meshes.items()}
        self.colored = {c: m.colors is not None for c, m in meshes.items()}
        self.check_meshes = {c: _check_mesh(m, CHECK_CELL_FRACTION) for c, m in meshes.items()}
        self.color_meshes = {c: _check_mesh(m, COLOR_CELL_FRACTION) for c, m in meshes.items()}
        self._color_banks: Dict[str, "_core.ColorSampleBank"] = {}

    def render(self, class_id: str, T_cam_obj: np.ndarray, K: np.ndarray, size, color: bool = False):
        """The cropped render of ``class_id``'s check mesh at ``T_cam_obj`` (module doc)."""
        return render_crop(self.check_meshes[class_id], T_cam_obj, K, size, color=color)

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
        xy = rotate_about(g.depth_xy, g.pivot, roll) + corner
        z, fraction = _core.feature_depth_check(
            scene.depth, xy, g.depth_mm, 1000.0 * g.T_cam_obj[2, 3], 1000.0 * self.tolerance(class_id), DEPTH_WINDOW_PX
        )
        return float(z), float(fraction)

    def color_fractions(
        self,
        class_id: str,
        templates: Sequence[Tuple[int, TemplateGeometry]],
        T_cam_obj: Sequence[np.ndarray],
        scene: Scene,
    ) -> np.ndarray:
        """Colour agreement at each pose with the scene (module doc): hypothesis k is judged by
        the colour samples of its template set ``templates[k]`` ((template id, geometry)),
        taken once from the set's training render and kept (``_core.ColorSampleBank``); all
        in one C++ call on every core. NaN for a mesh without colours."""
        if not self.colored[class_id]:
            return np.full(len(T_cam_obj), np.nan)
        if not len(T_cam_obj):
            return np.zeros(0)
        bank = self._color_banks.get(class_id)
        if bank is None:
            renderer = self.color_meshes[class_id].renderer
            bank = self._color_banks[class_id] = _core.ColorSampleBank(
                renderer, COLOR_SAMPLES, SATURATION_GREY, HUE_TOLERANCE_DEG, COLOR_SAMPLE_RESOLUTION
            )
        return bank.agreements(
            np.array([tid for tid, _ in templates], dtype=np.int64),
            np.array([g.T_cam_obj for _, g in templates], dtype=np.float64).reshape(-1, 4, 4),
            np.array([g.view.K for _, g in templates], dtype=np.float64).reshape(-1, 3, 3),
            np.asarray(T_cam_obj, dtype=np.float64).reshape(-1, 4, 4),
            scene.K,
            scene.color,
        )

    def depth_agreement(
        self, class_id: str, T_cam_obj: np.ndarray, depth: np.ndarray, K: np.ndarray
    ) -> Tuple[float, float]:
        """(occlusion-aware agreement of the module doc, median |residual| in metres over the
        agreeing pixels) of the render at ``T_cam_obj`` with ``depth`` (HxW uint16 mm)."""
        r = self.render(class_id, T_cam_obj, K, (depth.shape[1], depth.shape[0]))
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
