"""The pose of a calibration board in one image, and with depth its plane and metric scale.

:func:`detect_board` finds the board's markers with OpenCV's aruco module, takes the
correspondences of their corners (grid boards) or of the interpolated chessboard corners
(ChArUco), and solves the planar PnP problem (IPPE, then Levenberg-Marquardt on the
reprojection error; the pose of a plane from a homography as in the report's reference
[12]).

With a depth image, the pixels inside the detected markers are back-projected and a plane
is fitted to them (RANSAC + least squares, :func:`posemotion.pose.support_plane.fit_plane`).
The board pose implies a depth for every one of those pixels (the ray met by the board
plane). A board printed ``s`` times the size of its description yields, through PnP with
the described size, a translation ``s`` times too short and the same rotation, so the
sensor's depth is ``s`` times the implied one: ``depth_scale`` is the median of that ratio,
and ``T_cam_board_metric`` is the pose with the translation multiplied by it.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from .._util import subsample_evenly
from ..geometry import validate_intrinsics
from ..pose.support_plane import fit_plane
from . import _aruco
from .board import Board

__all__ = ["BoardDetection", "BoardNotFoundError", "detect_board"]

log = logging.getLogger(__name__)

#: Fewest depth pixels inside the markers for the plane and the scale.
MIN_DEPTH_PIXELS = 50
#: Points of the RANSAC plane fit at most (the scale uses every inlier).
MAX_PLANE_POINTS = 4000
#: Inlier distance of the plane fit (metres): a few sigma of a Kinect at 1-2 m.
PLANE_THRESHOLD_M = 0.01
#: A depth scale further than this from 1 is logged as a warning.
SCALE_WARNING = 0.01


class BoardNotFoundError(ValueError):
    """The board (or too little of it) is not visible in the image."""


@dataclass
class BoardDetection:
    """What :func:`detect_board` measured. Poses map board-frame points (metres) into the
    camera frame; the plane is n . x + d = 0 in the camera frame (n towards the camera)."""

    T_cam_board: np.ndarray  # (4, 4), with the board's described size
    marker_ids: np.ndarray  # ids of the markers used
    image_points: np.ndarray  # (N, 2) pixels of the corners used
    object_points: np.ndarray  # (N, 3) board frame, metres
    reprojection_error_px: float  # RMS over the corners
    plane_normal: Optional[np.ndarray] = None  # (3,) fitted to the depth inside the markers
    plane_d: Optional[float] = None  # metres
    plane_rms_m: Optional[float] = None  # RMS distance of the plane's inliers
    depth_scale: Optional[float] = None  # sensor depth / depth implied by T_cam_board (median)
    depth_pixels: int = 0  # pixels behind the plane and the scale
    extra: dict = field(default_factory=dict)

    @property
    def T_cam_board_metric(self) -> np.ndarray:
        """``T_cam_board`` with the translation scaled by ``depth_scale`` (the pose of the
        board as printed); equal to ``T_cam_board`` without depth."""
        T = self.T_cam_board.copy()
        if self.depth_scale is not None:
            T[:3, 3] *= self.depth_scale
        return T

    @property
    def board_scale_error(self) -> Optional[float]:
        """``depth_scale - 1``: how much larger (positive) the printed board is than described."""
        return None if self.depth_scale is None else self.depth_scale - 1.0


def _gray(color: np.ndarray) -> np.ndarray:
    c = np.asarray(color)
    if c.dtype != np.uint8 or not (c.ndim == 2 or (c.ndim == 3 and c.shape[2] == 3)):
        raise ValueError(f"color: expected an HxW or HxWx3 uint8 image, got {c.dtype} {c.shape}")
    if c.ndim == 2:
        return np.ascontiguousarray(c)
    cv2, _ = _aruco.cv2_aruco()
    return cv2.cvtColor(np.ascontiguousarray(c), cv2.COLOR_RGB2GRAY)


def _dist(dist) -> np.ndarray:
    if dist is None:
        return np.zeros(5)
    d = np.asarray(dist, dtype=np.float64).ravel()
    if d.size not in (4, 5, 8, 12, 14) or not np.all(np.isfinite(d)):
        raise ValueError(f"dist: expected 4, 5, 8, 12 or 14 finite distortion coefficients, got {d.size}")
    return d


def _correspondences(gray, board: Board, K, dist) -> Tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    corners, ids = _aruco.detect_markers(gray, board.dictionary)
    if ids is None:
        raise BoardNotFoundError(f"color: no marker of dictionary {board.dictionary} is visible")
    if board.type == "aruco_grid":
        board_ids, board_corners = board.marker_corners()
        index = {int(i): k for k, i in enumerate(board_ids)}
        keep = [k for k, i in enumerate(ids) if int(i) in index]
        if not keep:
            raise BoardNotFoundError(f"color: {len(ids)} markers seen, none of them belongs to the board")
        obj = np.concatenate([board_corners[index[int(ids[k])]] for k in keep])
        img = np.concatenate([np.asarray(corners[k], np.float64).reshape(4, 2) for k in keep])
        return obj, img, ids[keep], [corners[k] for k in keep]
    cvb = board.cv_board()
    ch_img, ch_ids = _aruco.interpolate_charuco(gray, cvb, corners, ids, K, dist)
    if len(ch_ids) < 4:
        raise BoardNotFoundError(f"color: only {len(ch_ids)} ChArUco corners found (4 needed)")
    chess = _aruco.chessboard_corners(cvb)
    obj = chess[ch_ids] - np.asarray(board.origin_offset)
    return obj, ch_img, ids, corners


def _solve(obj, img, K, dist) -> Tuple[np.ndarray, float]:
    cv2, _ = _aruco.cv2_aruco()
    ok, rvec, tvec = cv2.solvePnP(obj, img, K, dist, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise BoardNotFoundError("color: the board's pose could not be solved from its corners")
    rvec, tvec = cv2.solvePnPRefineLM(obj, img, K, dist, rvec, tvec)
    proj, _ = cv2.projectPoints(obj, rvec, tvec, K, dist)
    rms = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img) ** 2, axis=1))))
    T = np.eye(4)
    T[:3, :3] = cv2.Rodrigues(rvec)[0]
    T[:3, 3] = tvec.ravel()
    return T, rms


def _marker_pixels(shape, corners: list) -> Tuple[np.ndarray, np.ndarray]:
    cv2, _ = _aruco.cv2_aruco()
    mask = np.zeros(shape, np.uint8)
    for c in corners:
        cv2.fillConvexPoly(mask, np.round(np.asarray(c).reshape(4, 2)).astype(np.int32), 1)
    ys, xs = np.nonzero(mask)
    return ys, xs


def _rays(xs: np.ndarray, ys: np.ndarray, K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Undistorted viewing rays (N, 3) with z = 1 of pixels (xs, ys)."""
    cv2, _ = _aruco.cv2_aruco()
    px = np.stack([xs, ys], 1).astype(np.float64).reshape(-1, 1, 2)
    xy = cv2.undistortPoints(px, K, dist).reshape(-1, 2)
    return np.concatenate([xy, np.ones((len(xy), 1))], 1)


