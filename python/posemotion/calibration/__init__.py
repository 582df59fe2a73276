"""Calibration boards, and templates registered from real frames of an object standing on one
(report section 3.4.1: the camera pose relative to a calibration field is measured in every
frame and stored with each template set; online learning decides which frames add a set).

* :class:`Board` / :func:`load_board`: ArUco grid and ChArUco boards described in JSON.
* :func:`detect_board`: ``T_cam_board`` in an image; with depth also the board plane and the
  board's metric scale (OpenCV's aruco module: ``pip install 'posemotion[calibration]'``).
* :func:`register_frames`: template sets from a sequence via ``Detector.learn(t_low, t_high)``,
  with the mask from the depth above the board (:func:`object_mask`) or a mesh's silhouette,
  the placement from a virtual origin (:func:`virtual_origin`) or a mesh aligned once
  (:func:`align_mesh`), and the covered view hemisphere (:class:`ViewCoverage`).
* :class:`RegisteredPoseEstimator`: poses from registered sets (orientation from the set,
  position by eq. 3.26), with ICP when a mesh exists.
* :mod:`~posemotion.calibration.synthetic`: rendered board sequences;
  :func:`registration_experiment`: registered against mesh-trained templates on them.
"""

from . import synthetic
from .board import BOARD_TYPES, DICTIONARIES, Board, load_board
from .coverage import ViewCoverage, hemisphere_samples
from .detect import BoardDetection, BoardNotFoundError, detect_board
from .estimate import RegisteredPoseEstimator
from .experiment import ExperimentResult, registration_experiment
from .frames import FrameFolder
from .mask import object_mask
from .placement import align_mesh, standing_placement, virtual_origin
from .register import RegisteredFrame, Registration, register_frames

__all__ = [
    "BOARD_TYPES",
    "DICTIONARIES",
    "Board",
    "BoardDetection",
    "BoardNotFoundError",
    "ExperimentResult",
    "FrameFolder",
    "RegisteredFrame",
    "RegisteredPoseEstimator",
    "Registration",
    "ViewCoverage",
    "align_mesh",
    "detect_board",
    "hemisphere_samples",
    "load_board",
    "object_mask",
    "register_frames",
    "registration_experiment",
    "standing_placement",
    "synthetic",
    "virtual_origin",
]
