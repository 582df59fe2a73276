"""Rendered RGB-D sequences of a mesh standing on a printed calibration board.

The scene: a table plane carrying the board (its printed image from OpenCV, mapped into the
camera by the plane's homography), the mesh standing upright at the platform centre with its
lowest point on the board, and a camera looking at the platform centre from a pose on an
orbit (or any list of poses). The clean colour and depth get the Kinect-like noise of
:class:`posemotion.render.sensor_noise.NoiseModel` (the scene generator's), including the
depth holes of the black markers.

Frames: the object frame of a sequence is the registration's virtual origin (board origin,
z up, :func:`~posemotion.calibration.register.virtual_origin`); ``T_vo_model`` places the
mesh in it, so ``T_cam_model = T_cam_vo @ T_vo_model``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from ..geometry import rigid_inverse, validate_intrinsics
from ..io.mesh import Mesh
from ..render import render
from ..render.sensor_noise import NoiseModel
from ..render.views import look_at_origin
from . import _aruco
from .board import Board
from .placement import standing_placement, virtual_origin

__all__ = ["BoardScene", "SceneFrame", "SceneSequence", "orbit_poses", "random_poses"]

#: Texture resolution of the printed board (pixels per metre) and its white margin.
TEXTURE_PPM = 1200.0
MARGIN_M = 0.02
TABLE_GREY = 120
MAX_DEPTH_M = 3.0


def orbit_poses(
    n: int,
    distance: float = 0.6,
    elevation_deg: Tuple[float, float] = (25.0, 70.0),
    turns: float = 3.0,
    inplane_jitter_deg: float = 5.0,
    seed: int = 0,
) -> np.ndarray:
    """(n, 4, 4) T_cam_vo of a camera on a spiral orbit around the platform: ``turns`` turns
    of azimuth while the elevation climbs from the first to the second value, the in-plane
    angle jittered uniformly by +-``inplane_jitter_deg``."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n: expected a positive integer, got {n!r}")
    rng = np.random.default_rng(seed)
    s = (np.arange(n) + 0.5) / n
    el = np.radians(elevation_deg[0] + (elevation_deg[1] - elevation_deg[0]) * s)
    az = 2.0 * math.pi * turns * s
    ip = np.radians(rng.uniform(-inplane_jitter_deg, inplane_jitter_deg, n))
    return _poses(el, az, ip, np.full(n, float(distance)))


def random_poses(
    n: int,
    distance: Tuple[float, float] = (0.55, 0.7),
    elevation_deg: Tuple[float, float] = (25.0, 70.0),
    inplane_jitter_deg: float = 10.0,
    seed: int = 1,
) -> np.ndarray:
    """(n, 4, 4) T_cam_vo drawn uniformly over the elevation band's sphere area, any azimuth."""
    rng = np.random.default_rng(seed)
    lo, hi = (math.sin(math.radians(e)) for e in elevation_deg)
    el = np.arcsin(rng.uniform(lo, hi, n))
    az = rng.uniform(0.0, 2.0 * math.pi, n)
    ip = np.radians(rng.uniform(-inplane_jitter_deg, inplane_jitter_deg, n))
    return _poses(el, az, ip, rng.uniform(distance[0], distance[1], n))


def _poses(el, az, ip, r) -> np.ndarray:
    out = []
    for e, a, i, d in zip(el, az, ip, r):
        direction = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
        out.append(look_at_origin(d * direction, float(i)))
    return np.array(out)


@dataclass
class SceneFrame:
    """One rendered frame: noisy ``color`` (RGB uint8) and ``depth`` (uint16 mm), the true
    ``T_cam_vo`` and ``T_cam_model``, and the mesh's true ``mask``."""

    color: np.ndarray
    depth: np.ndarray
    T_cam_vo: np.ndarray
    T_cam_model: np.ndarray
    mask: np.ndarray


