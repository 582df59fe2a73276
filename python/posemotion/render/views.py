"""Viewpoints for template training: camera poses over a hemisphere or sphere.

Conventions (C++ ``cpp/render/views.hpp``): the object's +z axis is "up"; elevation is
measured from the object's xy plane (0 = side view, 90 = camera straight above looking
down -z, negative = from below); azimuth = atan2(y, x) of the camera position. Cameras
look at the object origin (OpenCV camera: z forward, y down) with the object's +z
pointing up in the image; at the poles the azimuth-0 limit is used. In-plane angles
rotate the camera about its optical axis: ``T = Rz(angle) @ T(angle = 0)``, so the object
turns by +angle about the camera z axis (clockwise on the image). Angles are in
degrees in this module, distances in metres.

Poses are ordered direction-major, then radius, then in-plane angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from .. import _core
from .._core import look_at_origin
from .solid_angle import templates_for_accuracy

__all__ = ["ViewsInfo", "look_at_origin", "sample_views", "view_directions", "views_for_accuracy"]


@dataclass(frozen=True)
class ViewsInfo:
    """Per-pose grouping of a view set (arrays of length N unless noted)."""

    directions: np.ndarray  # (D, 3) distinct unit view directions (object -> camera)
    direction_index: np.ndarray  # index into directions
    radius: np.ndarray  # metres
    inplane_deg: np.ndarray  # degrees
    elevation_deg: np.ndarray  # degrees
    azimuth_deg: np.ndarray  # degrees


def _angles(values, name: str) -> list:
    if isinstance(values, (int, float)) and not isinstance(values, bool):
        values = [values]
    try:
        out = [float(v) for v in values]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number or a sequence of numbers, got {values!r}") from None
    if not out:
        raise ValueError(f"{name}: needs at least one value")
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"{name}: values must be finite, got {out}")
    return out


def sample_views(
    n: Optional[int] = 1000,
    radius: Union[float, Sequence[float]] = 0.6,
    elevation: Tuple[float, float] = (0.0, 90.0),
    inplane: Union[float, Sequence[float]] = (0.0,),
    *,
    method: str = "fibonacci",
    subdivisions: Optional[int] = None,
    return_info: bool = False,
):
    """Camera poses ``T_cam_obj`` ((N, 4, 4) float64) looking at the object origin.

    ``method="fibonacci"``: ``n`` directions spread evenly (equal area) over the band of
    elevations ``elevation = (min_deg, max_deg)``; ``method="icosahedron"``: the vertices of
    an icosahedron subdivided ``subdivisions`` times (10 4^k + 2 over the sphere) that lie
    in the band (pass ``n=None``). ``(-90, 90)`` is the whole sphere. ``radius``: one
    distance or several (metres); ``inplane``: angles in degrees about the optical axis.
    Every direction is combined with every radius and in-plane angle. With
    ``return_info=True`` returns ``(poses, ViewsInfo)``.
    """
    if method == "fibonacci":
        if subdivisions is not None:
            raise ValueError("subdivisions: only used with method='icosahedron'")
        if n is None or isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"n: expected a positive integer number of directions, got {n!r}")
        n_dirs, k = int(n), 0
    elif method == "icosahedron":
        if n is not None and n != 1000:  # 1000 is the default of the fibonacci method
            raise ValueError("n: not used with method='icosahedron' (set subdivisions)")
        k = 2 if subdivisions is None else subdivisions
        if isinstance(k, bool) or int(k) != k:
            raise ValueError(f"subdivisions: expected an integer, got {subdivisions!r}")
        n_dirs, k = 1, int(k)
    else:
        raise ValueError(f"method: expected 'fibonacci' or 'icosahedron', got {method!r}")
    try:
        lo, hi = (float(e) for e in elevation)
    except (TypeError, ValueError):
        raise ValueError(f"elevation: expected (min_deg, max_deg), got {elevation!r}") from None
    radii = _angles(radius, "radius")
    angles = _angles(inplane, "inplane")
    d = _core.sample_views(
        method, n_dirs, k, math.radians(lo), math.radians(hi), radii, [math.radians(a) for a in angles]
    )
    poses = d["T_cam_obj"]
    if not return_info:
        return poses
    dirs = d["directions"]
    di = d["direction_index"]
    per_pose = dirs[di] if len(di) else np.zeros((0, 3))
    info = ViewsInfo(
        directions=dirs,
        direction_index=di,
        radius=np.asarray(radii)[d["radius_index"]],
        inplane_deg=np.asarray(angles)[d["inplane_index"]],
        elevation_deg=np.degrees(np.arcsin(np.clip(per_pose[:, 2], -1.0, 1.0))),
        azimuth_deg=np.degrees(np.arctan2(per_pose[:, 1], per_pose[:, 0])),
    )
    return poses, info


def views_for_accuracy(
    theta_error: float,
    radius: Union[float, Sequence[float]] = 0.6,
    elevation: Tuple[float, float] = (0.0, 90.0),
    inplane: Union[float, Sequence[float]] = (0.0,),
    *,
    return_info: bool = False,
):
    """Fibonacci views whose number of directions meets the orientation error
    ``theta_error`` (radians) by the report's solid-angle model (eq. 3.21, see
    ``posemotion.accuracy``), counted over the requested elevation band (the hemisphere
    by default: ``templates_for_accuracy(theta_error)`` directions)."""
    try:
        lo, hi = (math.radians(float(e)) for e in elevation)
    except (TypeError, ValueError):
        raise ValueError(f"elevation: expected (min_deg, max_deg), got {elevation!r}") from None
    if not (-90.0 <= math.degrees(lo) <= math.degrees(hi) <= 90.0):
        raise ValueError(f"elevation: expected -90 <= min <= max <= 90 degrees, got {elevation!r}")
    band = 2.0 * math.pi * (math.sin(hi) - math.sin(lo))  # solid angle of the band
    if band <= 0.0:
        raise ValueError(f"elevation: the band {elevation!r} has no area")
    n = templates_for_accuracy(theta_error, solid_angle=band)
    return sample_views(n=n, radius=radius, elevation=elevation, inplane=inplane, return_info=return_info)


def view_directions(T_cam_obj) -> np.ndarray:
    """Unit directions (N, 3) from the object to the camera, in the object frame (``-R^T t``),
    of poses (N, 4, 4): what a view sphere samples."""
    T = np.asarray(T_cam_obj, dtype=np.float64)
    d = -np.einsum("nji,nj->ni", T[:, :3, :3], T[:, :3, 3])
    return d / np.linalg.norm(d, axis=1, keepdims=True)
