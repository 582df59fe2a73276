"""Point-cloud files (PLY, PCD, XYZ) read in C++ (``cpp/io``)."""

from __future__ import annotations

from .._core import PointCloudData, read_point_cloud

__all__ = ["PointCloudData", "read_point_cloud"]
