"""Orientation accuracy against the number of template sets, beside the report's solid-angle
prediction (sections 3.4.2-3.4.3, ``posemotion.render.solid_angle``). Two protocols:

**Nearest template** (:func:`measured_orientation_error`): a detector trained on ``n``
Fibonacci view directions over the hemisphere (in-plane angle 0, so n counts view
directions as in the report's model) is shown random other views; the error is the angle
between the test view direction and that of the best-matching template set (and, as an
oracle, of the nearest template direction), compared with ``accuracy_for_templates(n)``
(eq. 3.25).

**Full estimator** (:func:`synthetic_accuracy`): the mesh is trained with ``n`` Fibonacci view
directions over an elevation band (one distance, in-plane 0); test poses are *not* template
poses: a uniformly random direction in the same band, a random in-plane roll within
+-``roll_deg`` (recovered by the roll estimate of section 3.4.3), the same distance, and a
random lateral shift (the object is seen off the optical axis, which eq. 3.6-3.9 must
handle). The render is composited over a real background frame with its mask. The
estimator runs on RGB only (translation from the template's distance); the best-scored
hypothesis is compared with the ground truth; no ICP. ``edge_refine=k`` adds the estimator's
dense edge-orientation local search on the best k hypotheses (image only, not ICP).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .._util import as_count
from ..geometry import rotation_angle, rotation_angle_deg, validate_intrinsics
from ..io.mesh import Mesh
from ..linemod import Detector
from ..pose import PoseEstimator
from ..render import look_at_origin, render, render_many, sample_views, view_directions
from ..render.solid_angle import accuracy_for_templates
from ..training import train_object
from .detector_settings import DEFAULT_MODALITIES, check_mesh, check_modalities
from .turntable import LINEMOD_KINECT_K, mesh_centre

__all__ = [
    "AccuracyRow",
    "OrientationErrors",
    "composite",
    "measured_orientation_error",
    "nearest_view_deg",
    "random_test_poses",
    "synthetic_accuracy",
    "synthetic_accuracy_stages",
    "table",
]


@dataclass
class AccuracyRow:
    n_sets: int
    trained: int
    predicted_deg: float  # arccos(1 - Omega / (2 pi n)) over the band
    rotation_deg: np.ndarray = field(repr=False)  # per test pose (inf: not detected)
    translation_mm: np.ndarray = field(repr=False)
    train_seconds: float = 0.0
    estimate_seconds: float = 0.0
    nearest_deg: Optional[np.ndarray] = field(default=None, repr=False)  # per pose: nearest_view_deg

    @property
    def detected(self) -> float:
        return float(np.mean(np.isfinite(self.rotation_deg)))

    def quantile(self, q: float, which: str = "rotation") -> float:
        v = self.rotation_deg if which == "rotation" else self.translation_mm
        return float(np.quantile(v, q)) if len(v) else float("nan")  # inf counts as a large error


def random_test_poses(
    n: int, radius: float, elevation=(10.0, 80.0), roll_deg: float = 5.0, shift_m: float = 0.06, seed: int = 0
) -> np.ndarray:
    """(n, 4, 4) T_cam_obj: random direction in the band, roll, lateral shift (see module doc)."""
    rng = np.random.default_rng(seed)
    lo, hi = (math.radians(e) for e in elevation)
    out = []
    for _ in range(n):
        s = rng.uniform(math.sin(lo), math.sin(hi))  # uniform in area over the band
        az = rng.uniform(-math.pi, math.pi)
        c = math.sqrt(1 - s * s)
        d = np.array([c * math.cos(az), c * math.sin(az), s])
        T = look_at_origin(radius * d, math.radians(rng.uniform(-roll_deg, roll_deg)))
        T = T.copy()
        T[:2, 3] += rng.uniform(-shift_m, shift_m, 2) * np.array([1.0, 0.6])
        out.append(T)
    return np.array(out)


def nearest_view_deg(poses: np.ndarray, views: np.ndarray) -> np.ndarray:
    """Per pose, the angle (degrees) between its viewing direction and the nearest training
    view's, both as the camera's direction in the object frame (-R^T t): the floor a
    template set count allows (the in-plane roll is estimated separately, section 3.4.3)."""
    c = np.clip(view_directions(poses) @ view_directions(views).T, -1.0, 1.0)
    return np.degrees(np.arccos(c.max(axis=1)))


def composite(mesh: Mesh, T_cam_obj: np.ndarray, K: np.ndarray, background: np.ndarray) -> np.ndarray:
    """The render of ``mesh`` at ``T_cam_obj`` pasted over ``background`` through its mask."""
    H, W = background.shape[:2]
    r = render(mesh, T_cam_obj, K, (W, H), crop=True, normals=False)
    out = background.copy()
    x0, y0 = r.offset
    h, w = r.mask.shape
    sub = out[y0 : y0 + h, x0 : x0 + w]
    m = r.mask > 0
    sub[m] = r.color[m]
    return out


def synthetic_accuracy(
    mesh: Mesh, class_id: str, K: np.ndarray, backgrounds: Sequence[np.ndarray], *, edge_refine: int = 0, **options
) -> List[AccuracyRow]:
    """One row per template-set count (see the module doc) for one estimator stage
    (``edge_refine``); ``options`` as for :func:`synthetic_accuracy_stages`."""
    return synthetic_accuracy_stages(mesh, class_id, K, backgrounds, stages={"": edge_refine}, **options)[""]


def synthetic_accuracy_stages(
    mesh: Mesh,
    class_id: str,
    K: np.ndarray,
    backgrounds: Sequence[np.ndarray],
    n_sets: Sequence[int] = (100, 1000),
    n_poses: int = 50,
    radius: float = 0.6,
    elevation=(10.0, 80.0),
    seed: int = 0,
    threshold: float = 70.0,
    modalities=("color_gradient",),
    progress: Optional[bool] = False,
    stages: Optional[Dict[str, int]] = None,
) -> Dict[str, List[AccuracyRow]]:
    """``synthetic_accuracy`` for several estimator stages at once, {stage name: rows}:
    ``stages`` maps a name to its ``edge_refine`` (default {"match": 0, "+edges": 2}). Each
    detector is trained once and each scene matched once for all stages
    (``PoseEstimator.estimate_stages``). ``estimate_seconds`` is the time of all stages."""
    stages = {"match": 0, "+edges": 2} if stages is None else dict(stages)
    H, W = backgrounds[0].shape[:2]
    poses = random_test_poses(n_poses, radius, elevation, seed=seed)
    scenes = [composite(mesh, T, K, backgrounds[i % len(backgrounds)]) for i, T in enumerate(poses)]
    band = 2 * math.pi * (math.sin(math.radians(elevation[1])) - math.sin(math.radians(elevation[0])))
    out: Dict[str, List[AccuracyRow]] = {name: [] for name in stages}
    for n in n_sets:
        det = Detector(modalities=tuple(modalities), num_threads=2)
        views = sample_views(n=int(n), radius=radius, elevation=elevation)
        t0 = time.perf_counter()
        res = train_object(det, mesh, class_id, K, (W, H), views, progress=progress)
        t_train = time.perf_counter() - t0
        est = PoseEstimator(det, {class_id: mesh}, threshold=threshold, max_matches=30, min_color_fraction=0.3)
        nearest = nearest_view_deg(poses, views)
        rot: Dict[str, List[float]] = {name: [] for name in stages}
        tra: Dict[str, List[float]] = {name: [] for name in stages}
        t0 = time.perf_counter()
        for T, img in zip(poses, scenes):
            by_k = est.estimate_stages(img, None, K, edge_refine=tuple(sorted(set(stages.values()))))
            for name, k in stages.items():
                hyps = by_k[k]
                if hyps:
                    rot[name].append(rotation_angle_deg(hyps[0].T_cam_obj, T))
                    tra[name].append(1000.0 * float(np.linalg.norm(hyps[0].T_cam_obj[:3, 3] - T[:3, 3])))
                else:
                    rot[name].append(math.inf)
                    tra[name].append(math.inf)
        t_est = time.perf_counter() - t0
        for name in stages:
            out[name].append(
                AccuracyRow(
                    int(n),
                    res.added,
                    math.degrees(accuracy_for_templates(int(n), band)),
                    np.array(rot[name]),
                    np.array(tra[name]),
                    t_train,
                    t_est,
                    nearest,
                )
            )
    return out


def table(rows: Dict[str, List[AccuracyRow]]) -> str:
    """Markdown table: model / stage, sets, solid-angle prediction (max error, eq. 3.25)
    and the nearest training view's median error (the floor), detection rate, rotation
    quantiles, translation, timings."""
    head = (
        "| model / stage | sets | predicted max deg | nearest view median deg | detected | rot median deg | "
        "rot p90 deg | trans median mm | train s | est ms/frame |"
    )
    lines = [head, "|" + " --- |" * 10]
    for name, rs in rows.items():
        for r in rs:
            near = float(np.median(r.nearest_deg)) if r.nearest_deg is not None else float("nan")
            lines.append(
                f"| {name} | {r.n_sets} | {r.predicted_deg:.2f} | {near:.2f} | {r.detected:.2f} | "
                f"{r.quantile(0.5):.2f} | {r.quantile(0.9):.2f} | {r.quantile(0.5, 'translation'):.1f} | "
                f"{r.train_seconds:.1f} | {1000 * r.estimate_seconds / max(1, len(r.rotation_deg)):.0f} |"
            )
    return "\n".join(lines)


# ----------------------------------------------------------------------------- nearest template


@dataclass
class OrientationErrors:
    """Per test view (radians): ``matched`` the angle between the test view direction and
    that of the best-matching template set; ``nearest`` the same for the nearest template
    direction (what a perfect matcher would reach); ``rotation`` the full rotation angle
    between the test pose and the best template's pose. ``predicted``: the model's
    ``accuracy_for_templates(n)`` (eq. 3.25). ``found``: views where any template matched."""

    n_templates: int
    matched: np.ndarray
    nearest: np.ndarray
    rotation: np.ndarray
    found: np.ndarray
    predicted: float

    def summary(self) -> Dict[str, float]:
        """Mean, median and max of the matched and nearest errors, degrees."""
        out = {"n": self.n_templates, "predicted_deg": math.degrees(self.predicted)}
        for key in ("matched", "nearest", "rotation"):
            v = np.degrees(getattr(self, key))
            out.update(
                {
                    f"{key}_mean_deg": float(v.mean()),
                    f"{key}_median_deg": float(np.median(v)),
                    f"{key}_max_deg": float(v.max()),
                }
            )
        out["found_fraction"] = float(self.found.mean())
        return out


def measured_orientation_error(
    mesh: Mesh,
    n_templates: int,
    n_test: int = 50,
    *,
    radius: float = 0.6,
    elevation_deg: Tuple[float, float] = (0.0, 90.0),
    K=LINEMOD_KINECT_K,
    size: Tuple[int, int] = (640, 480),
    modalities: Sequence[str] = DEFAULT_MODALITIES,
    seed: int = 0,
    num_threads: int = 1,
) -> OrientationErrors:
    """Train a detector on ``n_templates`` Fibonacci view directions over the hemisphere
    (elevations ``elevation_deg``, in-plane angle 0, distance ``radius`` metres), render
    ``n_test`` views from random directions (uniform over the same band, seeded) and measure
    the orientation error of the best-matching template set (class doc). Frames are the
    rendered object on an empty background, cropped to its box plus a margin."""
    mesh = check_mesh(mesh)
    n = as_count(n_templates, "n_templates")
    n_test = as_count(n_test, "n_test")
    K = validate_intrinsics(K)
    mods = check_modalities(modalities)
    lo, hi = (math.radians(float(e)) for e in elevation_deg)
    if not (-math.pi / 2 <= lo < hi <= math.pi / 2):
        raise ValueError(f"elevation_deg: expected -90 <= min < max <= 90, got {elevation_deg!r}")
    band = 2.0 * math.pi * (math.sin(hi) - math.sin(lo))
    centre = mesh_centre(mesh)
    shift = np.eye(4)
    shift[:3, 3] = -centre  # views look at the centre of the bounding box
    T_views = sample_views(n=n, radius=radius, elevation=elevation_deg, method="fibonacci") @ shift
    det = Detector(modalities=mods, num_threads=num_threads)
    uses_depth = "depth_normal" in mods
    for T, r in zip(T_views, render_many(mesh, T_views, K, size, crop=True, normals=False)):
        c, d, msk = _frame(r)
        det.add_template(
            "object", c, msk, depth=d if uses_depth else None, K=_shifted(K, r) if uses_depth else None, T_cam_obj=T
        )
    rng = np.random.default_rng(seed)
    sin_el = rng.uniform(math.sin(lo), math.sin(hi), n_test)  # uniform over the band's area
    az = rng.uniform(-math.pi, math.pi, n_test)
    cos_el = np.sqrt(1.0 - sin_el**2)
    dirs = np.stack([cos_el * np.cos(az), cos_el * np.sin(az), sin_el], axis=1)
    T_test = np.stack([look_at_origin(radius * d, 0.0) for d in dirs]) @ shift
    template_dirs = view_directions(T_views)
    matched = np.zeros(n_test)
    nearest = np.zeros(n_test)
    rotation = np.zeros(n_test)
    found = np.zeros(n_test, dtype=bool)
    for i, r in enumerate(render_many(mesh, T_test, K, size, crop=True, normals=False)):
        c, d, _ = _frame(r)
        cos_all = np.clip(template_dirs @ dirs[i], -1.0, 1.0)
        nearest[i] = math.acos(cos_all.max())
        ms = det.match(
            c, depth=d if uses_depth else None, K=_shifted(K, r) if uses_depth else None, threshold=0.0, nms=False
        )
        if ms:
            best = max(ms, key=lambda m: m.similarity)
            found[i] = True
            tid = best.template_id
        else:  # nothing scored: count the worst template as chosen
            tid = int(np.argmin(cos_all))
        matched[i] = math.acos(cos_all[tid])
        rotation[i] = rotation_angle(T_test[i], T_views[tid])
    return OrientationErrors(n, matched, nearest, rotation, found, accuracy_for_templates(n, solid_angle=band))


_FRAME_MARGIN_PX = 16


def _frame(r):
    """A crop's colour, depth and mask padded by a margin (matching needs the box inside)."""
    m = _FRAME_MARGIN_PX

    def pad(a):
        return np.pad(a, ((m, m), (m, m)) + ((0, 0),) * (a.ndim - 2))

    return (
        np.ascontiguousarray(pad(r.color)),
        np.ascontiguousarray(pad(r.depth_mm)),
        np.ascontiguousarray(pad(r.mask)),
    )


def _shifted(K: np.ndarray, r) -> np.ndarray:
    K2 = K.copy()
    K2[0, 2] -= r.offset[0] - _FRAME_MARGIN_PX
    K2[1, 2] -= r.offset[1] - _FRAME_MARGIN_PX
    return K2
