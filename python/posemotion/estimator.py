"""Pose estimation from LINEMOD matches (report section 3.4; Hinterstoisser et al., ACCV 2012).

``PoseEstimator(detector, meshes).estimate(color, depth=None, K=K)`` returns
:class:`PoseHypothesis` objects, best first. Per LINEMOD match:

1. **Orientation** (eq. 3.6-3.9): the matched template set's training pose composed with
   the residual in-plane roll theta_p, estimated from the template's *unquantised* feature
   orientations against the scene's at the matched positions (section 3.4.3), which beats
   the 22.5-degree bins (``_core.estimate_inplane_roll``; pivot = the features' centroid).
2. **Translation**: with depth, eq. 3.26 (robust: median of per-feature offsets, mean of
   the inliers, ``_core.depth_from_features``); without, the template's distance (LINEMOD
   matches at a single scale, so the object is as far away as when it was learnt, scaled by
   the focal-length ratio).
3. **Depth check** (depth given; Hinterstoisser et al., ACCV 2012): the fraction of the
   template's features with a training depth whose expected depth (training depth shifted
   to the found origin depth, eq. 3.26) is met by the scene depth within
   ``depth_tolerance`` (default 10 % of the object diameter, at least 8 mm: the nearest
   template's orientation is a few degrees off, which shifts the relief's depths) somewhere in a
   5x5 window around the feature (silhouette features sit on depth edges). Hypotheses
   below ``min_depth_fraction`` (default 0.5) are rejected. After ICP the check is
   recomputed over all visible model pixels of the refined pose, with half the tolerance.
4. **Colour check** (meshes with vertex colours): the mesh is rendered at the hypothesis;
   at up to 200 pixels of its silhouette the hue of the scene is compared with the hue of
   the render. A pixel agrees when both are unsaturated (HSV saturation < 0.25, grey,
   white or black) or both are saturated and their hues differ by less than 30 degrees.
   Hypotheses below ``min_color_fraction`` (default 0.4) are rejected; meshes without
   vertex colours skip the check (fraction 1).
5. **Score** = similarity / 100 x depth fraction x colour fraction (each factor 1 when its
   check does not apply), so a geometrically inconsistent strong match ranks below a weaker
   consistent one. With ``score_checks=False`` the checks are gates only and the score is
   the similarity (for poor depth maps, where a flat textured plane agrees with a template
   better than the object itself does: the bearing frame).
6. **Dense edge search** (``edge_refine=k``, off by default): LINEMOD's similarity over 63
   features is flat across neighbouring views (measured: median 4-6 degrees at 1000 sets,
   well above the template spacing), so the best k hypotheses are refined by coordinate
   descent over a small rotation and an image-plane shift, maximising the mean
   |cos(theta_render - theta_scene)| of unquantised gradient orientations over every edge
   pixel of the render (``edge_score``); their score becomes that agreement times the
   checks. Image only (no depth, not ICP); about 0.3-1 s per hypothesis.
7. **3-D NMS**: hypotheses of one class whose origins are closer than ``nms_radius`` x the
   mesh diameter (default 0.3) describe one object; the best-scored one is kept.
8. **Refinement** (``refine=True`` and depth given, issue 7): a shift along the viewing ray
   to the measured depth of the visible surface, then projective point-to-plane ICP of the
   visible surface of the mesh at the hypothesis (rendered depth, back-projected into the
   object frame; ``icp_projective``), kept when it does not lower the depth agreement nor
   turn the object by more than ``max_icp_rotation_deg``; the depth check is recomputed
   over the visible pixels and the score updated.
9. **Support plane** (``support_plane=True`` with ``rest_axes={class_id: axis}``, off by
   default; after step 8): for objects resting on a table on a known face or axis (the
   axis in the object frame, e.g. model +y for an upright body of revolution), a plane is
   fitted robustly (RANSAC + least squares) to the scene depth in a ring around the
   rendered silhouette, the rest axis is turned onto its normal by the minimal rotation
   (about the visible surface's centroid; skipped when more than ``max_support_tilt_deg``,
   default 15, is needed or no plane holds half the ring), and the edge search is re-run
   with rotation only about the normal plus the image shift. The support is measured over
   many more pixels than the object, so it fixes the two tilt DoF far better than a small,
   smooth object's edges or noisy depth do (``posemotion.support_plane``).
"""
from __future__ import annotations

import math
import dataclasses
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

from . import _core, support_plane
from .mesh import Mesh
from .render import render

__all__ = ["PoseEstimator", "PoseHypothesis", "TemplateGeometry", "template_geometry"]


