"""The object's mask in a frame without a model: depth points above the board plane inside
the platform region.

Every pixel with depth is back-projected (metres) and put into the board frame. A pixel
belongs to the object when its height above the board plane lies in
``[min_height, max_height]`` and its foot on the plane lies within ``platform_radius`` of
the board origin (the platform centre). The height is measured from the plane fitted to the
depth (``BoardDetection.plane_normal``), so a board whose printed size differs from its
description moves neither the plane nor the mask. Small specks are removed by a morphological
opening (OpenCV) and one connected part is kept: the largest of those that come within
``CENTRE_SEARCH_PX`` of the image of the platform centre, else the largest.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..geometry import backproject, rigid_inverse, transform_points, validate_intrinsics
from . import _aruco
from .board import Board
from .detect import BoardDetection

__all__ = ["object_mask"]

#: How far (pixels) from the image of the platform centre the object's part is looked for.
CENTRE_SEARCH_PX = 40


def object_mask(
    depth: np.ndarray,
    K,
    detection: BoardDetection,
    board: Board,
    *,
    min_height: float = 0.008,
    max_height: Optional[float] = None,
    opening_px: int = 2,
) -> np.ndarray:
    """HxW uint8 mask (255 = object) of ``depth`` (HxW uint16 mm) from the board ``detection``
    of the same frame (module doc). ``min_height``/``max_height`` are metres above the plane
    (default ``max_height``: four platform radii)."""
    depth = np.asarray(depth)
    if depth.dtype != np.uint16 or depth.ndim != 2:
        raise ValueError(f"depth: expected an HxW uint16 image in millimetres, got {depth.dtype} {depth.shape}")
    K = validate_intrinsics(K)
    if not (min_height >= 0):
        raise ValueError(f"min_height: expected metres >= 0, got {min_height!r}")
    top = 4.0 * board.platform_radius if max_height is None else float(max_height)
    if not (top > min_height):
        raise ValueError(f"max_height: must exceed min_height ({min_height}), got {max_height!r}")
    ys, xs = np.nonzero(depth)
    P = backproject(np.stack([xs, ys], 1).astype(np.float64), depth[ys, xs].astype(np.float64) * 1e-3, K)
    if detection.plane_normal is not None and detection.plane_d is not None:
        h = P @ detection.plane_normal + detection.plane_d
        T = detection.T_cam_board_metric
    else:
        T = detection.T_cam_board
        h = -transform_points(rigid_inverse(T), P)[:, 2]  # board z points into the board
    Q = transform_points(rigid_inverse(T), P)
    inside = (Q[:, 0] ** 2 + Q[:, 1] ** 2) <= board.platform_radius**2
    keep = inside & (h >= min_height) & (h <= top)
    mask = np.zeros(depth.shape, np.uint8)
    mask[ys[keep], xs[keep]] = 255
    cv2, _ = _aruco.cv2_aruco()
    if opening_px > 0:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * opening_px + 1, 2 * opening_px + 1))
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n <= 1:
        return mask
    return np.where(labels == _object_label(labels, stats, T, K), 255, 0).astype(np.uint8)


def _object_label(labels: np.ndarray, stats: np.ndarray, T_cam_board: np.ndarray, K: np.ndarray) -> int:
    """The largest part that comes within ``CENTRE_SEARCH_PX`` of the image of the platform
    centre (an object standing there hides that point; other things on the board lie further
    away), else the largest part."""
    area = stats[:, 4]  # column 4: cv2.CC_STAT_AREA
    c = K @ T_cam_board[:3, 3]
    if c[2] > 0:
        u, v = int(round(c[0] / c[2])), int(round(c[1] / c[2]))
        h, w = labels.shape
        r = CENTRE_SEARCH_PX
        window = labels[max(v - r, 0) : min(v + r + 1, h), max(u - r, 0) : min(u + r + 1, w)]
        near = np.unique(window[window > 0])
        if len(near):
            return int(near[np.argmax(area[near])])
    return 1 + int(np.argmax(area[1:]))
