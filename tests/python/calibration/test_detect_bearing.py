"""detect_board on the bundled bearing frame, whose ground truth came from the same board.

pose0.yml is the board pose with the origin at the board centre, turned so that the model's
y axis (the housing's axis) stands on the board: T_cam_obj = T_cam_board @ Rx(-90 deg).
"""

import logging

import numpy as np
import pytest

from posemotion.calibration import Board, detect_board
from posemotion.evaluation.datasets import BearingFrame
from posemotion.evaluation.pose_errors import pose_errors
from posemotion.geometry import rotation_angle_deg
from posemotion.io import Mesh

BEARING_BOARD = {
    "type": "aruco_grid",
    "dictionary": "6X6_100",
    "markers_x": 5,
    "markers_y": 7,
    "marker_length": 120,
    "separation": 20,
    "units": "mm",
    "scale": 0.283,
    "origin_offset": [96, 136, 0],
}
#: T_board_obj of pose0.yml: the board frame turned by +90 degrees about x is the model frame.
T_BOARD_OBJ = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]])


@pytest.fixture(scope="module")
def bearing():
    return BearingFrame()


@pytest.fixture(scope="module")
def detection(aruco, bearing):
    return detect_board(bearing.color, Board.from_dict(BEARING_BOARD), bearing.K, bearing.dist_coeffs, bearing.depth)


def test_reproduces_the_ground_truth_board_pose(detection, bearing):
    T = detection.T_cam_board @ T_BOARD_OBJ
    assert rotation_angle_deg(T[:3, :3], bearing.T_cam_obj[:3, :3]) < 0.5
    assert np.linalg.norm(T[:3, 3] - bearing.T_cam_obj[:3, 3]) < 0.002
    assert len(detection.marker_ids) >= 10 and detection.reprojection_error_px < 2.0


def test_plane_agrees_with_the_board_pose(detection):
    # The fitted plane's normal (towards the camera) is the board's -z.
    cos = float(detection.plane_normal @ -detection.T_cam_board[:3, 2])
    assert np.degrees(np.arccos(min(cos, 1.0))) < 3.0
    assert detection.plane_rms_m < 0.004 and detection.depth_pixels > 1000


def test_depth_scale_reports_the_discrepancy(aruco, bearing, caplog):
    with caplog.at_level(logging.WARNING, logger="posemotion.calibration"):
        det = detect_board(bearing.color, Board.from_dict(BEARING_BOARD), bearing.K, bearing.dist_coeffs, bearing.depth)
    # The sensor's depth at the markers is about 5 % larger than the board pose implies.
    assert 1.03 < det.depth_scale < 1.07
    assert det.board_scale_error == pytest.approx(det.depth_scale - 1.0)
    assert any("larger than its description" in r.message for r in caplog.records)
    no_depth = detect_board(bearing.color, Board.from_dict(BEARING_BOARD), bearing.K, bearing.dist_coeffs)
    assert no_depth.depth_scale is None and np.array_equal(no_depth.T_cam_board_metric, no_depth.T_cam_board)


def test_scale_corrected_ground_truth_meets_the_sensor_depth(detection, bearing):
    mesh = Mesh.load(bearing.model_path, scale=0.001)
    nominal = pose_errors(detection.T_cam_board @ T_BOARD_OBJ, bearing.T_cam_obj, mesh, bearing.K, bearing.depth)
    metric = pose_errors(detection.T_cam_board_metric @ T_BOARD_OBJ, bearing.T_cam_obj, mesh, bearing.K, bearing.depth)
    assert nominal.depth_residual_mm > 35.0  # the known offset of pose0.yml
    assert metric.depth_residual_mm < 0.5 * nominal.depth_residual_mm