@dataclass(eq=False)
class PoseHypothesis:
    """One pose estimate: ``T_cam_obj`` 4x4 in metres, ``score`` in [0, 1] (see module doc).

    ``similarity`` (LINEMOD percent), ``depth_fraction``/``color_fraction`` (the checks,
    NaN when not applied), ``roll`` (residual in-plane roll theta_p, radians), ``refined``
    (the depth refinement ran), ``icp_accepted`` (its ICP step was kept), ``edge_score``
    (after the dense edge search, else NaN), ``icp_rmse`` (metres) and ``icp_fitness`` (fraction of model
    points with a correspondence; NaN without refinement), ``match`` (the LINEMOD match).
    """

    class_id: str
    T_cam_obj: np.ndarray
    score: float
    template_id: int
    similarity: float = float("nan")
    depth_fraction: float = float("nan")
    color_fraction: float = float("nan")
    roll: float = 0.0
    refined: bool = False
    icp_rmse: float = float("nan")
    icp_fitness: float = float("nan")
    icp_accepted: bool = False
    edge_score: float = float("nan")
    support_tilt_deg: float = float("nan")
    match: object = None

    def __repr__(self) -> str:
        t = self.T_cam_obj[:3, 3]
        return (f"PoseHypothesis(class_id={self.class_id!r}, score={self.score:.3f}, template_id={self.template_id}, "
                f"t=[{t[0]:.3f}, {t[1]:.3f}, {t[2]:.3f}], refined={self.refined})")


@dataclass
class TemplateGeometry:
    """What pose estimation needs from one template set (level 0, all in box coordinates)."""

    view: _core.TemplateView
    T_cam_obj: np.ndarray
    grad_xy: np.ndarray        # (n, 2) colour-gradient features
    grad_angle: np.ndarray     # (n,) unquantised orientations, radians
    depth_xy: np.ndarray       # (m, 2) features (all modalities) with a training depth
    depth_mm: np.ndarray       # (m,) their training depth
    pivot: np.ndarray          # (2,) roll pivot: centroid of the features


def template_geometry(detector, template_id: int) -> TemplateGeometry:
    """Level-0 features, pose, K and box offset of a trained template set.

    ``offset`` in ``template_info`` is the top-left of the features' box in the training
    image, exactly what ``TemplateView.box_origin_px`` expects (a match at ``(x, y)`` means
    that corner was found at ``(x, y)``, and features sit at ``(x + f.x, y + f.y)``)."""
    info = detector.template_info(int(template_id))
    if info["T_cam_obj"] is None or info["K"] is None:
        raise ValueError(f"detector: template set {template_id} was trained without T_cam_obj or K "
                         "(train it with posemotion.train_object or pass both to add_template)")
    T = np.asarray(info["T_cam_obj"], dtype=np.float64)
    K = np.asarray(info["K"], dtype=np.float64)
    level0 = [t for t in info["templates"] if t["level"] == 0]
    grad = [t for t in level0 if t["modality"] == "color_gradient"]
    gx = np.concatenate([t["x"] for t in grad]) if grad else np.zeros(0, np.int32)
    gy = np.concatenate([t["y"] for t in grad]) if grad else np.zeros(0, np.int32)
    ga = np.concatenate([t["angle"] for t in grad]).astype(np.float64) if grad else np.zeros(0)
    ax = np.concatenate([t["x"] for t in level0])
    ay = np.concatenate([t["y"] for t in level0])
    ad = np.concatenate([t["depth_mm"] for t in level0]).astype(np.float64)
    keep = ad > 0
    pivot = np.array([ax.mean(), ay.mean()], dtype=np.float64)
    view = _core.TemplateView(T, K, np.asarray(info["offset"], dtype=np.float64))
    return TemplateGeometry(view, T, np.stack([gx, gy], 1).astype(np.float64), ga,
                            np.stack([ax[keep], ay[keep]], 1).astype(np.float64), ad[keep], pivot)


def _copy_hypothesis(h: "PoseHypothesis") -> "PoseHypothesis":
    c = dataclasses.replace(h)
    c.T_cam_obj = h.T_cam_obj.copy()
    return c


def _rotate(xy: np.ndarray, pivot: np.ndarray, roll: float) -> np.ndarray:
    c, s = math.cos(roll), math.sin(roll)
    d = xy - pivot
    return pivot + np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], 1)


def _sample(image: np.ndarray, xy: np.ndarray) -> tuple:
    """Values of image at rounded pixel positions, and which positions were inside."""
    H, W = image.shape[:2]
    ij = np.rint(xy).astype(np.int64)
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < W) & (ij[:, 1] >= 0) & (ij[:, 1] < H)
    out = np.zeros((len(xy),) + image.shape[2:], dtype=image.dtype)
    out[inside] = image[ij[inside, 1], ij[inside, 0]]
    return out, inside


DEPTH_WINDOW_PX = 2
ROLL_ITERATIONS = 6
ALIGN_RADIUS_PX = 3
EDGE_POWER = 1.0  # sharpness of the edge score (|cos|^p)


def _depth_check(depth: np.ndarray, xy: np.ndarray, expected_mm: np.ndarray, tol_mm: float) -> float:
    """Fraction of features whose expected depth is met within ``tol_mm`` by the scene depth
    somewhere in a (2 DEPTH_WINDOW_PX + 1)^2 window around them: silhouette features sit on
    depth edges, where one pixel of misplacement reads the background."""
    r = DEPTH_WINDOW_PX
    ok = np.zeros(len(xy), bool)
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            zs, inside = _sample(depth, xy + np.array([dx, dy]))
            zs = zs.astype(np.float64)
            ok |= inside & (zs > 0) & (np.abs(zs - expected_mm) <= tol_mm)
    return float(ok.mean()) if len(ok) else 0.0


