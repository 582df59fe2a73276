"""The rendered turntable scene of the report's similarity experiment (section 3.5.1).

The object's +z axis is the turntable axis, through the centre of the mesh's bounding box;
the object stands on a table plane at the bottom of its bounding box; the camera looks at
the centre from a height and a line-of-sight distance. Frames are the render composited
over a background (a plain table colour or a given frame), with the table plane's depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..geometry import backproject
from ..io.mesh import Mesh
from ..render import look_at_origin, render_many

__all__ = [
    "LINEMOD_KINECT_K",
    "TABLE_COLOR",
    "TurntableFrame",
    "check_background",
    "mesh_centre",
    "render_frames",
    "search_window",
    "table_depth",
    "turntable_pose",
]

# Intrinsics of the LINEMOD data set's Kinect (Hinterstoisser et al. ACCV 2012), 640x480.
LINEMOD_KINECT_K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.5704, 242.0490], [0.0, 0.0, 1.0]])
TABLE_COLOR = (150, 138, 120)  # plain light-brown table top (our choice), RGB
WINDOW_MARGIN_PX = 24  # search margin around the object's boxes: 3 cells of T = 8


def _rz(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def mesh_centre(mesh: Mesh) -> np.ndarray:
    lo, hi = mesh.bounds
    return 0.5 * (np.asarray(lo) + np.asarray(hi))


def turntable_pose(
    mesh: Mesh, angle_deg: float, camera_distance: float = 1.0, camera_height: float = 0.4, roll_deg: float = 0.0
) -> Tuple[np.ndarray, np.ndarray]:
    """``(T_cam_obj, T_cam_table)`` of the turntable scene (module doc): the table frame has its
    origin at the centre of the object's bounding box, +z the turntable axis; the object is
    turned by ``angle_deg`` about it; the camera looks at the origin from ``camera_height``
    above it at line-of-sight distance ``camera_distance`` (metres), rolled by ``roll_deg``
    about its optical axis."""
    d, h = float(camera_distance), float(camera_height)
    if not (math.isfinite(d) and d > 0):
        raise ValueError(f"camera_distance: expected a positive distance in metres, got {camera_distance!r}")
    if not (math.isfinite(h) and abs(h) < d):
        raise ValueError(f"camera_height: expected |camera_height| < camera_distance, got {camera_height!r}")
    position = np.array([math.sqrt(d * d - h * h), 0.0, h])
    T_cam_table = look_at_origin(position, math.radians(roll_deg))
    T_table_obj = _rz(math.radians(angle_deg))
    T_table_obj[:3, 3] = -T_table_obj[:3, :3] @ mesh_centre(mesh)
    return T_cam_table @ T_table_obj, T_cam_table


def table_depth(
    T_cam_table: np.ndarray, z_table: float, K: np.ndarray, size: Tuple[int, int], radius: float = 0.5
) -> np.ndarray:
    """Depth (metres, camera z) of the table plane z = ``z_table`` (table frame), limited to a
    disc of ``radius`` metres about the axis; 0 elsewhere and behind the camera."""
    w, h = size
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    pixels = np.stack([u.ravel(), v.ravel()], 1)
    rays = backproject(pixels, np.ones(len(pixels)), K).reshape(h, w, 3)  # z = 1
    R, t = T_cam_table[:3, :3], T_cam_table[:3, 3]
    normal = R[:, 2]
    point = t + R[:, 2] * z_table
    denom = rays @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        z = (point @ normal) / denom
    pts_table = (rays * z[..., None] - t) @ R  # back into the table frame
    ok = np.isfinite(z) & (z > 0) & (np.hypot(pts_table[..., 0], pts_table[..., 1]) <= radius)
    return np.where(ok, z, 0.0).astype(np.float32)


def check_background(background, size) -> Optional[np.ndarray]:
    if background is None:
        return None
    bg = np.asarray(background)
    w, h = size
    if bg.shape != (h, w, 3) or bg.dtype != np.uint8:
        raise ValueError(f"background: expected a {h}x{w}x3 uint8 RGB image (size {size}), got {bg.dtype} {bg.shape}")
    return bg


@dataclass
class TurntableFrame:
    """One composited frame and the object's mask and box in it."""

    color: np.ndarray  # full frame, composited, uint8
    depth: np.ndarray  # full frame, metres
    mask: np.ndarray
    bbox: Tuple[int, int, int, int]


def render_frames(mesh: Mesh, poses: List[Tuple[np.ndarray, np.ndarray]], K, size, background) -> List[TurntableFrame]:
    renders = render_many(mesh, np.stack([p[0] for p in poses]), K, size, crop=False, normals=False)
    z_table = float(mesh.bounds[0][2] - mesh_centre(mesh)[2])
    w, h = size
    out = []
    plane_cache: Dict[bytes, np.ndarray] = {}
    for (_T, T_cam_table), r in zip(poses, renders):
        if r.bbox[2] == 0 or r.bbox[3] == 0:
            raise ValueError("mesh: not visible from one of the requested views (check distances and K)")
        key = np.round(T_cam_table, 12).tobytes()
        if key not in plane_cache:
            plane_cache[key] = table_depth(T_cam_table, z_table, K, size)
        plane = plane_cache[key]
        m = r.mask > 0
        bg = background if background is not None else np.broadcast_to(np.array(TABLE_COLOR, np.uint8), (h, w, 3))
        color = np.where(m[..., None], r.color, bg).astype(np.uint8)
        depth = np.where(m, r.depth, plane).astype(np.float32)
        x, y, bw, bh = (int(v) for v in r.bbox)
        out.append(TurntableFrame(color, depth, r.mask, (x, y, bw, bh)))
    return out


def search_window(scenes: Sequence[TurntableFrame], size) -> Tuple[int, int, int, int]:
    x0 = min(s.bbox[0] for s in scenes) - WINDOW_MARGIN_PX
    y0 = min(s.bbox[1] for s in scenes) - WINDOW_MARGIN_PX
    x1 = max(s.bbox[0] + s.bbox[2] for s in scenes) + WINDOW_MARGIN_PX
    y1 = max(s.bbox[1] + s.bbox[3] for s in scenes) + WINDOW_MARGIN_PX
    return max(0, x0), max(0, y0), min(size[0], x1), min(size[1], y1)
