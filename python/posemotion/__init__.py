"""posemotion: find a known object in an RGB-D image and move a robot arm to it safely.

The performance-critical parts (LINEMOD matching, rendering, ICP, the motion set-point
evaluator) live in the C++ extension ``posemotion._core``; the sub-packages mirror its
components and compose them. Imports run one way, from the applications down to the core::

    app -> experiments, evaluation, calibration -> pose, training -> linemod, render, icp, motion
        -> geometry, io -> _core, _util

This module only gathers the public names. Units: metres, radians and seconds unless a
name says otherwise (``depth_mm``, ``*_deg``). Frames are named explicitly: ``T_cam_obj``
is the pose of the object in the camera frame.
"""

from __future__ import annotations

import logging as _logging
import sys as _sys

import numpy as _np

from . import _core

if int(_np.__version__.split(".")[0]) >= 2 and _core.PYBIND11_VERSION < 212:
    raise ImportError(
        f"posemotion's extension was built with pybind11 {_core.PYBIND11_VERSION // 100}."
        f"{_core.PYBIND11_VERSION % 100}, which cannot read NumPy {_np.__version__} arrays; "
        "install numpy<2 (pip install 'numpy<2')"
    )

from . import app, calibration, evaluation, experiments, geometry, io, linemod, motion, pose, training
from .app import bearing as pipelines
from .app import demo, plots
from .evaluation import datasets, metrics
from .geometry import (
    axis_angle,
    project_to_so3,
    rigid_inverse,
    rodrigues,
    se3_exp,
    se3_log,
    skew,
    so3_log,
    validate_pose,
    vee,
)
from .icp import (
    IcpResult,
    depth_to_points,
    estimate_covariances,
    estimate_normals,
    icp,
    icp_multiscale,
    icp_projective,
    voxel_downsample,
)
from .io import Mesh, PointCloudData, read_point_cloud
from .io import image as imageio
from .motion import (
    Motion,
    MotionLimits,
    MotionSequence,
    ScrewParameters,
    SoftMotionProfile,
    plan_motion,
    setpoints,
    tasks,
)
from .pose import EstimatorSettings, PoseEstimator, PoseHypothesis, support_plane
from .render import RenderResult, render, render_many, sample_views, views, views_for_accuracy
from .render import solid_angle as accuracy
from .training import TrainResult, train_object

# Library code logs and never prints; the application (or the CLI) decides what is shown.
_logging.getLogger(__name__).addHandler(_logging.NullHandler())

__version__: str = _core.__version__

# Import paths of the former flat layout, kept so that users' scripts keep working.
for _old, _new in {
    "accuracy": accuracy,
    "datasets": datasets,
    "demo": demo,
    "estimator": pose.estimator,
    "imageio": imageio,
    "metrics": metrics,
    "pipelines": pipelines,
    "plots": plots,
    "pose_accuracy": experiments.orientation,
    "report_example": tasks.bottle,
    "setpoints": setpoints,
    "support_plane": support_plane,
    "tasks": tasks,
    "views": views,
}.items():
    _sys.modules.setdefault(f"{__name__}.{_old}", _new)
del _old, _new


def __getattr__(name: str):
    """``posemotion.arm`` is imported on first use: it needs the optional extra ``[arm]`` (Pinocchio)."""
    if name == "arm":
        import importlib

        return importlib.import_module(f"{__name__}.arm")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "EstimatorSettings",
    "IcpResult",
    "Mesh",
    "Motion",
    "MotionLimits",
    "MotionSequence",
    "PointCloudData",
    "PoseEstimator",
    "PoseHypothesis",
    "RenderResult",
    "ScrewParameters",
    "SoftMotionProfile",
    "TrainResult",
    "__version__",
    "accuracy",
    "app",
    "axis_angle",
    "calibration",
    "datasets",
    "depth_to_points",
    "estimate_covariances",
    "estimate_normals",
    "evaluation",
    "experiments",
    "geometry",
    "icp",
    "icp_multiscale",
    "icp_projective",
    "imageio",
    "io",
    "linemod",
    "metrics",
    "motion",
    "pipelines",
    "plan_motion",
    "pose",
    "project_to_so3",
    "read_point_cloud",
    "render",
    "render_many",
    "rigid_inverse",
    "rodrigues",
    "sample_views",
    "se3_exp",
    "se3_log",
    "setpoints",
    "skew",
    "so3_log",
    "tasks",
    "train_object",
    "training",
    "validate_pose",
    "vee",
    "views",
    "views_for_accuracy",
    "voxel_downsample",
]
