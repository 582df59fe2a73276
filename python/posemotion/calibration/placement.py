"""Where the object stands on the board: the placement ``T_board_obj``.

* :func:`virtual_origin`: no model; the object frame is the platform centre (the board
  origin) with z out of the board, as the report proposes for the position (section 3.4.4).
* :func:`standing_placement`: a mesh centred over the origin with its lowest point on the board.
* :func:`align_mesh`: a mesh aligned once to the depth points above the platform (ICP from the
  standing placement turned about the board normal in steps, the best fit kept).
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import backproject, rigid_inverse, validate_intrinsics
from ..icp import icp
from ..io.mesh import Mesh

__all__ = ["align_mesh", "standing_placement", "virtual_origin"]

#: Start angles about the board normal tried by :func:`align_mesh`, and the ICP settings.
ALIGN_YAWS = 8
ALIGN_POINTS = 1000
ALIGN_MAX_DISTANCE_M = 0.02


def virtual_origin() -> np.ndarray:
    """T_board_obj of the virtual origin: the board origin with z out of the board (up) and
    x along the board's x (the board frame turned by 180 degrees about its x axis)."""
    return np.diag([1.0, -1.0, -1.0, 1.0])


def standing_placement(mesh: Mesh) -> np.ndarray:
    """T_vo_model: ``mesh`` (model z up) centred over the virtual origin in x and y, its
    lowest point on the board."""
    lo, hi = mesh.bounds
    T = np.eye(4)
    T[:3, 3] = [-0.5 * (lo[0] + hi[0]), -0.5 * (lo[1] + hi[1]), -lo[2]]
    return T


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def align_mesh(mesh: Mesh, T_cam_board: np.ndarray, depth: np.ndarray, mask: np.ndarray, K) -> np.ndarray:
    """T_board_obj of ``mesh`` (metres) from one frame: its depth (HxW uint16 mm), the object
    mask in it and the board pose. Raises ValueError when the mask has too few depth points."""
    K = validate_intrinsics(K)
    ys, xs = np.nonzero((np.asarray(mask) > 0) & (np.asarray(depth) > 0))
    if len(xs) < 100:
        raise ValueError(f"mask: {len(xs)} pixels with depth, too few to align the mesh (100 needed)")
    pick = np.linspace(0, len(xs) - 1, min(len(xs), ALIGN_POINTS)).astype(int)
    P = backproject(np.stack([xs[pick], ys[pick]], 1).astype(np.float64), depth[ys[pick], xs[pick]] * 1e-3, K)
    model = mesh.sample_points(ALIGN_POINTS)
    standing = standing_placement(mesh)
    best, best_rmse = None, math.inf
    for k in range(ALIGN_YAWS):
        T_cam_model = T_cam_board @ virtual_origin() @ _rot_z(2.0 * math.pi * k / ALIGN_YAWS) @ standing
        res = icp(P, model, rigid_inverse(T_cam_model), method="point_to_point", max_distance=ALIGN_MAX_DISTANCE_M)
        if res.fitness > 0.8 and res.rmse < best_rmse:
            best, best_rmse = rigid_inverse(res.T_target_source), res.rmse
    if best is None:
        raise ValueError(
            "mesh: no alignment to the depth above the platform fits (ICP fitness <= 0.8 from every start)"
        )
    return rigid_inverse(T_cam_board) @ best