def _hsv(rgb: np.ndarray) -> tuple:
    """Hue (degrees) and saturation of (N, 3) uint8 RGB."""
    c = rgb.astype(np.float64) / 255.0
    mx, mn = c.max(1), c.min(1)
    delta = mx - mn
    sat = np.where(mx > 0, delta / np.maximum(mx, 1e-12), 0.0)
    r, g, b = c[:, 0], c[:, 1], c[:, 2]
    safe = np.maximum(delta, 1e-12)
    hue = np.where(mx == r, ((g - b) / safe) % 6, np.where(mx == g, (b - r) / safe + 2, (r - g) / safe + 4)) * 60
    return hue, sat


SATURATION_GREY = 0.25
HUE_TOLERANCE_DEG = 30.0


def color_agreement(scene_rgb: np.ndarray, model_rgb: np.ndarray) -> float:
    """Fraction of pixel pairs whose colours agree (see module doc, colour check)."""
    if len(scene_rgb) == 0:
        return 0.0
    hs, ss = _hsv(scene_rgb)
    hm, sm = _hsv(model_rgb)
    grey_s, grey_m = ss < SATURATION_GREY, sm < SATURATION_GREY
    dh = np.abs((hs - hm + 180.0) % 360.0 - 180.0)
    agree = (grey_s & grey_m) | (~grey_s & ~grey_m & (dh < HUE_TOLERANCE_DEG))
    return float(agree.mean())


def _check_image(color, depth, K):
    if not isinstance(color, np.ndarray) or color.ndim != 3 or color.shape[2] != 3 or color.dtype != np.uint8:
        raise ValueError(f"color: expected an HxWx3 uint8 RGB image, got "
                         f"{getattr(color, 'shape', None)} {getattr(color, 'dtype', type(color).__name__)}")
    if depth is not None:
        if not isinstance(depth, np.ndarray) or depth.dtype != np.uint16 or depth.shape != color.shape[:2]:
            raise ValueError(f"depth: expected an HxW uint16 image (mm) of the colour image's size "
                             f"{color.shape[:2]}, got {getattr(depth, 'shape', None)} {getattr(depth, 'dtype', None)}")
    if K is None:
        raise ValueError("K: the scene camera matrix is required")
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"K: expected a finite 3x3 camera matrix with positive focal lengths, got {K.tolist()}")
    return np.ascontiguousarray(color), (None if depth is None else np.ascontiguousarray(depth)), K


