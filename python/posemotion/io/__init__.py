"""File input and output (C++: ``cpp/io``): images, meshes, point clouds, JSON.

Colour images are ``HxWx3 uint8`` RGB, depth images ``HxW uint16`` millimetres, meshes and
point clouds are converted to metres by the caller's ``scale``. Every reader raises
``ValueError`` naming the file and the problem.
"""

from __future__ import annotations

from .files import load_json, write_atomically
from .image import read_color, read_depth, read_opencv_yaml_matrix, write_png
from .mesh import Mesh
from .point_cloud import PointCloudData, read_point_cloud

__all__ = [
    "Mesh",
    "PointCloudData",
    "load_json",
    "read_color",
    "read_depth",
    "read_opencv_yaml_matrix",
    "read_point_cloud",
    "write_atomically",
    "write_png",
]
