"""detect_board on the bundled bearing frame against its ground truth (pose0.yml).

The frame was captured with a 5 x 7 ArUco GridBoard (DICT_6X6_100, marker 120 and separation
20 board units, 0.283 mm per unit, origin moved by (96, 136, 0) mm to the board centre);
pose0.yml is that board pose turned about its x axis. Printed: the pose difference to pose0
(with and without the frame's distortion coefficients), the reprojection error, the depth
scale the sensor implies, the fitted plane against the board pose, and the median depth
residual of the housing's rendered surface against the sensor at pose0, at the detected pose
and at the detected pose with the board's scale corrected from depth, plus the residual of the
board itself around the housing. Then the time of one detect_board call.

    python tests/benchmarks/bench_board.py
"""

import time

import numpy as np

from posemotion.calibration import Board, detect_board
from posemotion.evaluation.datasets import BearingFrame
from posemotion.evaluation.pose_errors import pose_errors
from posemotion.geometry import backproject, rotation_angle_deg
from posemotion.io import Mesh
from posemotion.render import render

BOARD = {"type": "aruco_grid", "dictionary": "6X6_100", "markers_x": 5, "markers_y": 7, "marker_length": 120,
         "separation": 20, "units": "mm", "scale": 0.283, "origin_offset": [96, 136, 0]}  # fmt: skip
T_BOARD_OBJ = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]])


def ring_residual_mm(det, frame, mesh, T_cam_obj, inner=15, outer=60):
    """Median signed (sensor - board plane of the pose) depth, mm, over board pixels in a ring
    around the housing's silhouette."""
    import cv2

    m = (render(mesh, T_cam_obj, frame.K, (640, 480)).mask > 0).astype(np.uint8)
    a = cv2.dilate(m, np.ones((2 * inner + 1,) * 2, np.uint8))
    b = cv2.dilate(m, np.ones((2 * outer + 1,) * 2, np.uint8))
    ys, xs = np.nonzero((b > 0) & (a == 0) & (frame.depth > 0))
    rays = backproject(np.stack([xs, ys], 1).astype(np.float64), np.ones(len(xs)), frame.K)
    n, t = T_cam_obj[:3, 1], T_cam_obj[:3, 3]  # the board normal is the model's y axis
    z_plane = (t @ n) / (rays @ n)
    return float(np.median(frame.depth[ys, xs] - 1000.0 * z_plane))


def main():
    frame = BearingFrame()
    board = Board.from_dict(BOARD)
    mesh = Mesh.load(frame.model_path, scale=0.001)
    gt = frame.T_cam_obj
    print(f"{'distortion':>10s} {'markers':>7s} {'rot deg':>7s} {'pos mm':>6s} {'rms px':>6s} {'scale':>6s} "
          f"{'plane deg':>9s} {'plane rms mm':>12s}")  # fmt: skip
    for name, dist in (("none", None), ("frame's", frame.dist_coeffs)):
        d = detect_board(frame.color, board, frame.K, dist, frame.depth)
        T = d.T_cam_board @ T_BOARD_OBJ
        angle = np.degrees(np.arccos(np.clip(d.plane_normal @ -d.T_cam_board[:3, 2], -1, 1)))
        print(
            f"{name:>10s} {len(d.marker_ids):7d} {rotation_angle_deg(T[:3, :3], gt[:3, :3]):7.3f} "
            f"{1000 * np.linalg.norm(T[:3, 3] - gt[:3, 3]):6.2f} {d.reprojection_error_px:6.2f} "
            f"{d.depth_scale:6.4f} {angle:9.2f} {1000 * d.plane_rms_m:12.2f}"
        )
    print()
    print(f"{'pose':>32s} {'housing residual mm':>19s} {'board ring mm':>13s} {'reproj px':>9s}")
    rows = (
        ("pose0.yml", gt),
        ("detected", d.T_cam_board @ T_BOARD_OBJ),
        ("detected, scale from depth", d.T_cam_board_metric @ T_BOARD_OBJ),
    )
    for name, T in rows:
        e = pose_errors(T, gt, mesh, frame.K, frame.depth)
        print(
            f"{name:>32s} {e.depth_residual_mm:19.1f} {ring_residual_mm(d, frame, mesh, T):13.1f} "
            f"{e.reprojection_px:9.2f}"
        )
    t = time.perf_counter()
    for _ in range(10):
        detect_board(frame.color, board, frame.K, frame.dist_coeffs, frame.depth)
    t1 = time.perf_counter()
    for _ in range(10):
        detect_board(frame.color, board, frame.K, frame.dist_coeffs)
    t2 = time.perf_counter()
    print(f"\ndetect_board: {100 * (t1 - t):.1f} ms with depth, {100 * (t2 - t1):.1f} ms without (mean of 10)")


if __name__ == "__main__":
    main()
