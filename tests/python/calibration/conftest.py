"""Shared fixtures of the calibration tests: a small synthetic board scene (cv2.aruco needed)."""

from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[2] / "data"
K_LINEMOD = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
#: The board of the rendered scenes: 5 x 7 markers of 40 mm, 10 mm apart, origin at the centre.
SCENE_BOARD = {
    "type": "aruco_grid",
    "dictionary": "6X6_100",
    "markers_x": 5,
    "markers_y": 7,
    "marker_length": 40,
    "separation": 10,
    "units": "mm",
    "origin_offset": "center",
    "platform_radius": 70,
}


@pytest.fixture(scope="session")
def aruco():
    """cv2.aruco, or skip (opencv-contrib-python is in the test extra)."""
    cv2 = pytest.importorskip("cv2", reason="cv2 not installed (opencv-contrib-python, in the test extra)")
    if not hasattr(cv2, "aruco"):
        pytest.skip("cv2 has no aruco module (opencv-contrib-python, in the test extra)")
    return cv2.aruco


@pytest.fixture(scope="session")
def scene_board():
    from posemotion.calibration import Board

    return Board.from_dict(SCENE_BOARD)


@pytest.fixture(scope="session")
def cat_mesh():
    from posemotion.io import Mesh

    return Mesh.load(DATA / "lmo_sample" / "models" / "obj_000006.ply", scale=0.001)