def _depth_checks(det: BoardDetection, depth: np.ndarray, K: np.ndarray, dist: np.ndarray, corners: list) -> None:
    ys, xs = _marker_pixels(depth.shape, corners)
    z = depth[ys, xs].astype(np.float64) * 1e-3
    ok = z > 0
    rays = _rays(xs[ok], ys[ok], K, dist)
    P = rays * z[ok, None]
    if len(P) < MIN_DEPTH_PIXELS:
        log.warning("detect_board: only %d depth pixels inside the markers; no plane or scale", len(P))
        return
    fit = fit_plane(subsample_evenly(P, MAX_PLANE_POINTS), threshold=PLANE_THRESHOLD_M)
    if fit is None:
        log.warning("detect_board: no plane fits the depth inside the markers")
        return
    n, d, _ = fit
    inl = np.abs(P @ n + d) <= PLANE_THRESHOLD_M
    det.plane_normal, det.plane_d = n, float(d)
    det.plane_rms_m = float(np.sqrt(np.mean((P[inl] @ n + d) ** 2)))
    # The depth the board pose implies along each ray: t . m / (r . m), m the board normal.
    m = det.T_cam_board[:3, 2]
    t = det.T_cam_board[:3, 3]
    z_implied = float(t @ m) / (rays[inl] @ m)
    ratio = P[inl][:, 2] / z_implied
    det.depth_scale = float(np.median(ratio))
    det.depth_pixels = int(inl.sum())
    if abs(det.depth_scale - 1.0) > SCALE_WARNING:
        log.warning(
            "detect_board: the depth puts the board %.1f %% %s than its description says (depth scale %.4f)",
            100.0 * abs(det.depth_scale - 1.0),
            "larger" if det.depth_scale > 1.0 else "smaller",
            det.depth_scale,
        )


def detect_board(color: np.ndarray, board: Board, K, dist=None, depth: Optional[np.ndarray] = None) -> BoardDetection:
    """The board's pose ``T_cam_board`` in an image (module doc).

    ``color``: HxWx3 RGB or HxW grey uint8; ``board``: a :class:`Board`; ``K``: 3x3 camera
    matrix; ``dist``: OpenCV distortion coefficients (k1 k2 p1 p2 [k3 ...]) or None;
    ``depth``: optional HxW uint16 millimetres registered to ``color``, which adds the
    fitted plane and ``depth_scale``. Raises :class:`BoardNotFoundError` (a ValueError)
    when no marker of the board is found."""
    if not isinstance(board, Board):
        raise TypeError(f"board: expected a posemotion.calibration.Board, got {type(board).__name__}")
    K = validate_intrinsics(K)
    dist = _dist(dist)
    gray = _gray(color)
    if depth is not None:
        depth = np.asarray(depth)
        if depth.dtype != np.uint16 or depth.shape != gray.shape:
            raise ValueError(
                f"depth: expected an HxW uint16 image of size {gray.shape}, got {depth.dtype} {depth.shape}"
            )
    obj, img, ids, corners = _correspondences(gray, board, K, dist)
    T, rms = _solve(obj, img, K, dist)
    det = BoardDetection(T, np.asarray(ids), img, obj, rms)
    if depth is not None:
        _depth_checks(det, depth, K, dist, corners)
    log.debug("detect_board: %d markers, %d corners, RMS %.2f px", len(ids), len(img), rms)
    return det
