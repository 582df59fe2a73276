"""Ready-made pipelines: train (cached) + estimate + refine on the bundled bearing frame.

The demo codes against exactly these two names::

    det, mesh = train_bearing_detector()        # cached after the first run
    h = estimate_bearing_pose()                  # PoseHypothesis on the bundled RGB-D frame

Choice of views (the bearing housing is rotationally symmetric about its model y axis):
azimuth about the axis does not change its appearance, so the template budget goes to the
angle between the viewing ray and the axis (``BEARING_AXIS_ELEVATION_DEG``), the in-plane
rotation (the report's ``linemod_settings.yml``: -45..45 degrees) and the distance. The
views are built in a frame whose +z is the model's y axis, so ``elevation`` is measured
from the plane perpendicular to the symmetry axis.

Modalities: colour gradients and depth normals (the board under the object is flat and
textured: its normals are all alike, the housing's are not), the depth check of the
estimator (eq. 3.26 plus feature depth agreement), then projective ICP, then the
support-plane step (the part stands on the board: its axis is turned onto the normal of
the board plane fitted around it, see ``posemotion.support_plane``).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path
from typing import Optional, Tuple

import numpy as np

from . import _core
from .datasets import BearingFrame
from .estimator import PoseEstimator, PoseHypothesis
from .mesh import Mesh
from .training import train_object
from .views import sample_views

__all__ = ["BEARING_SETTINGS", "bearing_views", "train_bearing_detector", "estimate_bearing_pose",
           "bearing_errors", "bearing_estimator", "dataset_estimator", "default_cache_dir"]

BEARING_CLASS = "bearing"
#: The axis the housing stands on (model frame): its axis of revolution, normal to its base.
BEARING_REST_AXIS = (0.0, 1.0, 0.0)

BEARING_SETTINGS = {
    "version": 1,
    "modalities": ["color_gradient", "depth_normal"],
    "T": [5, 8],
    "num_features": 63,
    "elevation_deg": [20.0, 70.0, 2.5],   # start, stop (inclusive), step: ray vs. plane normal to the axis
    "azimuth_deg": [0.0],                 # symmetric about the axis: one azimuth
    "inplane_deg": [-45.0, 45.0, 5.0],
    "distance_m": [0.60, 0.675, 0.025],
    "size": [640, 480],
}

# Model y (the symmetry axis) -> +z of the view sampler ("up"): a rotation of +90 deg about x.
_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])


def _steps(a: float, b: float, step: float) -> np.ndarray:
    return np.arange(a, b + 0.5 * step, step)


def bearing_views(settings: dict = BEARING_SETTINGS) -> np.ndarray:
    """T_cam_obj of every training view ((N, 4, 4)), see the module doc."""
    poses = []
    for el in _steps(*settings["elevation_deg"]):
        for az in settings["azimuth_deg"]:
            e, a = math.radians(el), math.radians(az)
            d = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
            for r in _steps(*settings["distance_m"]):
                for ip in _steps(*settings["inplane_deg"]):
                    T = _core.look_at_origin(r * d, math.radians(ip))
                    poses.append(T @ _Y_TO_Z)
    return np.array(poses)


def default_cache_dir() -> Path:
    """``$POSEMOTION_CACHE`` or ``~/.cache/posemotion``."""
    env = os.environ.get("POSEMOTION_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "posemotion"


def _key(settings: dict, K: np.ndarray, mesh_path: Path) -> str:
    h = hashlib.sha256(json.dumps(settings, sort_keys=True).encode())
    h.update(np.asarray(K, dtype=np.float64).tobytes())
    h.update(Path(mesh_path).read_bytes())
    return h.hexdigest()[:16]


def train_bearing_detector(cache_dir: Optional[os.PathLike] = None, *, frame: Optional[BearingFrame] = None,
                           progress: Optional[bool] = None, settings: dict = BEARING_SETTINGS):
    """``(detector, mesh)`` for the bearing housing; the trained detector is cached in
    ``cache_dir`` (default :func:`default_cache_dir`) under a key of the settings, the
    camera and the mesh file, and loaded from there on later calls."""
    from . import linemod

    frame = frame if frame is not None else BearingFrame()
    mesh = Mesh.load(frame.model_path, scale=0.001)
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    path = cache / f"bearing-{_key(settings, frame.K, frame.model_path)}.pmlm"
    if path.is_file():
        try:
            return linemod.Detector.load(str(path)), mesh
        except ValueError:
            pass  # corrupt or old cache: retrain below
    det = linemod.Detector(modalities=tuple(settings["modalities"]), T=tuple(settings["T"]),
                           num_features=settings["num_features"], num_threads=2)
    train_object(det, mesh, BEARING_CLASS, frame.K, tuple(settings["size"]), bearing_views(settings),
                 progress=progress)
    cache.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    det.save(str(tmp))
    os.replace(tmp, path)
    return det, mesh


def bearing_estimator(detector=None, mesh: Optional[Mesh] = None, cache_dir: Optional[os.PathLike] = None
                      ) -> PoseEstimator:
    """The PoseEstimator used by :func:`estimate_bearing_pose`."""
    if detector is None or mesh is None:
        det, m = train_bearing_detector(cache_dir)
        detector = detector if detector is not None else det
        mesh = mesh if mesh is not None else m
    # The sensor's depth of this small metallic part is smooth and noisy (+-25 mm at the
    # features): a 15 mm tolerance and gate-only checks (score = similarity), see estimator.
    # The part stands upright on the ArUco board: its axis of revolution (model +y) is the
    # board's normal, which the sensor measures over ~10^4 board pixels around it far better
    # than the part's own edges fix its tilt (measured: the edge search alone leaves the
    # axis 5.7 deg off, the fitted board normal is 0.9 deg from the ground truth's axis).
    return PoseEstimator(detector, {BEARING_CLASS: mesh}, threshold=80.0, depth_tolerance=0.015,
                         min_depth_fraction=0.4, score_checks=False, max_refine=1,
                         edge_refine=8, support_plane=True, rest_axes={BEARING_CLASS: BEARING_REST_AXIS})


def estimate_bearing_pose(frame: Optional[BearingFrame] = None, detector=None,
                          cache_dir: Optional[os.PathLike] = None) -> PoseHypothesis:
    """Best refined pose of the bearing housing in ``frame`` (default: the bundled frame).
    Raises ValueError when nothing passes the checks."""
    frame = frame if frame is not None else BearingFrame()
    mesh = Mesh.load(frame.model_path, scale=0.001)
    est = bearing_estimator(detector, mesh if detector is not None else None, cache_dir)
    hyps = est.estimate(frame.color, frame.depth, frame.K, refine=True)
    if not hyps:
        raise ValueError("frame: no bearing hypothesis passed the depth check")
    return hyps[0]


def dataset_estimator(dataset, templates: int = 1000, radius=0.9, objects=None,
                      cache_dir: Optional[os.PathLike] = None, progress: Optional[bool] = None,
                      edge_refine: int = 0):
    """An estimator for ``posemotion evaluate``: ``estimate(color, depth, K)`` returning
    ``{"obj_id", "T_cam_obj", "score"}`` dicts. The bundled bearing frame uses the bearing
    pipeline; a BOP scene gets ``templates`` template sets per object: Fibonacci views over
    the sphere, split evenly over the distances ``radius`` (metres, one or several: LINEMOD
    matches at one scale) with in-plane 0 (the roll estimate covers small rolls),
    trained with the scene's camera and cached like :func:`train_bearing_detector`.
    ``edge_refine``: the estimator's dense edge search on the best k hypotheses (0: off)."""
    from . import linemod

    if isinstance(dataset, BearingFrame):
        est = bearing_estimator(cache_dir=cache_dir)

        def run_bearing(color, depth, K):
            return [{"obj_id": dataset.obj_id, "T_cam_obj": h.T_cam_obj, "score": h.score}
                    for h in est.estimate(color, depth, K, refine=depth is not None)]
        return run_bearing
    if isinstance(templates, bool) or int(templates) != templates or templates < 1:
        raise ValueError(f"templates: expected a positive number of template sets per object, got {templates!r}")
    frames = iter(dataset)
    first = next(frames, None)
    if first is None:
        raise ValueError("dataset: no frame")
    K = first.K
    H, W = first.color.shape[:2]
    ids = list(objects) if objects else list(dataset.objects)
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    radii = [float(r) for r in (radius if isinstance(radius, (list, tuple)) else [radius])]
    if not radii or not all(r > 0 and math.isfinite(r) for r in radii):
        raise ValueError(f"radius: expected positive distances in metres, got {radius!r}")
    settings = {"version": 1, "templates": int(templates), "radius": radii, "size": [W, H],
                "elevation": [-90.0, 90.0], "objects": [int(o) for o in ids]}
    views = sample_views(n=max(1, int(templates) // len(radii)), radius=radii, elevation=(-90.0, 90.0))
    meshes = {f"obj_{int(o):06d}": Mesh.load(dataset.model_path(o), scale=0.001) for o in ids}
    h = hashlib.sha256(_key(settings, K, dataset.model_path(ids[0])).encode())
    for o in ids[1:]:
        h.update(Path(dataset.model_path(o)).read_bytes())
    file = cache / f"bop-{h.hexdigest()[:16]}.pmlm"
    det = None
    if file.is_file():
        try:
            det = linemod.Detector.load(str(file))
        except ValueError:
            det = None  # corrupt cache: retrain
    if det is None:
        det = linemod.Detector(modalities=("color_gradient",), num_threads=2)
        for name, mesh in meshes.items():
            train_object(det, mesh, name, K, (W, H), views, progress=progress)
        cache.mkdir(parents=True, exist_ok=True)
        det.save(str(file.with_suffix(".tmp")))
        os.replace(file.with_suffix(".tmp"), file)
    det.num_threads = 2
    if isinstance(edge_refine, bool) or int(edge_refine) != edge_refine or edge_refine < 0:
        raise ValueError(f"edge_refine: expected a number of hypotheses >= 0, got {edge_refine!r}")
    est = PoseEstimator(det, meshes, threshold=80.0, max_matches=100, edge_refine=int(edge_refine))

    def run(color, depth, K):
        return [{"obj_id": int(h.class_id[4:]), "T_cam_obj": h.T_cam_obj, "score": h.score}
                for h in est.estimate(color, depth, K, refine=depth is not None)]
    return run


def bearing_errors(T_cam_obj: np.ndarray, frame: Optional[BearingFrame] = None, mesh: Optional[Mesh] = None) -> dict:
    """How far a bearing pose is from the frame's ArUco ground truth, symmetry-aware: the
    demo's measures (`posemotion.demo.pose_errors`) as a dict: ``axis_deg`` (angle between
    the model y axes), ``rotation_deg`` (full angle, for information), ``reprojection_px``
    (mean image distance of the model points after the best spin about the axis),
    ``depth_residual_mm`` (|median(measured - rendered)| over the visible surface; the ground
    truth's own depth is ~37 mm off the sensor's, so depth is judged against the sensor)."""
    from .demo import pose_errors

    frame = frame if frame is not None else BearingFrame()
    mesh = mesh if mesh is not None else Mesh.load(frame.model_path, scale=0.001)
    e = pose_errors(T_cam_obj, frame.T_cam_obj, mesh, frame.K, frame.depth)
    return {"axis_deg": e.axis_rotation_deg, "rotation_deg": e.rotation_deg,
            "reprojection_px": e.reprojection_px, "depth_residual_mm": e.depth_residual_mm}
