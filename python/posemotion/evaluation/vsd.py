"""Visible Surface Discrepancy (VSD) of a pose estimate against the ground truth and a depth image.

VSD (Hodan, Michel et al., "BOP: Benchmark for 6D Object Pose Estimation", ECCV 2018), in the
variant of the BOP challenge 2019/2020 (Hodan et al., ECCV workshops 2020):

1. The model is rendered at the estimated and at the ground-truth pose (the C++ renderer,
   :func:`posemotion.render.render_many`); the rendered depths and the test depth are turned
   into *distance* images (range along each pixel's ray, as BOP does).
2. Visible surface of the ground truth: pixels where the rendered model exists and is not
   behind the test surface by more than ``delta``, or where the test depth is missing
   (``D_gt > 0 and (D_gt - D_test <= delta or D_test == 0)``; BOP 2019's visibility, which
   counts missing depth as visible so shiny objects can be scored).
3. Visible surface of the estimate: the same test, plus every pixel of the ground truth's
   visible surface that the estimate's render covers (Hodan et al., ECCVW 2016, eq. 14:
   an estimate is not rewarded for hiding behind an occluder).
4. The per-pixel cost is 0 on the intersection of the two visible surfaces where
   ``|D_est - D_gt| < tau``, and 1 elsewhere on their union; VSD is the mean cost over the
   union (1 when the union is empty). ``tau`` is a fraction of the object's diameter
   (BOP 2019+: ``|D_est - D_gt| / diameter < tau``).

VSD depends only on the rendered surfaces, so a pose that differs from the truth by a
symmetry of the object scores like the truth without any list of symmetries.

Cost: one call renders both poses (two threads) into the part of the image covered by the
projections of the model's bounding box at the two poses, so both the rasterisation and the
per-pixel work scale with the object's size in the image, not with the image.
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple, Union

import numpy as np

from ..geometry import backproject, project, validate_intrinsics
from ..io.mesh import Mesh
from ..render import render_many
from .metrics import _pose

__all__ = ["BOP_VSD_DELTA_MM", "BOP_VSD_TAUS", "distance_factors", "vsd"]

#: Misalignment tolerances of the BOP challenge, fractions of the object diameter.
BOP_VSD_TAUS = np.arange(1, 11) * 0.05

#: Visibility tolerance of the BOP challenge (millimetres; 15 for every data set but ITODD's 5).
BOP_VSD_DELTA_MM = 15.0


def distance_factors(K: np.ndarray, x0: int, y0: int, width: int, height: int) -> np.ndarray:
    """Range per unit depth, ``sqrt(x^2 + y^2 + 1)`` of each pixel's ray at depth 1, for the
    pixels ``x0..x0+width-1``, ``y0..y0+height-1``: ``distance = depth * factor``."""
    cols, rows = np.meshgrid(np.arange(x0, x0 + width, dtype=float), np.arange(y0, y0 + height, dtype=float))
    rays = backproject(np.c_[cols.ravel(), rows.ravel()], np.ones(cols.size), K)
    return np.linalg.norm(rays, axis=1).reshape(height, width)


def _window(
    mesh: Mesh, poses: np.ndarray, K: np.ndarray, size: Tuple[int, int], znear: float
) -> Optional[Tuple[int, int, int, int]]:
    """(x0, y0, width, height) of the image part holding the model at every pose: the bounding
    box of its box's projected corners, clipped to the image; the whole image when a corner
    lies before the near plane; None when the box projects outside the image."""
    width, height = size
    lo, hi = mesh.bounds
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    uv = []
    for T in poses:
        z = corners @ T[2, :3] + T[2, 3]
        if np.any(z <= znear):
            return 0, 0, width, height
        uv.append(project(corners, T, K))
    pts = np.concatenate(uv)
    x0 = max(0, int(np.floor(pts[:, 0].min())))
    y0 = max(0, int(np.floor(pts[:, 1].min())))
    x1 = min(width, int(np.ceil(pts[:, 0].max())) + 1)
    y1 = min(height, int(np.ceil(pts[:, 1].max())) + 1)
    if x1 <= x0 or y1 <= y0:
        return None
    return x0, y0, x1 - x0, y1 - y0


def vsd(
    T_est,
    T_gt,
    mesh: Mesh,
    K,
    depth_mm: np.ndarray,
    diameter: float,
    taus: Union[Sequence[float], np.ndarray] = BOP_VSD_TAUS,
    delta_mm: float = BOP_VSD_DELTA_MM,
    znear: float = 0.01,
) -> np.ndarray:
    """VSD of ``T_est`` against ``T_gt`` (4x4, metres) for each tolerance of ``taus``
    (fractions of ``diameter``, metres), in [0, 1] (see the module doc).

    ``mesh`` is the object model in metres, ``K`` the 3x3 camera matrix of the test image,
    ``depth_mm`` its HxW depth in millimetres (0 = no measurement) and ``delta_mm`` the
    visibility tolerance. Returns an array of ``len(taus)`` errors.
    """
    T_est = _pose(T_est, "T_est")
    T_gt = _pose(T_gt, "T_gt")
    K = validate_intrinsics(K)
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh: expected a posemotion.Mesh, got {type(mesh).__name__}")
    depth = np.asarray(depth_mm)
    if depth.ndim != 2 or depth.dtype.kind not in "fiu" or depth.size == 0:
        raise ValueError(f"depth_mm: expected an HxW depth image, got {depth.dtype} {depth.shape}")
    d = float(diameter)
    if not (np.isfinite(d) and d > 0):
        raise ValueError(f"diameter: expected a positive finite number (metres), got {diameter}")
    t = np.atleast_1d(np.asarray(taus, dtype=float))
    if t.ndim != 1 or t.size == 0 or np.any(~np.isfinite(t)) or np.any(t <= 0):
        raise ValueError(f"taus: expected positive fractions of the diameter, got {t.tolist()}")
    if not (np.isfinite(delta_mm) and delta_mm >= 0):
        raise ValueError(f"delta_mm: expected a non-negative tolerance, got {delta_mm}")

    height, width = depth.shape
    poses = np.stack([T_est, T_gt])
    window = _window(mesh, poses, K, (width, height), znear)
    if window is None:
        return np.ones(t.size)
    x0, y0, w, h = window
    K_window = K.copy()
    K_window[0, 2] -= x0
    K_window[1, 2] -= y0
    est, gt = render_many(
        mesh, poses, K_window, (w, h), znear=znear, crop=False, shade=False, normals=False, color=False
    )
    factor = distance_factors(K, x0, y0, w, h)
    dist_est = est.depth.astype(np.float64) * 1e3 * factor  # millimetres
    dist_gt = gt.depth.astype(np.float64) * 1e3 * factor
    test = depth[y0 : y0 + h, x0 : x0 + w].astype(np.float64)
    dist_test = test * factor
    missing = test == 0

    visib_gt = (dist_gt > 0) & ((dist_gt - dist_test <= delta_mm) | missing)
    visib_est = (dist_est > 0) & ((dist_est - dist_test <= delta_mm) | missing | visib_gt)
    inter = visib_gt & visib_est
    union_count = int(np.count_nonzero(visib_gt | visib_est))
    if union_count == 0:
        return np.ones(t.size)
    outside = union_count - int(np.count_nonzero(inter))
    rel = np.abs(dist_est[inter] - dist_gt[inter]) / (1e3 * d)
    misaligned = (rel[None, :] >= t[:, None]).sum(axis=1)
    return (misaligned + outside) / float(union_count)