class BoardScene:
    """A mesh (metres) standing on ``board`` (module doc), seen through ``K`` at ``size``."""

    def __init__(
        self,
        mesh: Mesh,
        board: Board,
        K,
        size: Tuple[int, int] = (640, 480),
        noise: Optional[NoiseModel] = None,
        seed: int = 0,
    ):
        if not isinstance(mesh, Mesh):
            raise TypeError(f"mesh: expected a posemotion.Mesh, got {type(mesh).__name__}")
        if not isinstance(board, Board):
            raise TypeError(f"board: expected a posemotion.calibration.Board, got {type(board).__name__}")
        self.mesh, self.board, self.K, self.size = mesh, board, validate_intrinsics(K), tuple(size)
        self.noise = noise if noise is not None else NoiseModel()
        self.rng = np.random.default_rng(seed)
        self.T_vo_model = standing_placement(mesh)
        grey = board.image(TEXTURE_PPM, MARGIN_M)
        self.texture = np.repeat(grey[:, :, None], 3, axis=2)
        # Texture pixel (u, v) -> OpenCV board frame (metres): x = (u + 0.5) / ppm - margin.
        s = 1.0 / TEXTURE_PPM
        self._A = np.array([[s, 0.0, 0.5 * s - MARGIN_M], [0.0, s, 0.5 * s - MARGIN_M], [0.0, 0.0, 1.0]])

    def T_cam_board(self, T_cam_vo: np.ndarray) -> np.ndarray:
        """The board's pose (board frame with the description's origin offset)."""
        return T_cam_vo @ rigid_inverse(virtual_origin())

    def _plane(self, T_cam_board: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """(colour, depth in metres) of the table and the board."""
        cv2, _ = _aruco.cv2_aruco()
        w, h = self.size
        T_cv = T_cam_board.copy()
        T_cv[:3, 3] -= T_cam_board[:3, :3] @ np.asarray(self.board.origin_offset)
        H = self.K @ np.column_stack([T_cv[:3, 0], T_cv[:3, 1], T_cv[:3, 3]]) @ self._A
        table = np.full((h, w, 3), TABLE_GREY, np.uint8)
        color = cv2.warpPerspective(
            self.texture, H, (w, h), dst=table, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_TRANSPARENT
        )
        # Depth along each ray to the plane z_board = 0: z = (n . t) / (n . K^-1 [u v 1]).
        n, t = T_cam_board[:3, 2], T_cam_board[:3, 3]
        u, v = np.meshgrid(np.arange(w) + 0.0, np.arange(h) + 0.0)
        Ki = np.linalg.inv(self.K)
        rays = np.stack([u, v, np.ones_like(u)], -1) @ Ki.T
        denom = rays @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(denom * (n @ t) > 0, (n @ t) / denom, 0.0)
        z[(z <= 0) | (z > MAX_DEPTH_M)] = 0.0
        color[z == 0] = 200  # beyond the table: a bright wall without depth
        return color, z

    def frame(self, T_cam_vo: np.ndarray) -> SceneFrame:
        """The noisy frame seen from ``T_cam_vo``."""
        T_cam_vo = np.asarray(T_cam_vo, dtype=np.float64)
        color, z = self._plane(self.T_cam_board(T_cam_vo))
        T_cam_model = T_cam_vo @ self.T_vo_model
        r = render(self.mesh, T_cam_model, self.K, self.size)
        front = (r.mask > 0) & ((z == 0) | (r.depth < z))
        color[front] = r.color[front]
        z = np.where(front, r.depth, z)
        noisy_color = self.noise.color(color, 1, self.rng)[0]
        depth = self.noise.depth(z, 1, self.rng, color=color)[0]
        return SceneFrame(noisy_color, depth, T_cam_vo, T_cam_model, front)

    def frames(self, poses: Union[np.ndarray, Sequence[np.ndarray]]) -> "SceneSequence":
        """The frames of ``poses`` (T_cam_vo), rendered as they are read."""
        return SceneSequence(self, np.asarray(poses))


class SceneSequence:
    """``(name, color, depth)`` items of a :class:`BoardScene` (what ``register_frames`` reads)."""

    def __init__(self, scene: BoardScene, poses: np.ndarray):
        self.scene, self.poses = scene, poses
        self.truth: List[SceneFrame] = []

    def __len__(self) -> int:
        return len(self.poses)

    def __iter__(self) -> Iterator[Tuple[str, np.ndarray, np.ndarray]]:
        self.truth = []
        for i, T in enumerate(self.poses):
            f = self.scene.frame(T)
            self.truth.append(f)
            yield f"{i:06d}", f.color, f.depth
