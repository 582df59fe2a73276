"""The bundled bearing-housing RGB-D frame as a one-frame data set."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Union

import numpy as np

from ...geometry import validate_pose
from ...io import Mesh, read_color, read_depth, read_opencv_yaml_matrix
from .bop import MM, read_ply_vertices
from .records import Frame, GtPose, ModelInfo

__all__ = ["BEARING_DIR", "BearingFrame"]

PathLike = Union[str, "os.PathLike[str]"]

BEARING_DIR = Path(__file__).resolve().parents[2] / "data" / "bearing_rgbd"


class BearingFrame:
    """The bundled bearing-housing RGB-D frame (a one-frame data set, object id 1).

    Attributes: ``color`` (RGB), ``depth`` (uint16 mm), ``K`` (from linemod_settings.yml:
    fx 1044.87, fy 1045.69141, cx 320, cy 240), ``dist_coeffs`` (k1 k2 p1 p2 k3),
    ``T_cam_obj`` (pose0.yml, metres), ``model_path`` (lagergehaeuse.ply, millimetres).
    The ground truth's depth is about 37 mm off the sensor's (ArUco board; see module doc).
    """

    obj_id = 1
    image_id = 0

    def __init__(self, path: Optional[PathLike] = None):
        d = Path(path) if path is not None else BEARING_DIR
        if not d.is_dir():
            raise ValueError(f"path: {d} is not a folder")
        self.path = d
        settings = d / "linemod_settings.yml"
        read = read_opencv_yaml_matrix
        fx, fy, cx, cy = (float(read(settings, f"camera {k}")[0, 0]) for k in ("fx", "fy", "cx", "cy"))
        self.K = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
        self.dist_coeffs = read(settings, "distortion parameters").ravel()
        self.color = read_color(d / "img0.png")
        self.depth = read_depth(d / "depth0.png")
        if self.depth.shape != self.color.shape[:2]:
            raise ValueError(f"{d}: depth {self.depth.shape} and colour {self.color.shape[:2]} sizes differ")
        R = read(d / "pose0.yml", "rotMat")
        p = read(d / "pose0.yml", "position")
        if R.shape != (3, 3) or p.size != 3:
            raise ValueError(f"{d / 'pose0.yml'}: expected a 3x3 rotMat and a 3-element position")
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = p.ravel() * MM
        self.T_cam_obj = validate_pose(T, f"{d / 'pose0.yml'}")
        self.model_path = d / "lagergehaeuse.ply"
        if not self.model_path.is_file():
            raise ValueError(f"{self.model_path}: no such file")
        self._points: Optional[np.ndarray] = None

    @property
    def frame(self) -> Frame:
        return Frame(self.image_id, self.color, self.depth, self.K, [GtPose(self.obj_id, self.T_cam_obj)])

    def __len__(self) -> int:
        return 1

    def __iter__(self) -> Iterator[Frame]:
        yield self.frame

    def __getitem__(self, index: int) -> Frame:
        if index not in (0, -1):
            raise IndexError(f"index {index} out of range for 1 frame")
        return self.frame

    @property
    def objects(self) -> List[int]:
        return [self.obj_id]

    def model_points(self, obj_id: int = 1) -> np.ndarray:
        """The model's vertices in metres."""
        if obj_id != self.obj_id:
            raise ValueError(f"obj_id: the bearing frame has only object {self.obj_id}")
        if self._points is None:
            self._points = read_ply_vertices(self.model_path) * MM
        return self._points

    @property
    def models_info(self) -> Dict[int, ModelInfo]:
        """Diameter (the mesh's exact vertex diameter) and symmetry of the housing.

        `lagergehaeuse.yml` declares the part rotationally symmetric; the CAD model is a body
        of revolution about its y axis through the origin (x and z both span +-27 mm), so
        the continuous symmetry is that axis (BOP's ``symmetries_continuous`` form): ADD-S,
        MSSD and MSPD then ignore a spin about it, as they must.
        """
        X = self.model_points()
        lo = X.min(axis=0)
        diameter = Mesh.load(self.model_path, scale=MM).diameter
        axis = (np.array([0.0, 1.0, 0.0]), np.zeros(3))
        return {self.obj_id: ModelInfo(self.obj_id, diameter, lo, X.max(axis=0) - lo, symmetries_continuous=[axis])}
