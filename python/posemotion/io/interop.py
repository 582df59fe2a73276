"""Point clouds and meshes from the libraries users already have: Open3D and trimesh.

Neither library is a dependency. Objects are recognised by the module their type comes
from, so nothing is imported until a conversion is asked for, and a conversion *to* a
library that is missing raises ``ImportError`` saying what to install.

- Open3D: ``open3d.geometry.PointCloud`` (legacy) and ``open3d.t.geometry.PointCloud``
  (tensor) give their points and, when present, their normals.
- trimesh: ``trimesh.Trimesh`` (vertices, faces, vertex normals, vertex colours) and
  ``trimesh.PointCloud`` (vertices).

Units are not converted: posemotion works in metres, so a cloud or mesh in millimetres is
scaled by the caller (``Mesh.from_trimesh(tm, scale=0.001)``).
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

__all__ = ["cloud_points_and_normals", "is_open3d_cloud", "points_of", "require"]


def _library(obj: Any) -> str:
    """The top-level package of ``obj``'s type (``'open3d'``, ``'trimesh'``, ``'numpy'``...)."""
    return type(obj).__module__.split(".", 1)[0]


def require(module: str, purpose: str):
    """Import ``module`` or raise ImportError naming the pip package and what needs it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"{purpose} needs {module}: pip install {module}") from None


def is_open3d_cloud(obj: Any) -> bool:
    """True for a legacy or tensor Open3D point cloud."""
    return _library(obj) == "open3d" and type(obj).__name__ == "PointCloud"


def _open3d_arrays(cloud: Any, name: str) -> Tuple[np.ndarray, Optional[np.ndarray]]:
    if hasattr(cloud, "point"):  # open3d.t.geometry.PointCloud: a TensorMap of attributes
        attrs = cloud.point
        if "positions" not in attrs:
            raise ValueError(f"{name}: the Open3D tensor point cloud has no positions")
        points = attrs["positions"].numpy()
        normals = attrs["normals"].numpy() if "normals" in attrs else None
    else:
        points = np.asarray(cloud.points)
        normals = np.asarray(cloud.normals) if cloud.has_normals() else None
    return np.asarray(points, dtype=np.float64), None if normals is None else np.asarray(normals, dtype=np.float64)


def cloud_points_and_normals(obj: Any, name: str) -> Tuple[Any, Optional[np.ndarray]]:
    """``(points, normals)`` of a point cloud from Open3D or trimesh; any other value is
    returned unchanged with ``None`` normals (arrays and sequences go on to the C++ checks)."""
    lib = _library(obj)
    if lib == "open3d":
        if not is_open3d_cloud(obj):
            raise ValueError(f"{name}: expected an Open3D PointCloud, got {type(obj).__module__}.{type(obj).__name__}")
        return _open3d_arrays(obj, name)
    if lib == "trimesh":
        vertices = getattr(obj, "vertices", None)
        if vertices is None:
            raise ValueError(f"{name}: expected a trimesh PointCloud or Trimesh, got {type(obj).__name__}")
        return np.asarray(vertices, dtype=np.float64), None
    return obj, None


def points_of(obj: Any, name: str) -> Any:
    """The points of an Open3D or trimesh cloud as an (N, 3) float64 array; others unchanged."""
    return cloud_points_and_normals(obj, name)[0]
