"""The bearing-housing recipe: train (cached) + estimate + refine on the bundled frame.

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
the board plane fitted around it, see ``posemotion.pose.support_plane``).
"""

from __future__ import annotations

import math
import os
from typing import Optional, Union

import numpy as np

from ..evaluation.datasets import BearingFrame
from ..evaluation.pose_errors import pose_errors
from ..io.mesh import Mesh
from ..linemod import Detector
from ..pose import PoseEstimator, PoseHypothesis
from ..render.views import look_at_origin
from ..training import train_object
from .detector_cache import cached_detector

__all__ = [
    "BEARING_CLASS",
    "BEARING_REST_AXIS",
    "BEARING_SETTINGS",
    "bearing_errors",
    "bearing_estimator",
    "bearing_views",
    "estimate_bearing_pose",
    "train_bearing_detector",
]

BEARING_CLASS = "bearing"
#: The axis the housing stands on (model frame): its axis of revolution, normal to its base.
BEARING_REST_AXIS = (0.0, 1.0, 0.0)

BEARING_SETTINGS = {
    "version": 1,
    "modalities": ["color_gradient", "depth_normal"],
    "T": [5, 8],
    "num_features": 63,
    "elevation_deg": [20.0, 70.0, 2.5],  # start, stop (inclusive), step: ray vs. plane normal to the axis
    "azimuth_deg": [0.0],  # symmetric about the axis: one azimuth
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
                    T = look_at_origin(r * d, math.radians(ip))
                    poses.append(T @ _Y_TO_Z)
    return np.array(poses)


def train_bearing_detector(
    cache_dir: Optional[Union[str, os.PathLike]] = None,
    *,
    frame: Optional[BearingFrame] = None,
    progress: Optional[bool] = None,
    settings: dict = BEARING_SETTINGS,
):
    """``(detector, mesh)`` for the bearing housing; the trained detector is cached in
    ``cache_dir`` (default :func:`default_cache_dir`) under a key of the settings, the
    camera and the mesh file, and loaded from there on later calls."""
    frame = frame if frame is not None else BearingFrame()
    mesh = Mesh.load(frame.model_path, scale=0.001)

    def train() -> Detector:
        det = Detector(
            modalities=tuple(settings["modalities"]),
            T=tuple(settings["T"]),
            num_features=settings["num_features"],
            num_threads=2,
        )
        train_object(
            det, mesh, BEARING_CLASS, frame.K, tuple(settings["size"]), bearing_views(settings), progress=progress
        )
        return det

    det = cached_detector("bearing", settings, frame.K, [frame.model_path], train, cache_dir)
    return det, mesh


def bearing_estimator(
    detector=None, mesh: Optional[Mesh] = None, cache_dir: Optional[os.PathLike] = None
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
    # than the part's own edges fix its tilt (the edge search alone leaves the axis several
    # degrees off; the demo benchmark prints both).
    return PoseEstimator(
        detector,
        {BEARING_CLASS: mesh},
        threshold=80.0,
        depth_tolerance=0.015,
        min_depth_fraction=0.4,
        score_checks=False,
        max_refine=1,
        edge_refine=8,
        support_plane=True,
        rest_axes={BEARING_CLASS: BEARING_REST_AXIS},
    )


def estimate_bearing_pose(
    frame: Optional[BearingFrame] = None, detector=None, cache_dir: Optional[os.PathLike] = None
) -> PoseHypothesis:
    """Best refined pose of the bearing housing in ``frame`` (default: the bundled frame).
    Raises ValueError when nothing passes the checks."""
    frame = frame if frame is not None else BearingFrame()
    mesh = Mesh.load(frame.model_path, scale=0.001)
    est = bearing_estimator(detector, mesh if detector is not None else None, cache_dir)
    hyps = est.estimate(frame.color, frame.depth, frame.K, refine=True)
    if not hyps:
        raise ValueError("frame: no bearing hypothesis passed the depth check")
    return hyps[0]


def bearing_errors(T_cam_obj: np.ndarray, frame: Optional[BearingFrame] = None, mesh: Optional[Mesh] = None) -> dict:
    """How far a bearing pose is from the frame's ArUco ground truth, symmetry-aware: the
    demo's measures (`posemotion.evaluation.pose_errors`) as a dict: ``axis_deg`` (angle between
    the model y axes), ``rotation_deg`` (full angle, for information), ``reprojection_px``
    (mean image distance of the model points after the best spin about the axis),
    ``depth_residual_mm`` (|median(measured - rendered)| over the visible surface; the ground
    truth's own depth is ~37 mm off the sensor's, so depth is judged against the sensor)."""
    frame = frame if frame is not None else BearingFrame()
    mesh = mesh if mesh is not None else Mesh.load(frame.model_path, scale=0.001)
    e = pose_errors(T_cam_obj, frame.T_cam_obj, mesh, frame.K, frame.depth)
    return {
        "axis_deg": e.axis_rotation_deg,
        "rotation_deg": e.rotation_deg,
        "reprojection_px": e.reprojection_px,
        "depth_residual_mm": e.depth_residual_mm,
    }
