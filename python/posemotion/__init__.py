"""posemotion: find a known object in an RGB-D image and move a robot arm to it safely.

The performance-critical parts (LINEMOD matching, rendering, ICP, the motion
set-point evaluator) live in the C++ extension ``posemotion._core``; this package
composes them. Units: metres, radians and seconds unless a name says otherwise
(``depth_mm``, ``*_deg``). Frames are named explicitly: ``T_cam_obj`` is the pose of
the object in the camera frame.
"""
from __future__ import annotations

import numpy as _np

from . import _core

if int(_np.__version__.split(".")[0]) >= 2 and _core.PYBIND11_VERSION < 212:
    raise ImportError(
        f"posemotion's extension was built with pybind11 {_core.PYBIND11_VERSION // 100}."
        f"{_core.PYBIND11_VERSION % 100}, which cannot read NumPy {_np.__version__} arrays; "
        "install numpy<2 (pip install 'numpy<2')"
    )
from ._core import rigid_inverse, skew, validate_pose, vee
from .motion import (
    Motion,
    MotionLimits,
    MotionSequence,
    ScrewParameters,
    SoftMotionProfile,
    axis_angle,
    plan_motion,
    rodrigues,
    se3_exp,
    se3_log,
    so3_log,
)
from . import datasets, imageio, metrics, tasks  # noqa: E402  (after the NumPy check)
from .icp import (IcpResult, PointCloudData, depth_to_points, estimate_normals, icp, icp_multiscale,
                  icp_projective, read_point_cloud, voxel_downsample)
from .icp import estimate_covariances
from . import accuracy, views  # noqa: E402  (render: accuracy model, view sampling)
from .mesh import Mesh  # noqa: E402
from .render import RenderResult, render, render_many  # noqa: E402
from .views import sample_views, views_for_accuracy  # noqa: E402
from . import linemod  # noqa: E402  (LINEMOD detector: posemotion.linemod.Detector)
from .training import TrainResult, train_object  # noqa: E402  (model-based training)
from .estimator import PoseEstimator, PoseHypothesis  # noqa: E402  (pose from matches)
from . import pipelines  # noqa: E402  (bearing recipe, evaluate's estimator)

__version__: str = _core.__version__

__all__ = ["__version__", "rigid_inverse", "skew", "validate_pose", "vee"]
__all__ += ["Motion", "MotionLimits", "MotionSequence", "ScrewParameters", "SoftMotionProfile",
            "axis_angle", "plan_motion", "rodrigues", "se3_exp", "se3_log", "so3_log"]
__all__ += ["datasets", "imageio", "metrics", "tasks"]
__all__ += ["IcpResult", "PointCloudData", "depth_to_points", "estimate_normals", "icp",
            "icp_multiscale", "icp_projective", "read_point_cloud", "voxel_downsample"]
__all__ += ["estimate_covariances"]
__all__ += ["Mesh", "RenderResult", "accuracy", "render", "render_many", "sample_views", "views",
            "views_for_accuracy"]
__all__ += ["linemod"]
from . import experiments  # noqa: E402  (similarity curves and the accuracy measurement, report 3.5)
__all__ += ["experiments"]
__all__ += ["PoseEstimator", "PoseHypothesis", "TrainResult", "pipelines", "train_object"]
