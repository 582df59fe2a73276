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

>>> res = icp(source, target, T_init=np.eye(4), method="point_to_plane", max_distance=0.02)
>>> res.T_target_source, res.converged, res.iterations, res.rmse, res.fitness
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from .. import _core
from .._core import IcpResult, depth_to_points, estimate_covariances, icp, icp_projective, voxel_downsample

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
    arr = np.asarray(points_or_depth)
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
    source = np.asarray(source, dtype=float)
    target = np.asarray(target, dtype=float)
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
    return res
