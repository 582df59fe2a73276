"""detect_board on images with a known board pose: a fronto-parallel print, a rendered scene
with a board printed larger than described, and bad input."""

import numpy as np
import pytest

from conftest import K_LINEMOD, SCENE_BOARD
from posemotion.calibration import Board, BoardNotFoundError, detect_board
from posemotion.calibration.synthetic import BoardScene, orbit_poses
from posemotion.geometry import rotation_angle_deg

CHARUCO = {"type": "charuco", "dictionary": "4X4_50", "markers_x": 6, "markers_y": 5, "marker_length": 22,
           "square_length": 30, "units": "mm", "origin_offset": "center"}  # fmt: skip


def _fronto_parallel(board: Board, ppm=2000.0, margin=0.02, z=0.5):
    """The printed board seen straight on from ``z`` metres: image, K and the true T_cam_board."""
    img = board.image(ppm, margin)
    f = ppm * z
    K = np.array([[f, 0.0, ppm * margin - 0.5], [0.0, f, ppm * margin - 0.5], [0.0, 0.0, 1.0]])
    T = np.eye(4)
    T[:3, 3] = [board.origin_offset[0], board.origin_offset[1], z]
    return img, K, T


@pytest.mark.parametrize(
    "desc", [SCENE_BOARD, {**SCENE_BOARD, "first_id": 40}, CHARUCO], ids=["aruco_grid", "first_id", "charuco"]
)
def test_fronto_parallel_pose(aruco, desc):
    board = Board.from_dict(desc)
    img, K, T_true = _fronto_parallel(board)
    det = detect_board(img, board, K)
    assert rotation_angle_deg(det.T_cam_board[:3, :3], T_true[:3, :3]) < 0.2
    assert np.linalg.norm(det.T_cam_board[:3, 3] - T_true[:3, 3]) < 0.001
    assert det.reprojection_error_px < 0.5 and len(det.image_points) >= 4
    rgb = np.repeat(img[:, :, None], 3, axis=2)
    assert np.allclose(detect_board(rgb, board, K).T_cam_board, det.T_cam_board)


def test_a_board_printed_larger_is_measured_by_the_depth(aruco, cat_mesh):
    printed = Board.from_dict({**SCENE_BOARD, "scale": 1.1})
    described = Board.from_dict(SCENE_BOARD)
    scene = BoardScene(cat_mesh, printed, K_LINEMOD, seed=2)
    T_cam_vo = orbit_poses(1, elevation_deg=(50.0, 50.0), seed=2)[0]
    f = scene.frame(T_cam_vo)
    det = detect_board(f.color, described, K_LINEMOD, depth=f.depth)
    assert det.depth_scale == pytest.approx(1.1, abs=0.01)
    T_true = scene.T_cam_board(T_cam_vo)
    assert np.linalg.norm(det.T_cam_board_metric[:3, 3] - T_true[:3, 3]) < 0.005
    assert np.linalg.norm(det.T_cam_board[:3, 3] - T_true[:3, 3]) > 0.04  # 10 % short of 0.6 m
    assert rotation_angle_deg(det.T_cam_board[:3, :3], T_true[:3, :3]) < 0.5
    # The plane is fitted to the depth: the board's normal, at the true distance.
    assert abs(det.plane_normal @ T_true[:3, 3] + det.plane_d) < 0.003


def test_board_not_visible(aruco, scene_board):
    with pytest.raises(BoardNotFoundError, match="no marker of dictionary 6X6_100"):
        detect_board(np.full((480, 640, 3), 128, np.uint8), scene_board, K_LINEMOD)
    img, K, _ = _fronto_parallel(scene_board)
    other = Board.from_dict({**SCENE_BOARD, "dictionary": "4X4_50"})
    with pytest.raises(BoardNotFoundError):
        detect_board(img, other, K)


def test_bad_input(aruco, scene_board):
    img, K, _ = _fronto_parallel(scene_board)
    with pytest.raises(ValueError, match="color"):
        detect_board(img.astype(np.float32), scene_board, K)
    with pytest.raises(ValueError, match="depth"):
        detect_board(img, scene_board, K, depth=np.zeros((4, 4), np.uint16))
    with pytest.raises(ValueError, match="dist"):
        detect_board(img, scene_board, K, dist=[0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="K"):
        detect_board(img, scene_board, np.eye(2))
    with pytest.raises(TypeError, match="board"):
        detect_board(img, SCENE_BOARD, K)