class PoseEstimator:
    """6-DoF poses of the detector's classes in a frame (see the module doc for each step).

    ``detector``: a trained :class:`posemotion.linemod.Detector` whose template sets carry
    ``T_cam_obj`` and ``K`` (as :func:`posemotion.train_object` makes them); ``meshes``:
    ``{class_id: Mesh}`` in metres (used for the diameter, the colour check and ICP).
    """

    def __init__(self, detector, meshes: Mapping[str, Mesh], *, threshold: float = 80.0,
                 depth_tolerance: Optional[float] = None, min_depth_fraction: float = 0.5,
                 min_color_fraction: float = 0.4, nms_radius: float = 0.3, max_matches: int = 200,
                 max_refine: int = 5, icp_max_distance: Optional[float] = None,
                 refine_points: int = 1000, max_icp_rotation_deg: float = 10.0, score_checks: bool = True,
                 edge_refine: int = 0, max_align: int = 10, support_plane: bool = False,
                 rest_axes: Optional[Mapping[str, Sequence[float]]] = None,
                 max_support_tilt_deg: float = 15.0):
        if not hasattr(detector, "match") or not hasattr(detector, "template_info"):
            raise ValueError(f"detector: expected a posemotion.linemod.Detector, got {type(detector).__name__}")
        if not isinstance(meshes, Mapping) or not meshes:
            raise ValueError("meshes: expected a non-empty {class_id: Mesh} mapping")
        for cid, m in meshes.items():
            if not isinstance(m, Mesh):
                raise ValueError(f"meshes: entry {cid!r} is {type(m).__name__}, not a posemotion.Mesh")
        missing = [c for c in detector.class_ids if c not in meshes]
        if missing:
            raise ValueError(f"meshes: no mesh for the detector's classes {missing}")
        if not (0 <= threshold <= 100):
            raise ValueError(f"threshold: expected a percentage in [0, 100], got {threshold}")
        for name, v in (("min_depth_fraction", min_depth_fraction), ("min_color_fraction", min_color_fraction)):
            if not (0 <= v <= 1):
                raise ValueError(f"{name}: expected a fraction in [0, 1], got {v}")
        if not (nms_radius > 0):
            raise ValueError(f"nms_radius: expected a positive fraction of the diameter, got {nms_radius}")
        for name, v, lo in (("max_matches", max_matches, 1), ("max_align", max_align, 1), ("max_refine", max_refine, 0),
                            ("edge_refine", edge_refine, 0), ("refine_points", refine_points, 10)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
                raise ValueError(f"{name}: expected an integer >= {lo}, got {v!r}")
        if depth_tolerance is not None and not (depth_tolerance > 0):
            raise ValueError(f"depth_tolerance: expected a positive distance in metres, got {depth_tolerance}")
        if not (max_support_tilt_deg > 0):
            raise ValueError(f"max_support_tilt_deg: expected a positive angle, got {max_support_tilt_deg}")
        axes: Dict[str, np.ndarray] = {}
        for cid, a in dict(rest_axes or {}).items():
            if cid not in meshes:
                raise ValueError(f"rest_axes: {cid!r} is not one of the meshes' classes")
            v = np.asarray(a, dtype=np.float64).ravel()
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.linalg.norm(v) < 1e-9:
                raise ValueError(f"rest_axes: entry {cid!r} must be a finite non-zero 3-vector, got {a!r}")
            axes[cid] = v / np.linalg.norm(v)
        if support_plane and not axes:
            raise ValueError("support_plane: needs rest_axes ({class_id: axis in the object frame})")
        self.support_plane = bool(support_plane)
        self.rest_axes = axes
        self.max_support_tilt_deg = float(max_support_tilt_deg)
        self.detector = detector
        self.meshes: Dict[str, Mesh] = dict(meshes)
        self.threshold = float(threshold)
        self.depth_tolerance = depth_tolerance
        self.min_depth_fraction = float(min_depth_fraction)
        self.min_color_fraction = float(min_color_fraction)
        self.nms_radius = float(nms_radius)
        self.max_matches = int(max_matches)
        self.max_refine = int(max_refine)
        self.icp_max_distance = icp_max_distance
        self.refine_points = int(refine_points)
        self.max_icp_rotation_deg = float(max_icp_rotation_deg)
        self.score_checks = bool(score_checks)
        self.edge_refine = int(edge_refine)
        self.max_align = int(max_align)
        self._geometry: Dict[int, TemplateGeometry] = {}
        self._diameter = {c: float(m.diameter) for c, m in self.meshes.items()}
        self._colored = {c: m.colors is not None for c, m in self.meshes.items()}

    # -- per template ---------------------------------------------------------------
    def geometry(self, template_id: int) -> TemplateGeometry:
        g = self._geometry.get(template_id)
        if g is None:
            g = self._geometry[template_id] = template_geometry(self.detector, template_id)
        return g

    def tolerance(self, class_id: str) -> float:
        """Depth-check tolerance in metres for a class."""
        if self.depth_tolerance is not None:
            return float(self.depth_tolerance)
        return max(0.008, 0.1 * self._diameter[class_id])

    # -- pose from one match ----------------------------------------------------------
    def hypothesis_from_match(self, m, color: np.ndarray, depth: Optional[np.ndarray], K: np.ndarray,
                              check: bool = True, align: bool = True) -> Optional[PoseHypothesis]:
        """Pose (steps 1-4) of one LINEMOD match; None when a check rejects it. ``align``:
        search the box corner and the roll (``_align``); else roll from the match's corner."""
        g = self.geometry(m.template_id)
        corner = np.array([m.x, m.y], dtype=np.float64)
        roll = 0.0
        if len(g.grad_xy) >= 3:
            corner, roll = self._align(g, color, corner, ALIGN_RADIUS_PX if align else 0)
        z = float("nan")
        depth_fraction = float("nan")
        tol = self.tolerance(m.class_id)
        if depth is not None and len(g.depth_xy):
            xy = _rotate(g.depth_xy, g.pivot, roll) + corner
            zs, inside = _sample(depth, xy)
            zs = zs.astype(np.float64)
            zs[~inside] = 0
            if np.any(zs > 0):
                od = _core.depth_from_features(zs, g.depth_mm, 1000.0 * g.T_cam_obj[2, 3], 1000.0 * tol)
                z = od.z
                expected = g.depth_mm + (1000.0 * z - 1000.0 * g.T_cam_obj[2, 3])
                depth_fraction = _depth_check(depth, xy, expected, 1000.0 * tol)
            else:
                depth_fraction = 0.0
            if check and depth_fraction < self.min_depth_fraction:
                return None
        T = _core.pose_from_match(g.view, float(corner[0]), float(corner[1]), K, roll, g.pivot, z)
        h = PoseHypothesis(m.class_id, T, 0.0, int(m.template_id), similarity=float(m.similarity),
                           depth_fraction=depth_fraction, roll=roll, match=m)
        if self._colored[m.class_id]:
            h.color_fraction = self._color_check(h, color, K)
            if check and h.color_fraction < self.min_color_fraction:
                return None
        h.score = self._score(h)
        return h

    def _align(self, g: TemplateGeometry, color: np.ndarray, corner: np.ndarray, radius: int):
        """Box corner and in-plane roll theta_p (section 3.4.3) of a match.

        LINEMOD's spread responses make the similarity flat over +-T/2 pixels, so the
        match's corner is uncertain by a pixel or two (measured: (2, -1) px off at 100 %%
        similarity), and a shifted sampling biases the roll by degrees. Search: every corner
        within +-ALIGN_RADIUS_PX (then +-1 around the best) gets theta by a two-step fixed
        point (features of a rolled object sit at rolled positions); the corner whose
        unquantised orientations agree best (largest resultant) wins."""
        A = self._scene_angle_image(color)
        c, roll, _ = _core.align_corner_and_roll(A, g.grad_xy, g.grad_angle, g.pivot, corner,
                                                 radius, ROLL_ITERATIONS)
        return np.asarray(c, dtype=np.float64), float(roll)

    def _score(self, h: PoseHypothesis) -> float:
        s = h.similarity / 100.0
        if self.score_checks:
            for f in (h.depth_fraction, h.color_fraction):
                if not math.isnan(f):
                    s *= f
        return float(s)

    def _color_check(self, h: PoseHypothesis, color: np.ndarray, K: np.ndarray) -> float:
        H, W = color.shape[:2]
        r = render(self.meshes[h.class_id], h.T_cam_obj, K, (W, H), crop=True, normals=False, cull_back="auto")
        ys, xs = np.nonzero(r.mask)
        if len(xs) == 0:
            return 0.0
        pick = np.linspace(0, len(xs) - 1, min(200, len(xs))).astype(int)
        ys, xs = ys[pick], xs[pick]
        x0, y0 = r.offset
        return color_agreement(color[ys + y0, xs + x0], r.color[ys, xs])

    # -- refinement ---------------------------------------------------------------------
    def visible_model_points(self, class_id: str, T_cam_obj: np.ndarray, K: np.ndarray, size) -> np.ndarray:
        """Model points (object frame) of the surface visible at T_cam_obj: rendered depth,
        back-projected and moved into the object frame, sub-sampled to ``refine_points``."""
        r = render(self.meshes[class_id], T_cam_obj, K, size, crop=True, normals=False, color=False,
                   cull_back="auto")
        ys, xs = np.nonzero(r.mask)
        if len(xs) == 0:
            return np.zeros((0, 3))
        z = r.depth[ys, xs].astype(np.float64)
        x0, y0 = r.offset
        u, v = xs + x0, ys + y0
        Ki = np.linalg.inv(K)
        P = (Ki @ np.stack([u * z, v * z, z], 0)).T
        if len(P) > self.refine_points:
            P = P[np.linspace(0, len(P) - 1, self.refine_points).astype(int)]
        Tinv = np.linalg.inv(T_cam_obj)
        return P @ Tinv[:3, :3].T + Tinv[:3, 3]

    def depth_agreement(self, class_id: str, T_cam_obj: np.ndarray, depth: np.ndarray, K: np.ndarray) -> tuple:
        """(fraction of visible model pixels whose scene depth agrees within the tolerance,
        median |residual| in metres over the agreeing ones) at pose T_cam_obj."""
        H, W = depth.shape
        r = render(self.meshes[class_id], T_cam_obj, K, (W, H), crop=True, normals=False, color=False,
                   cull_back="auto")
        ys, xs = np.nonzero(r.mask)
        if len(xs) == 0:
            return 0.0, float("nan")
        x0, y0 = r.offset
        zm = r.depth[ys, xs].astype(np.float64)
        zs = depth[ys + y0, xs + x0].astype(np.float64) * 1e-3
        res = np.abs(zs - zm)
        ok = (zs > 0) & (res <= 0.5 * self.tolerance(class_id))
        return float(ok.mean()), (float(np.median(res[ok])) if ok.any() else float("nan"))

    def edge_score(self, class_id: str, T: np.ndarray, color: np.ndarray, K: np.ndarray) -> float:
        """Agreement of gradient orientations between the render at T and the scene: mean of
        |cos(theta_render - theta_scene)| over the render's edge pixels (0 where the scene
        has no gradient). Orientations modulo pi, as LINEMOD's (eq. 3.1), but unquantised
        and at every edge pixel rather than 63 features."""
        return self._edge_model(class_id, T, color, K)[0]

    def _edge_model(self, class_id: str, T: np.ndarray, color: np.ndarray, K: np.ndarray):
        """(edge score at T, edge model) from one render. The model is the render's edge
        pixels lifted into the object frame, each with a point one pixel along its edge:
        projected at a nearby pose C it predicts where the edge lands and how it is turned
        (exact for in-plane motion, first order otherwise; edges that appear or vanish are
        missed), so :meth:`refine_edges` ranks its candidate moves without rendering them.
        None when the render has fewer than 10 edge pixels."""
        H, W = color.shape[:2]
        r = render(self.meshes[class_id], T, K, (W, H), crop=True, normals=False, cull_back="auto")
        x0, y0, w, hh = r.bbox
        if w == 0:
            return 0.0, None
        pad = 3  # background around the crop, so the silhouette's gradients are seen
        img = np.zeros((hh + 2 * pad, w + 2 * pad, 3), np.uint8)
        img[pad:pad + hh, pad:pad + w] = r.color
        m = np.zeros(img.shape[:2], bool)
        m[pad:pad + hh, pad:pad + w] = r.mask > 0
        ring = m | np.roll(m, 1, 0) | np.roll(m, -1, 0) | np.roll(m, 1, 1) | np.roll(m, -1, 1)
        ys, xs = np.nonzero(ring)
        px = np.stack([xs, ys], 1).astype(np.int32)
        ar = _core.gradient_angles_at(img, px, 30.0)
        use = np.isfinite(ar)
        if use.sum() < 10:
            return 0.0, None
        ar = ar[use]
        pc = px[use]  # padded-crop coordinates
        px = pc + np.array([x0 - pad, y0 - pad], np.int32)
        asc = self._scene_angles(color, px)
        c = np.abs(np.cos(ar - asc)) ** EDGE_POWER
        c[~np.isfinite(c)] = 0.0
        # depth at each edge pixel; ring pixels just outside the silhouette take the
        # largest depth among their 4 neighbours (the object's side of the edge)
        d = np.zeros(img.shape[:2], np.float64)
        d[pad:pad + hh, pad:pad + w] = np.where(r.mask > 0, r.depth, 0.0)
        dn = np.maximum.reduce([d, np.roll(d, 1, 0), np.roll(d, -1, 0), np.roll(d, 1, 1), np.roll(d, -1, 1)])
        z = np.where(d[pc[:, 1], pc[:, 0]] > 0, d[pc[:, 1], pc[:, 0]], dn[pc[:, 1], pc[:, 0]])
        ok = z > 0
        u = px[ok].astype(np.float64)
        tangent = np.stack([-np.sin(ar[ok]), np.cos(ar[ok])], 1)
        Ki = np.linalg.inv(K)
        Tinv = np.linalg.inv(T)

        def lift(uv):
            X = (Ki @ np.vstack([uv.T, np.ones(len(uv))])) * z[ok]
            return (Tinv[:3, :3] @ X + Tinv[:3, 3:4]).T

        model = (lift(u), lift(u + tangent), len(ar))
        return float(c.mean()), model

    def _predicted_edge_score(self, model, C: np.ndarray, color: np.ndarray, K: np.ndarray) -> float:
        """Edge score at pose C predicted from an edge model (``_edge_model``)."""
        P, Q, n = model
        def project(X):
            Y = X @ C[:3, :3].T + C[:3, 3]
            Y = Y @ K.T
            return Y[:, :2] / Y[:, 2:3]
        p, q = project(P), project(Q)
        t = q - p
        ar = np.arctan2(-t[:, 0], t[:, 1])  # the gradient is normal to the edge's direction
        asc = self._scene_angles(color, np.rint(p).astype(np.int64))
        c = np.abs(np.cos(ar - asc)) ** EDGE_POWER
        return float(np.nansum(c) / n)

    def _scene_angle_image(self, color: np.ndarray) -> np.ndarray:
        cache = getattr(self, "_angle_cache", None)
        if cache is None or cache[0] is not color:
            cache = self._angle_cache = (color, _core.gradient_angle_image(color, 10.0))
        return cache[1]

    def _scene_angles(self, color: np.ndarray, px: np.ndarray) -> np.ndarray:
        """Scene gradient orientations (``_core.gradient_angle_image``, magnitude >= 10) at
        (N, 2) integer pixels (x, y); NaN where weak or outside. The orientation image is
        computed once per frame (``estimate`` drops it, so an image changed in place between
        calls is seen anew)."""
        A = self._scene_angle_image(color)
        x, y = px[:, 0], px[:, 1]
        H, W = A.shape
        inside = (x >= 0) & (x < W) & (y >= 0) & (y < H)
        out = np.full(len(px), np.nan)
        out[inside] = A[y[inside], x[inside]]
        return out

    def refine_edges(self, h: PoseHypothesis, color: np.ndarray, K: np.ndarray,
                     steps_deg=(4.0, 2.0, 1.0, 0.5), steps_px=(2.0, 2.0, 1.0, 0.5), axes=None,
                     tries: int = 4) -> float:
        """Local search over a small rotation (about ``axes``, unit vectors in the camera
        frame, default its x, y, z; about the object origin) and an image-plane shift at
        fixed depth, maximising :meth:`edge_score`; updates h.T_cam_obj and returns the
        final edge score.

        Per step size, the moves (+-step about each axis, +-step px along x and y) are
        ranked by the score the current render's edge model predicts for them
        (``_predicted_edge_score``, no rendering); the best ``tries`` are rendered in that
        order and the first that truly improves is taken; the step size shrinks when none
        does. The prediction is good for shifts and in-plane turns and rough for tilts
        (the silhouette changes), so the first few ranked moves are tried even when none is
        predicted to gain (on obj 1 at 1000 sets, 20 poses: median error 1.52 / 1.20 /
        1.06 degrees with 2 / 3 / 5 tries, 0.84 trying every move at 4x the renders). Every accepted score is a real render's, so the search never reports
        a pose better than it is."""
        T = h.T_cam_obj.copy()
        best, model = self._edge_model(h.class_id, T, color, K)
        z = T[2, 3]
        f = math.sqrt(K[0, 0] * K[1, 1])
        rot_axes = [np.asarray(a, float) / np.linalg.norm(a) for a in (np.eye(3) if axes is None else axes)]
        for sd, sp in zip(steps_deg, steps_px):
            while model is not None:
                moves = []
                for k in range(len(rot_axes) + 2):
                    for sign in (1.0, -1.0):
                        C = T.copy()
                        if k < len(rot_axes):
                            C[:3, :3] = _core.rodrigues(rot_axes[k], sign * math.radians(sd)) @ T[:3, :3]
                        else:
                            C[k - len(rot_axes), 3] += sign * sp * z / f
                        moves.append((self._predicted_edge_score(model, C, color, K), len(moves), C))
                moves.sort(key=lambda mv: (-mv[0], mv[1]))
                taken = False
                for pred, _, C in moves[:tries]:
                    sc, m = self._edge_model(h.class_id, C, color, K)
                    if sc > best + 1e-6:
                        best, T, model, taken = sc, C, m, True
                        break
                if not taken:
                    break
        h.T_cam_obj = T
        return best

    def _ray_shift(self, class_id: str, T: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
        """Move the object along its viewing ray so that the median depth residual of its
        visible surface is zero (eq. 3.26 over the whole visible surface; keeps the image)."""
        H, W = depth.shape
        T = T.copy()
        for _ in range(2):
            r = render(self.meshes[class_id], T, K, (W, H), crop=True, normals=False, color=False, cull_back="auto")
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
            near = np.abs(d - np.median(d)) <= self.tolerance(class_id)
            shift = float(np.median(d[near])) if near.any() else 0.0
            T[:3, 3] *= (T[2, 3] + shift) / T[2, 3]
        return T

    def refine(self, h: PoseHypothesis, depth: np.ndarray, K: np.ndarray) -> PoseHypothesis:
        """Refinement of one hypothesis against the scene depth (issue 7), re-scored:
        (1) shift along the viewing ray to the measured depth of the visible surface;
        (2) projective point-to-plane ICP of the visible model points with a shrinking
        correspondence gate, accepted only when it does not lower the depth agreement and
        turns the object by at most ``max_icp_rotation_deg`` (on a smooth or noisy depth
        map, or a small object on a large plane, ICP slides; the template's orientation is
        then the better one)."""
        H, W = depth.shape
        T1 = self._ray_shift(h.class_id, h.T_cam_obj, depth, K)
        frac1, _ = self.depth_agreement(h.class_id, T1, depth, K)
        h.T_cam_obj, h.refined = T1, True
        src = self.visible_model_points(h.class_id, T1, K, (W, H))
        if len(src) >= 10:
            dmax = self.icp_max_distance if self.icp_max_distance is not None else max(0.01, 0.1 * self._diameter[h.class_id])
            T, res = T1, None
            for scale in (1.0, 0.5, 0.25):  # coarse capture, then precision
                try:
                    res = _core.icp_projective(src, depth, K, T, max_distance=dmax * scale, window=2,
                                               max_iterations=15)
                except ValueError:
                    res = None
                    break
                T = res.T_target_source
            if res is not None:
                h.icp_rmse, h.icp_fitness = float(res.rmse), float(res.fitness)
                frac2, _ = self.depth_agreement(h.class_id, T, depth, K)
                dR = T[:3, :3] @ T1[:3, :3].T
                turn = math.degrees(math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(dR) - 1)))))
                if frac2 >= frac1 and turn <= self.max_icp_rotation_deg:
                    h.T_cam_obj, frac1 = T, frac2
                    h.icp_accepted = True
        if not math.isnan(h.depth_fraction):
            h.depth_fraction = frac1
        h.score = self._score(h)
        return h

    def support_normal(self, class_id: str, T: np.ndarray, depth: np.ndarray, K: np.ndarray):
        """Normal (camera frame, towards the camera) of the plane fitted robustly to the
        scene depth in a ring around the object's silhouette at T (``support_plane`` module),
        or None when fewer than 200 ring pixels, or under half of them, lie on one plane."""
        H, W = depth.shape
        r = render(self.meshes[class_id], T, K, (W, H), crop=True, normals=False, color=False, cull_back="auto")
        ys, xs = np.nonzero(r.mask)
        if len(xs) == 0:
            return None
        mask = np.zeros((H, W), bool)
        x0, y0 = r.offset
        mask[ys + y0, xs + x0] = True
        size = max(ys.max() - ys.min(), xs.max() - xs.min()) + 1
        ry, rx = support_plane.ring_pixels(mask, inner_px=max(4, size // 8), outer_px=max(20, size // 2))
        P = support_plane.backproject(depth, K, ry, rx)
        if len(P) > 4000:
            P = P[np.linspace(0, len(P) - 1, 4000).astype(int)]
        fit = support_plane.fit_plane(P, threshold=max(0.002, 0.25 * self.tolerance(class_id)))
        if fit is None or fit[2].sum() < max(200, 0.5 * len(P)):
            return None
        return fit[0]

    def refine_support(self, h: PoseHypothesis, color: np.ndarray, depth: np.ndarray, K: np.ndarray) -> PoseHypothesis:
        """Support-plane refinement (``support_plane=True``; see the ``support_plane``
        module): turn the class's rest axis onto the normal of the plane around the object
        (minimal rotation about the centroid of the visible surface, so the depth placed by
        :meth:`refine` is kept; skipped beyond ``max_support_tilt_deg``), then the edge
        search with rotation only about that normal (the DoF the support leaves) plus the
        image shift at fixed depth. Sets ``h.support_tilt_deg`` (NaN when no plane was
        found or the tilt was too large to trust)."""
        h.support_tilt_deg = float("nan")
        axis = self.rest_axes.get(h.class_id)
        if axis is None:
            return h
        n = self.support_normal(h.class_id, h.T_cam_obj, depth, K)
        if n is None:
            return h
        R, tilt = support_plane.align_axis(h.T_cam_obj[:3, :3], axis, n)
        if tilt > self.max_support_tilt_deg:
            return h
        h.support_tilt_deg = tilt
        # pivot: the centroid of the visible surface, which the depth refinement has placed
        # (turning about the model origin would move the measured surface in depth)
        T = h.T_cam_obj.copy()
        H, W = depth.shape
        src = self.visible_model_points(h.class_id, T, K, (W, H))
        c = T[:3, :3] @ src.mean(0) + T[:3, 3] if len(src) else T[:3, 3].copy()
        Q = R @ T[:3, :3].T
        T[:3, :3] = R
        T[:3, 3] = c + Q @ (h.T_cam_obj[:3, 3] - c)
        h.T_cam_obj = T
        es = self.refine_edges(h, color, K, steps_deg=(2.0, 1.0, 0.5), steps_px=(2.0, 1.0, 0.5), axes=[n])
        if not math.isnan(h.edge_score):
            h.edge_score = es
        frac, _ = self.depth_agreement(h.class_id, h.T_cam_obj, depth, K)
        if not math.isnan(h.depth_fraction):
            h.depth_fraction = frac
        h.score = self._score(h)  # as refine() scores
        return h

    # -- the frame ----------------------------------------------------------------------
    def estimate(self, color: np.ndarray, depth: Optional[np.ndarray] = None, K=None, *,
                 refine: bool = True, class_ids: Optional[Sequence[str]] = None,
                 threshold: Optional[float] = None) -> List[PoseHypothesis]:
        """Pose hypotheses in one frame, best first (module doc). ``refine`` runs ICP on the
        best ``max_refine`` hypotheses when ``depth`` is given."""
        color, depth, K = _check_image(color, depth, K)
        hyps = self.estimate_stages(color, depth, K, edge_refine=(self.edge_refine,), class_ids=class_ids,
                                    threshold=threshold)[self.edge_refine]
        if refine and depth is not None:
            for h in hyps[: self.max_refine]:
                self.refine(h, depth, K)
                if self.support_plane:
                    self.refine_support(h, color, depth, K)
            hyps = self.suppress(hyps)
        return hyps

    def estimate_stages(self, color: np.ndarray, depth: Optional[np.ndarray] = None, K=None, *,
                        edge_refine: Sequence[int] = (0,), class_ids: Optional[Sequence[str]] = None,
                        threshold: Optional[float] = None) -> Dict[int, List[PoseHypothesis]]:
        """Hypotheses before depth refinement (steps 1-7) for several ``edge_refine``
        settings from one LINEMOD match and one corner + roll search per match: {k: list,
        best first}, each as ``estimate(..., refine=False)`` with ``edge_refine=k`` gives
        (experiments compare the stages without paying the detection twice)."""
        color, depth, K = _check_image(color, depth, K)
        self._angle_cache = None
        thr = self.threshold if threshold is None else float(threshold)
        match_depth = depth if "depth_normal" in self.detector.modalities else None
        matches = self.detector.match(color, depth=match_depth, K=K if match_depth is not None else None,
                                      threshold=thr, class_ids=list(class_ids) if class_ids else None)
        first: List[PoseHypothesis] = []
        for m in matches[: self.max_matches]:
            h = self.hypothesis_from_match(m, color, depth, K, align=False)
            if h is not None:
                first.append(h)
        aligned: Dict[int, Optional[PoseHypothesis]] = {}  # per match: its corner + roll search

        def align(h: PoseHypothesis) -> Optional[PoseHypothesis]:
            if id(h) not in aligned:
                aligned[id(h)] = self.hypothesis_from_match(h.match, color, depth, K)
            a = aligned[id(h)]
            return None if a is None else _copy_hypothesis(a)

        out: Dict[int, List[PoseHypothesis]] = {}
        for k in edge_refine:
            k = int(k)
            # the corner + roll search (section 3.4.3) only for the survivors of a first NMS;
            # with the edge search, for the best seeds over all classes instead (several
            # seeds per object, NMS afterwards: LINEMOD's similarity is flat across
            # neighbouring views of a smooth object, the dense edge score is not)
            seeds = (sorted(first, key=lambda h: -h.score)[: max(self.max_align, k)] if k
                     else self.suppress(first)[: self.max_align])
            hyps = [a for a in (align(h) for h in seeds) if a is not None]
            if k:
                hyps.sort(key=lambda h: -h.score)
                hyps = hyps[:k]
                for h in hyps:
                    h.edge_score = self.refine_edges(h, color, K)
                    h.score = h.edge_score * (self._score(h) / max(h.similarity / 100.0, 1e-9))
                hyps.sort(key=lambda h: -h.score)
            out[k] = self.suppress(hyps)
        return out

    def suppress(self, hyps: List[PoseHypothesis]) -> List[PoseHypothesis]:
        """3-D NMS (``_core.nms_3d``): per class, radius = nms_radius x diameter."""
        if not hyps:
            return []
        classes = sorted({h.class_id for h in hyps})
        index = {c: i for i, c in enumerate(classes)}
        P = np.array([h.T_cam_obj[:3, 3] for h in hyps])
        kept = _core.nms_3d(P, [h.score for h in hyps], [index[h.class_id] for h in hyps],
                            [self.nms_radius * self._diameter[c] for c in classes])
        return [hyps[i] for i in kept]
