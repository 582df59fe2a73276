"""One frame as the pose stages see it: colour, optional depth, camera, and the gradient
orientation image computed once per frame and shared by every stage."""

from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from .. import _core
from ..geometry import validate_intrinsics
from ..io.mesh import Mesh
from ..render import RenderResult, render

__all__ = ["Scene", "MIN_GRADIENT_MAGNITUDE", "render_crop", "sample_image"]

#: Scene gradients weaker than this (Sobel magnitude of the strongest channel) have no
#: orientation (``_core.gradient_doubled_image``).
MIN_GRADIENT_MAGNITUDE = 10.0


def _described(a) -> str:
    """Shape and dtype of an array, the type of anything else (for error messages)."""
    if isinstance(a, np.ndarray):
        return f"an array of shape {a.shape} and dtype {a.dtype}"
    return f"a {type(a).__name__}"


class Scene:
    """A validated RGB(-D) frame: ``color`` HxWx3 uint8 RGB, ``depth`` HxW uint16 mm or None,
    ``K`` 3x3. ``doubled`` is the unquantised gradient orientation a of every pixel as its
    doubled-angle vector (cos 2a, sin 2a), HxWx2 float32, NaN where the gradient is weak
    (``_core.gradient_doubled_image``, on first use): orientations are defined modulo pi,
    and both the roll search and the edge agreements read them in this form."""

    def __init__(self, color: np.ndarray, depth: Optional[np.ndarray], K):
        if not isinstance(color, np.ndarray) or color.ndim != 3 or color.shape[2] != 3 or color.dtype != np.uint8:
            raise ValueError(f"color: expected an HxWx3 uint8 RGB image, got {_described(color)}")
        if color.size == 0:
            raise ValueError(f"color: the image is empty ({color.shape[0]}x{color.shape[1]} pixels)")
        if depth is not None:
            if not isinstance(depth, np.ndarray) or depth.dtype != np.uint16 or depth.shape != color.shape[:2]:
                raise ValueError(
                    f"depth: expected an HxW uint16 image (mm) of the colour image's size "
                    f"{color.shape[:2]}, got {_described(depth)}"
                )
        if K is None:
            raise ValueError("K: the scene camera matrix is required")
        self.color = np.ascontiguousarray(color)
        self.depth = None if depth is None else np.ascontiguousarray(depth)
        self.K = validate_intrinsics(K)
        self._doubled: Optional[np.ndarray] = None

    def require_depth(self, what: str) -> np.ndarray:
        """The depth image; ``ValueError`` naming ``what`` when the frame has none."""
        if self.depth is None:
            raise ValueError(f"{what}: needs a depth image")
        return self.depth

    @property
    def size(self) -> Tuple[int, int]:
        """(width, height) in pixels."""
        return self.color.shape[1], self.color.shape[0]

    @property
    def doubled(self) -> np.ndarray:
        if self._doubled is None:
            self._doubled = _core.gradient_doubled_image(self.color, MIN_GRADIENT_MAGNITUDE)
        return self._doubled

    def alignment_at(self, theta: np.ndarray, px: np.ndarray) -> np.ndarray:
        """|cos(theta - a)| of orientations ``theta`` (radians, (N,)) against the scene's
        orientation a at (N, 2) integer pixels (x, y); NaN where weak or outside. From the
        doubled-angle vectors: cos^2(theta - a) = (1 + cos 2theta cos 2a + sin 2theta sin 2a) / 2."""
        d, inside = sample_image(self.doubled, px)
        d = d.astype(np.float64)
        d[~inside] = np.nan
        theta = np.asarray(theta, dtype=np.float64)
        c2 = 0.5 * (1.0 + np.cos(2.0 * theta) * d[:, 0] + np.sin(2.0 * theta) * d[:, 1])
        with np.errstate(invalid="ignore"):
            return np.sqrt(np.clip(c2, 0.0, 1.0))


def render_crop(mesh: Mesh, T_cam_obj: np.ndarray, K: np.ndarray, size, *, color: bool = False) -> RenderResult:
    """The cropped render every check uses: no normals, back faces culled when the mesh allows."""
    return render(mesh, T_cam_obj, K, size, crop=True, normals=False, color=color, cull_back="auto")


def sample_image(image: np.ndarray, xy: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Values of ``image`` at rounded pixel positions (N, 2) (x, y), and which were inside
    (outside ones read 0)."""
    H, W = image.shape[:2]
    ij = np.rint(xy).astype(np.int64)
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < W) & (ij[:, 1] >= 0) & (ij[:, 1] < H)
    out = np.zeros((len(xy),) + image.shape[2:], dtype=image.dtype)
    out[inside] = image[ij[inside, 1], ij[inside, 0]]
    return out, inside
