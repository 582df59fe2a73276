"""OpenCV's aruco module (``cv2.aruco``, from opencv-contrib-python), imported on first use.

Two API generations are handled here and nowhere else: OpenCV 4.7 and later (classes:
``ArucoDetector``, ``GridBoard(size, ...)``, ``CharucoDetector``, ``Board.generateImage``)
and 4.6 and earlier (free functions: ``detectMarkers``, ``GridBoard_create``,
``interpolateCornersCharuco``, ``drawPlanarBoard``).
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

__all__ = [
    "board_image",
    "chessboard_corners",
    "cv2_aruco",
    "detect_markers",
    "dictionary",
    "interpolate_charuco",
    "make_cv_board",
]

INSTALL_HINT = "pip install 'posemotion[calibration]' (or: pip install opencv-contrib-python)"


def cv2_aruco():
    """``(cv2, cv2.aruco)``; ImportError naming the package to install when either is missing."""
    try:
        import cv2
    except ImportError as exc:
        raise ImportError(f"posemotion.calibration needs OpenCV with the aruco module: {INSTALL_HINT}") from exc
    aruco = getattr(cv2, "aruco", None)
    if aruco is None:
        raise ImportError(
            f"posemotion.calibration: cv2 {cv2.__version__} has no aruco module (opencv-python without "
            f"contrib?): {INSTALL_HINT}"
        )
    return cv2, aruco


def _new_api(aruco) -> bool:
    return hasattr(aruco, "ArucoDetector")


def dictionary(name: str):
    """The predefined dictionary ``DICT_<name>`` (``name`` like ``"6X6_100"``)."""
    _, aruco = cv2_aruco()
    code = getattr(aruco, f"DICT_{name}")
    if _new_api(aruco):
        return aruco.getPredefinedDictionary(code)
    return aruco.Dictionary_get(code)


def make_cv_board(kind: str, dict_name: str, nx: int, ny: int, marker_m: float, second_m: float, first_id: int = 0):
    """The OpenCV board object: a GridBoard (``second_m`` = separation, markers from
    ``first_id`` on) or a CharucoBoard (``second_m`` = square length), lengths in metres."""
    _, aruco = cv2_aruco()
    d = dictionary(dict_name)
    if kind == "aruco_grid":
        if _new_api(aruco):
            return aruco.GridBoard((nx, ny), marker_m, second_m, d, np.arange(first_id, first_id + nx * ny))
        return aruco.GridBoard_create(nx, ny, marker_m, second_m, d, first_id)
    if _new_api(aruco):
        return aruco.CharucoBoard((nx, ny), second_m, marker_m, d)
    return aruco.CharucoBoard_create(nx, ny, second_m, marker_m, d)


def board_image(cv_board, size_px: Tuple[int, int], margin_px: int) -> np.ndarray:
    """The printable board as an 8-bit grey image of ``size_px`` (width, height)."""
    _, aruco = cv2_aruco()
    if hasattr(cv_board, "generateImage"):
        return cv_board.generateImage(tuple(size_px), marginSize=margin_px, borderBits=1)
    return aruco.drawPlanarBoard(cv_board, tuple(size_px), marginSize=margin_px, borderBits=1)


def detect_markers(gray: np.ndarray, dict_name: str) -> Tuple[list, Optional[np.ndarray]]:
    """(corners: list of (1, 4, 2) float32 arrays, ids: (N,) int or None) of the markers of
    ``DICT_<dict_name>`` in an 8-bit grey image, corners refined to sub-pixel accuracy."""
    _, aruco = cv2_aruco()
    d = dictionary(dict_name)
    if _new_api(aruco):
        params = aruco.DetectorParameters()
        params.cornerRefinementMethod = aruco.CORNER_REFINE_SUBPIX
        corners, ids, _ = aruco.ArucoDetector(d, params).detectMarkers(gray)
    else:
        params = aruco.DetectorParameters_create()
        params.cornerRefinementMethod = aruco.CORNER_REFINE_SUBPIX
        corners, ids, _ = aruco.detectMarkers(gray, d, parameters=params)
    if ids is None or len(ids) == 0:
        return [], None
    return list(corners), np.asarray(ids).reshape(-1).astype(int)


def chessboard_corners(cv_board) -> np.ndarray:
    """(N, 3) chessboard corners of a CharucoBoard in OpenCV's board frame (metres)."""
    get = getattr(cv_board, "getChessboardCorners", None)
    corners = get() if get is not None else cv_board.chessboardCorners
    return np.asarray(corners, np.float64).reshape(-1, 3)


def interpolate_charuco(gray: np.ndarray, cv_board: Any, corners: list, ids: np.ndarray, K, dist):
    """(chessboard corners (N, 2) float, their ids (N,) int) of a ChArUco board."""
    _, aruco = cv2_aruco()
    if _new_api(aruco):
        det = aruco.CharucoDetector(cv_board)
        ch_corners, ch_ids, _, _ = det.detectBoard(gray)
    else:
        _, ch_corners, ch_ids = aruco.interpolateCornersCharuco(
            corners, ids.reshape(-1, 1), gray, cv_board, cameraMatrix=K, distCoeffs=dist
        )
    if ch_ids is None or len(ch_ids) == 0:
        return np.zeros((0, 2)), np.zeros(0, int)
    return np.asarray(ch_corners, np.float64).reshape(-1, 2), np.asarray(ch_ids).reshape(-1).astype(int)
