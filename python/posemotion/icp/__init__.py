"""ICP refinement and the point-set helpers it needs (C++: ``cpp/icp``).

Frames are explicit: every registration returns ``T_target_source``, the 4x4 transform
that maps source points into the target frame (``x_target = R @ x_source + t``).
Methods: ``point_to_point``, ``point_to_plane``, ``symmetric`` and ``gicp`` (generalized ICP,
plane-to-plane: Segal, Haehnel, Thrun, RSS 2009; per-point covariances from
``covariance_neighbours`` nearest neighbours, regularised to eigenvalues (epsilon, 1, 1), or
given as ``source_covariances`` / ``target_covariances``, see ``estimate_covariances``).
``converged`` is true only when the last update fell below both tolerances
(``rotation_tolerance`` rad, ``translation_tolerance`` m); otherwise ``reason`` says
why the iteration stopped.

Point sets are ``(N, 3)`` arrays in metres, or Open3D / trimesh point clouds
(``posemotion.io.interop``): an Open3D cloud's normals are used wherever the matching
``*_normals`` argument is not given.

>>> res = icp(source, target, T_init=np.eye(4), method="point_to_plane", max_distance=0.02)
>>> res.T_target_source, res.converged, res.iterations, res.rmse, res.fitness
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from .. import _core
from .._core import IcpResult, depth_to_points
from ..io.interop import cloud_points_and_normals, points_of

__all__ = [
    "IcpResult",
    "depth_to_points",
    "estimate_covariances",
    "estimate_normals",
    "icp",
    "icp_multiscale",
    "icp_projective",
    "voxel_downsample",
]


def icp(
    source,
    target,
    T_init=None,
    method: str = "point_to_plane",
    target_normals=None,
    max_iterations: int = 50,
    max_distance: float = 0.02,
    *,
    source_normals=None,
    **options,
) -> IcpResult:
    """Register ``source`` to ``target`` (``_core.icp``: methods, robust kernels and
    tolerances are listed there); returns ``T_target_source``. Either cloud may be an
    Open3D or trimesh point cloud; Open3D normals fill ``source_normals`` and
    ``target_normals`` when they are not given."""
    src, src_normals = cloud_points_and_normals(source, "source")
    tgt, tgt_normals = cloud_points_and_normals(target, "target")
    return _core.icp(
        src,
        tgt,
        T_init,
        method,
        tgt_normals if target_normals is None else target_normals,
        max_iterations,
        max_distance,
        source_normals=src_normals if source_normals is None else source_normals,
        **options,
    )


def icp_projective(source, depth, K, T_init, *args, source_normals=None, **options) -> IcpResult:
    """Register model points to a depth image by projective association
    (``_core.icp_projective``); ``source`` may be an Open3D or trimesh cloud."""
    src, src_normals = cloud_points_and_normals(source, "source")
    normals = src_normals if source_normals is None else source_normals
    return _core.icp_projective(src, depth, K, T_init, *args, source_normals=normals, **options)


def voxel_downsample(points, voxel_size: float, normals=None):
    """One point per occupied voxel of edge ``voxel_size`` metres (the centroid; with
    ``normals``, also their normalised mean: returns ``(points, normals)``). ``points`` may
    be an Open3D or trimesh cloud."""
    return _core.voxel_downsample(points_of(points, "points"), voxel_size, normals)


def estimate_covariances(points, k: int = 20, epsilon: float = 1e-3, num_threads: int = 0) -> np.ndarray:
    """Per-point 3x3 covariances for GICP from ``k`` neighbours, regularised to eigenvalues
    (``epsilon``, 1, 1) (``_core.estimate_covariances``); accepts Open3D or trimesh clouds."""
    return _core.estimate_covariances(points_of(points, "points"), k, epsilon, num_threads)


def estimate_normals(
    points_or_depth,
    k: int = 20,
    *,
    K=None,
    depth_scale: float = 0.001,
    viewpoint=(0.0, 0.0, 0.0),
    max_depth_jump: float = 0.05,
    num_threads: int = 0,
) -> np.ndarray:
    """Unit surface normals facing ``viewpoint`` (default the origin, i.e. the camera).

    - ``(N, 3)`` points: PCA over the ``k`` nearest neighbours; returns ``(N, 3)``.
    - ``(H, W, 3)`` organized points: cross product of central differences; ``(H, W, 3)``
      with NaN where a neighbour is invalid or the depth jumps by more than ``max_depth_jump``.
    - ``(H, W)`` depth image with ``K`` given: back-projected (see ``depth_to_points``),
      then as organized points.
    """
    arr = np.asarray(points_of(points_or_depth, "points_or_depth"))
    if K is not None:
        if arr.ndim != 2:
            raise ValueError(f"points_or_depth: with K given, expected an HxW depth image, got shape {arr.shape}")
        arr = depth_to_points(arr, K, depth_scale, organized=True)
    if arr.ndim == 3:
        return _core.estimate_normals_organized(arr, np.asarray(viewpoint, float), max_depth_jump)
    if arr.ndim == 2 and arr.shape[1] == 3:
        return _core.estimate_normals_knn(arr, k, np.asarray(viewpoint, float), num_threads)
    raise ValueError(
        "points_or_depth: expected (N, 3) points, (H, W, 3) organized points or an HxW depth "
        f"image with K, got shape {arr.shape}"
    )


def icp_multiscale(
    source,
    target,
    T_init=None,
    *,
    voxel_sizes: Sequence[float] = (0.004, 0.002, 0.0),
    max_distances: Sequence[float] = (0.02, 0.01, 0.005),
    max_iterations: Sequence[int] = (30, 30, 30),
    method: str = "point_to_plane",
    target_normals: Optional[np.ndarray] = None,
    normal_neighbours: int = 20,
    **options,
) -> IcpResult:
    """Coarse-to-fine ICP: one ``icp`` per level, each starting from the previous result.

    Level i downsamples both clouds to ``voxel_sizes[i]`` (0 keeps every point; given target
    normals are averaged per voxel, otherwise estimated at that level) and cuts
    correspondences at ``max_distances[i]``. Returns the last level's result, whose
    ``iterations`` is the total over all levels.
    """
    levels = len(voxel_sizes)
    if levels == 0 or len(max_distances) != levels or len(max_iterations) != levels:
        raise ValueError("voxel_sizes, max_distances, max_iterations: need the same non-zero length")
    source = np.asarray(points_of(source, "source"), dtype=float)
    target, cloud_normals = cloud_points_and_normals(target, "target")
    target = np.asarray(target, dtype=float)
    if target_normals is None:
        target_normals = cloud_normals
    T = np.eye(4) if T_init is None else np.asarray(T_init, dtype=float)
    res = None
    for voxel, dist, iters in zip(voxel_sizes, max_distances, max_iterations):
        if voxel < 0:
            raise ValueError(f"voxel_sizes: must be >= 0, got {voxel}")
        src, tgt, nrm = source, target, target_normals
        if voxel > 0:
            src = voxel_downsample(source, voxel)
            if target_normals is not None:
                tgt, nrm = voxel_downsample(target, voxel, normals=target_normals)
                ok = np.isfinite(nrm).all(axis=1)
                tgt, nrm = tgt[ok], nrm[ok]
            else:
                tgt = voxel_downsample(target, voxel)
        if nrm is None and method in ("point_to_plane", "symmetric"):
            nrm = estimate_normals(tgt, normal_neighbours)
        res = icp(
            src,
            tgt,
            T,
            method=method,
            target_normals=nrm,
            max_iterations=iters,
            max_distance=dist,
            normal_neighbours=normal_neighbours,
            **options,
        )
        T = res.T_target_source
    assert res is not None  # levels >= 1
    return res
