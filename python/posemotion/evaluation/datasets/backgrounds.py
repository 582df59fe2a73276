"""Real RGB-D background frames for the scene generator, and the support plane in each.

A background folder holds ``color/<stem>.{png,jpg}`` (8-bit RGB), ``depth/<stem>.png``
(uint16 millimetres, 0 = no measurement) and ``camera.json`` (``fx fy cx cy``, as BOP's
``camera.json``). The package bundles eight frames in ``posemotion/data/backgrounds``
(see the README there for their sources and licences): five PrimeSense frames of a room
(Open3D's test data) and three Kinect frames of a floor (PCL's test data).

:func:`find_support_plane` finds the plane objects are placed on: planes are fitted one
after another to the frame's points (the seeded RANSAC of
:func:`posemotion.pose.support_plane.fit_plane`, each fit's inliers removed before the
next), and the support is the plane with the most inliers among those whose normal is
within 60 degrees of the camera's up direction (-y in the OpenCV camera frame), so a
wall or the back of a chair is not taken for the floor. A camera looking straight down
onto a table therefore needs ``min_up`` lowered.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import List, Union

import numpy as np

from ... import _core
from ...geometry import backproject
from ...io import load_json, read_color, read_depth
from ...pose.support_plane import fit_plane
from .parsing import camera_matrix

__all__ = [
    "BACKGROUNDS_DIR",
    "Background",
    "SupportPlane",
    "bundled_backgrounds",
    "find_support_plane",
    "plane_pixels",
    "read_backgrounds",
]

PathLike = Union[str, "os.PathLike[str]"]

#: The bundled background frames (one sub-folder per source).
BACKGROUNDS_DIR = Path(__file__).resolve().parents[2] / "data" / "backgrounds"


@dataclass(frozen=True, eq=False)
class Background:
    """One real RGB-D frame: ``color`` HxWx3 uint8 RGB, ``depth_mm`` HxW uint16
    millimetres (0 = no measurement), ``K`` 3x3 intrinsics; ``name`` identifies it in logs."""

    name: str
    color: np.ndarray
    depth_mm: np.ndarray
    K: np.ndarray

    def __post_init__(self):
        c, d = np.asarray(self.color), np.asarray(self.depth_mm)
        if c.ndim != 3 or c.shape[2] != 3 or c.dtype != np.uint8:
            raise ValueError(f"background {self.name}: color must be HxWx3 uint8, got {c.dtype} {c.shape}")
        if d.ndim != 2 or d.dtype != np.uint16:
            raise ValueError(f"background {self.name}: depth_mm must be HxW uint16, got {d.dtype} {d.shape}")
        if d.shape != c.shape[:2]:
            raise ValueError(f"background {self.name}: depth {d.shape} and colour {c.shape[:2]} sizes differ")
        K = np.asarray(self.K, dtype=np.float64)
        if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
            raise ValueError(f"background {self.name}: K must be a 3x3 camera matrix with positive fx, fy")
        object.__setattr__(self, "K", K)

    @property
    def size(self):
        """(width, height) in pixels."""
        return self.depth_mm.shape[1], self.depth_mm.shape[0]


def read_backgrounds(folder: PathLike) -> List[Background]:
    """The frames of a background folder (layout in the module doc), sorted by stem; a
    folder of such folders gives all their frames, named ``<folder>/<stem>``."""
    root = Path(folder)
    if not root.is_dir():
        raise ValueError(f"backgrounds: {root} is not a folder")
    if not (root / "camera.json").is_file():
        subs = sorted(p for p in root.iterdir() if (p / "camera.json").is_file())
        if not subs:
            raise ValueError(f"backgrounds: {root} has no camera.json (and no sub-folder with one)")
        return [b for p in subs for b in read_backgrounds(p)]
    K = camera_matrix(load_json(root / "camera.json"), str(root / "camera.json"))
    out = []
    for depth_file in sorted((root / "depth").glob("*.png")):
        colors = [root / "color" / f"{depth_file.stem}{ext}" for ext in (".png", ".jpg", ".jpeg")]
        color_file = next((p for p in colors if p.is_file()), None)
        if color_file is None:
            raise ValueError(f"{depth_file}: no colour image color/{depth_file.stem}.png or .jpg beside it")
        out.append(Background(f"{root.name}/{depth_file.stem}", read_color(color_file), read_depth(depth_file), K))
    if not out:
        raise ValueError(f"backgrounds: {root / 'depth'} holds no PNG depth image")
    return out


def bundled_backgrounds() -> List[Background]:
    """The eight bundled frames (module doc)."""
    return read_backgrounds(BACKGROUNDS_DIR)


@dataclass(frozen=True, eq=False)
class SupportPlane:
    """A plane ``normal . X + d = 0`` in the camera frame (metres); ``normal`` is a unit
    vector towards the camera (the side objects stand on); ``inliers`` (HxW bool) marks the
    pixels whose measured point lies within the fit's threshold of it."""

    normal: np.ndarray
    d: float
    inliers: np.ndarray

    def distance(self, X: np.ndarray) -> np.ndarray:
        """Signed distances (metres) of points ``X`` ((N, 3), camera frame) above the plane."""
        return np.asarray(X, dtype=np.float64) @ self.normal + self.d


