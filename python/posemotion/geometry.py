"""Rigid-body and camera geometry, written once for the whole package (C++: ``cpp/geometry``).

SE(3)/SO(3) maths (``skew``, ``vee``, ``rodrigues``, ``se3_exp``, ``se3_log``, ...) comes
straight from the extension. This module adds the camera helpers every stage needs, so
that none of them re-derives a pinhole projection or a rotation angle in numpy:

* :func:`rotation_angle`: the angle of ``R_a^T R_b`` from ``atan2(|sin|, cos)``, which keeps
  full precision near 0 where ``arccos((tr - 1) / 2)`` loses half the digits;
* :func:`project`: pinhole projection ``u = K (R X + t)`` of object points into pixels;
* :func:`backproject`: camera-frame points of pixels with a known depth (the inverse);
* :func:`validate_intrinsics`: the one check of a 3x3 camera matrix.

Units: metres and radians; pixels are (x, y) = (column, row).
"""

from __future__ import annotations

import numpy as np

from . import _core
from ._core import (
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

__all__ = [
    "axis_angle",
    "backproject",
    "project",
    "project_to_so3",
    "rigid_inverse",
    "rodrigues",
    "rotation_angle",
    "rotation_angle_deg",
    "rotation_angles",
    "se3_exp",
    "se3_log",
    "skew",
    "so3_log",
    "transform_points",
    "validate_intrinsics",
    "validate_pose",
    "vee",
]


def validate_intrinsics(K, name: str = "K") -> np.ndarray:
    """``K`` as a float64 3x3 pinhole matrix ``[[fx, s, cx], [0, fy, cy], [0, 0, 1]]`` with
    finite entries and fx, fy > 0; ``ValueError`` naming ``name`` otherwise."""
    return _core.validate_intrinsics(K, name)


def rotation_angle(R_a, R_b) -> float:
    """Angle (radians, in [0, pi]) of the relative rotation ``R_a^T R_b``; 3x3 rotations or
    4x4 poses (their rotation blocks)."""
    return _core.rotation_angle(R_a, R_b)


def rotation_angles(R_a, R_b) -> np.ndarray:
    """:func:`rotation_angle` of each pair: ``R_a`` (N, 3, 3), ``R_b`` (N, 3, 3) or one (3, 3)."""
    return _core.rotation_angles(R_a, R_b)


def rotation_angle_deg(R_a, R_b) -> float:
    """:func:`rotation_angle` in degrees."""
    return float(np.degrees(_core.rotation_angle(R_a, R_b)))


def transform_points(T_b_a, points_a) -> np.ndarray:
    """Points (N, 3) of frame a expressed in frame b: ``R p + t`` with ``T_b_a`` 4x4."""
    T = np.asarray(T_b_a, dtype=np.float64)
    P = np.asarray(points_a, dtype=np.float64)
    return P @ T[:3, :3].T + T[:3, 3]


def project(points_obj, T_cam_obj, K) -> np.ndarray:
    """Pixels (N, 2) of object points (N, 3, metres) seen at ``T_cam_obj`` through ``K``;
    points at or behind the camera (z <= 0) give NaN."""
    return _core.project_points(points_obj, T_cam_obj, K)


def backproject(pixels, z, K) -> np.ndarray:
    """Camera-frame points (N, 3, metres) of pixels (N, 2) (x, y) at depths ``z`` (N,), metres."""
    return _core.backproject_pixels(pixels, z, K)
