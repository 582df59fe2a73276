"""Data sets with ground truth: BOP scenes and the bundled bearing-housing frame.

Everything is converted to the library's conventions on loading: poses ``T_cam_obj`` are
4x4 in metres (BOP stores millimetres), colour is ``HxWx3 uint8`` RGB, depth ``HxW
uint16`` millimetres or ``None`` when the data set has none (LINEMOD-Occluded's sample),
``K`` is 3x3 float64. Problems with the files raise ``ValueError`` naming the file.

* :class:`BopScene` reads one scene in the BOP format
  (https://github.com/thodan/bop_toolkit/blob/master/docs/bop_datasets_format.md):
  ``scene_gt.json``, ``scene_gt_info.json`` (optional), ``scene_camera.json`` or a
  ``camera.json`` next to the scene or in a parent folder, ``rgb/``, ``depth/`` (optional),
  ``models/`` with ``models_info.json`` (read on first use).
* :class:`BearingFrame` is the one real Kinect v2 frame in
  ``posemotion/data/bearing_rgbd``. Its ground truth came from an ArUco board: the
  model reprojects onto the part in the colour image but its visible surface lies about
  37 mm in front of the measured depth (median over the visible points),
  so treat the ground-truth depth as approximate.

* :func:`synthesize_scenes` writes synthetic RGB-D scenes in the BOP format (rendered
  objects at rest on the support plane of real background frames, occluding each other,
  with Kinect-like noise) for measuring an estimator on one's own objects; the background
  frames are :class:`Background` objects (:func:`read_backgrounds`, :func:`bundled_backgrounds`).

PCD point clouds are read by ``posemotion.read_point_cloud``, not here.
"""

from __future__ import annotations

import os
from typing import Optional, Union

from .backgrounds import (
    BACKGROUNDS_DIR,
    Background,
    SupportPlane,
    bundled_backgrounds,
    find_support_plane,
    read_backgrounds,
)
from .bearing import BEARING_DIR, BearingFrame
from .bop import BopScene, read_ply_vertices
from .records import Frame, GtPose, ModelInfo
from .synthesize import synthesize_scenes

__all__ = [
    "BACKGROUNDS_DIR",
    "BEARING_DIR",
    "Background",
    "BearingFrame",
    "BopScene",
    "Frame",
    "GtPose",
    "ModelInfo",
    "SupportPlane",
    "bundled_backgrounds",
    "find_support_plane",
    "open_dataset",
    "read_backgrounds",
    "read_ply_vertices",
    "synthesize_scenes",
]

PathLike = Union[str, "os.PathLike[str]"]


def open_dataset(spec: PathLike, scene_id: Optional[int] = None) -> Union[BopScene, BearingFrame]:
    """``"bearing"`` (the bundled frame) or the path of a BOP scene or split folder."""
    if os.fspath(spec) == "bearing":
        return BearingFrame()
    return BopScene(spec, scene_id)