def _points(depth_mm: np.ndarray, K: np.ndarray, step: int):
    ys, xs = np.mgrid[0 : depth_mm.shape[0] : step, 0 : depth_mm.shape[1] : step]
    ys, xs = ys.ravel(), xs.ravel()
    z = depth_mm[ys, xs].astype(np.float64) * 1e-3
    ok = z > 0
    return backproject(np.stack([xs[ok], ys[ok]], 1).astype(np.float64), z[ok], K)


def find_support_plane(
    background: Background,
    threshold: float = 0.02,
    min_up: float = 0.5,
    max_planes: int = 4,
    step: int = 4,
    seed: int = 0,
) -> SupportPlane:
    """The support plane of ``background`` (the rule is in the module doc): up to
    ``max_planes`` planes fitted to every ``step``-th pixel's point with inlier distance
    ``threshold`` (metres); the support's normal has ``-n_y >= min_up`` (0.5: within 60
    degrees of the camera's up direction). ``ValueError`` when no plane qualifies."""
    P = _points(background.depth_mm, background.K, step)
    remaining = np.ones(len(P), bool)
    best = None
    for k in range(max_planes):
        idx = np.nonzero(remaining)[0]
        fit = fit_plane(P[idx], threshold=threshold, iterations=300, seed=seed + k)
        if fit is None:
            break
        n, d, inl = fit
        if -n[1] >= min_up and (best is None or inl.sum() > best[2]):
            best = (n, d, int(inl.sum()))
        remaining[idx[inl]] = False
        if remaining.sum() < 3:
            break
    if best is None:
        raise ValueError(f"background {background.name}: no plane facing up (-n_y >= {min_up}) found in the depth")
    n, d, _ = best
    Z = background.depth_mm.astype(np.float64) * 1e-3
    ys, xs = np.nonzero(Z > 0)
    X = backproject(np.stack([xs, ys], 1).astype(np.float64), Z[ys, xs], background.K)
    inliers = np.zeros(Z.shape, bool)
    inliers[ys, xs] = np.abs(X @ n + d) <= threshold
    return SupportPlane(normal=n, d=float(d), inliers=inliers)


def plane_pixels(plane: SupportPlane, K: np.ndarray, margin_px: int = 4):
    """(pixels (N, 2) as (x, y), points (N, 3) metres): the inlier pixels of ``plane``
    at least ``margin_px`` from any non-inlier pixel, and where their rays meet the plane."""
    solid = ~_core.dilate_mask(np.ascontiguousarray(~plane.inliers), int(margin_px)) if margin_px else plane.inliers
    ys, xs = np.nonzero(solid)
    rays = backproject(np.stack([xs, ys], 1).astype(np.float64), np.ones(len(xs)), K)  # points at z = 1
    denom = rays @ plane.normal
    ok = denom < -1e-9  # the ray meets the plane in front of the camera
    s = -plane.d / denom[ok]
    return np.stack([xs[ok], ys[ok]], 1), rays[ok] * s[:, None]
