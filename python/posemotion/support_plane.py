"""Support-plane constraint for objects resting on a table (tabletop-robotics prior).

An object standing on a flat support has its rest axis (e.g. the axis of revolution of an
upright part, or the normal of the face it stands on) along the support's normal. The
support is measured directly by the depth sensor around the object, over many more pixels
than the object itself, so its normal is far better determined than the object's tilt
from the object's own few, noisy edges and depths. Three steps:

1. :func:`ring_pixels`: pixels of a ring around the object's rendered silhouette (the
   silhouette dilated by ``inner_px`` is excluded, so the object and its depth shadow
   do not enter), inside the silhouette's box grown by ``outer_px``.
2. :func:`fit_plane`: RANSAC (deterministic seed) then a least-squares (SVD) fit to the
   inliers, robust to other objects and holes in the ring.
3. :func:`align_axis`: the minimal rotation (about ``a x n``) turning the object's rest
   axis onto the plane normal (the sign of the normal closest to the axis).
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np

__all__ = ["ring_pixels", "backproject", "fit_plane", "align_axis"]


def _dilate(mask: np.ndarray, r: int) -> np.ndarray:
    """Binary dilation by a (2r+1)^2 square (separable running max, numpy only)."""
    out = mask.copy()
    for axis in (0, 1):
        acc = out.copy()
        for s in range(1, r + 1):
            fwd = np.zeros_like(out)
            bwd = np.zeros_like(out)
            if axis == 0:
                fwd[s:] = out[:-s]
                bwd[:-s] = out[s:]
            else:
                fwd[:, s:] = out[:, :-s]
                bwd[:, :-s] = out[:, s:]
            acc |= fwd | bwd
        out = acc
    return out


def ring_pixels(mask: np.ndarray, inner_px: int = 8, outer_px: int = 40) -> Tuple[np.ndarray, np.ndarray]:
    """(ys, xs) of the ring around the silhouette ``mask`` (HxW bool) described in the
    module doc. Empty arrays when the mask is empty."""
    mask = np.asarray(mask, bool)
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    H, W = mask.shape
    y0, y1 = max(0, ys.min() - outer_px), min(H, ys.max() + outer_px + 1)
    x0, x1 = max(0, xs.min() - outer_px), min(W, xs.max() + outer_px + 1)
    crop = _dilate(mask[y0:y1, x0:x1], int(inner_px))
    ry, rx = np.nonzero(~crop)
    return ry + y0, rx + x0


def backproject(depth_mm: np.ndarray, K: np.ndarray, ys: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """Camera-frame points (metres) of the pixels with a valid depth."""
    z = depth_mm[ys, xs].astype(np.float64) * 1e-3
    ok = z > 0
    z, u, v = z[ok], xs[ok].astype(np.float64), ys[ok].astype(np.float64)
    return np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z], 1)


def fit_plane(P: np.ndarray, threshold: float = 0.004, iterations: int = 300, seed: int = 0
              ) -> Optional[Tuple[np.ndarray, float, np.ndarray]]:
    """Robust plane n.x + d = 0 through the points P ((N, 3)): RANSAC with inlier distance
    ``threshold`` (metres), then least squares (smallest singular vector) over the inliers,
    twice. Returns (unit normal pointing towards the camera (n_z < 0), d, inlier mask), or
    None with fewer than 3 points or no plane found."""
    P = np.asarray(P, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) < 3:
        return None
    rng = np.random.default_rng(seed)
    best, best_count = None, 0
    for _ in range(iterations):
        a, b, c = P[rng.choice(len(P), 3, replace=False)]
        n = np.cross(b - a, c - a)
        nn = np.linalg.norm(n)
        if nn < 1e-12:
            continue
        n /= nn
        count = int(np.count_nonzero(np.abs((P - a) @ n) <= threshold))
        if count > best_count:
            best, best_count = (n, -float(n @ a)), count
    if best is None:
        return None
    n, d = best
    for _ in range(2):
        inl = np.abs(P @ n + d) <= threshold
        if inl.sum() < 3:
            return None
        c = P[inl].mean(0)
        n = np.linalg.svd(P[inl] - c, full_matrices=False)[2][-1]
        d = -float(n @ c)
    if n[2] > 0:
        n, d = -n, -d
    return n, d, np.abs(P @ n + d) <= threshold


def align_axis(R: np.ndarray, axis_obj: np.ndarray, normal: np.ndarray) -> Tuple[np.ndarray, float]:
    """(R', tilt in degrees): R' = Q R with Q the minimal rotation turning R axis_obj onto
    whichever of +-normal is closer; tilt = the angle Q turns."""
    a = R @ (np.asarray(axis_obj, float) / np.linalg.norm(axis_obj))
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    if a @ n < 0:
        n = -n
    k = np.cross(a, n)
    s, c = float(np.linalg.norm(k)), float(np.clip(a @ n, -1.0, 1.0))
    angle = math.atan2(s, c)
    if s < 1e-12:
        return R.copy(), 0.0
    k /= s
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    Q = np.eye(3) + math.sin(angle) * Kx + (1 - math.cos(angle)) * Kx @ Kx
    return Q @ R, math.degrees(angle)
