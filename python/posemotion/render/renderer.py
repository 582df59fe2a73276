"""CPU rendering of a mesh: depth, normals, colour and mask for a pose T_cam_obj.

Conventions (the C++ renderer, ``cpp/render/renderer.hpp``, has the details):

* Camera: OpenCV (x right, y down, z forward). ``T_cam_obj`` maps object points into the
  camera frame. ``K = [[fx, s, cx], [0, fy, cy], [0, 0, 1]]``; pixel centres are at
  integer coordinates (``u = fx x/z + s y/z + cx``), pixel (col, row) is sampled at its
  centre.
* ``depth``: float32 camera-frame z in metres (not the range along the ray), 0 where no
  surface; ``depth_mm``: uint16 ``round(1000 z)``, 0 = no surface (also beyond 65.535 m).
* ``normals``: float32 H x W x 3 camera-frame unit normals (interpolated vertex normals
  when the mesh has them, else face normals turned towards the camera), 0 outside.
* ``color``: uint8 RGB, vertex colours (perspective-correct) or grey 180 without them,
  times a Lambert headlight ``0.3 + 0.7 |n . r|`` (r the unit viewing ray; light at the
  camera) unless ``shade=False``.
* ``mask``: uint8, 255 where the mesh is visible, 0 elsewhere.
* Near plane ``znear`` (metres): triangles crossing it are clipped, not dropped.
* ``cull_back``: ``False`` (default, exact for any winding), ``True`` (drop triangles
  whose geometric normal points away from the camera), or ``"auto"``: cull only when the
  mesh is closed, consistently oriented and outward (``Mesh.is_closed`` and a positive
  ``Mesh.volume``), where a camera outside it cannot see a back face first; faster
  for template rendering. (A self-intersecting closed mesh may still differ in
  a few pixels; a camera inside the mesh sees nothing.)

Renders are deterministic (same bits every run, whatever the thread count).
"""

from __future__ import annotations

from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from ..io.mesh import Mesh

__all__ = ["RenderResult", "render", "render_many"]


class RenderResult:
    """One rendered view.

    With ``crop=True`` the images cover only ``bbox`` (the tight bounding box of the
    mask) and ``offset`` is where they sit in the full image. Otherwise they are full
    frames, assembled from the crop on first access of each (so a caller that reads only
    ``depth`` and ``mask`` does not pay for the 3.7 MB normal image).

    ``depth`` float32 (H, W) metres, 0 = no surface; ``depth_mm`` uint16 (H, W); ``normals``
    float32 (H, W, 3) or None when not requested; ``color`` uint8 (H, W, 3) RGB or None;
    ``mask`` uint8 (H, W), 0 or 255; ``bbox`` (x0, y0, width, height) of the mask in the
    full image; ``image_size`` (width, height) of the full image.
    """

    __slots__ = ("_crop", "_full", "bbox", "image_size", "cropped")

    def __init__(self, crop: dict, cropped: bool):
        self._crop = crop
        self._full: dict = {}
        self.bbox: Tuple[int, int, int, int] = tuple(crop["bbox"])
        self.image_size: Tuple[int, int] = tuple(crop["image_size"])
        self.cropped = cropped

    def _get(self, name: str) -> Optional[np.ndarray]:
        crop = self._crop[name]
        if self.cropped or crop is None:
            return crop
        full = self._full.get(name)
        if full is None:
            x0, y0, w, h = self.bbox
            width, height = self.image_size
            full = np.zeros((height, width) + crop.shape[2:], dtype=crop.dtype)
            full[y0 : y0 + h, x0 : x0 + w] = crop
            self._full[name] = full
        return full

    depth = property(lambda self: self._get("depth"))
    depth_mm = property(lambda self: self._get("depth_mm"))
    normals = property(lambda self: self._get("normals"))
    color = property(lambda self: self._get("color"))
    mask = property(lambda self: self._get("mask"))

    @property
    def offset(self) -> Tuple[int, int]:
        """(x0, y0) of these arrays in the full image ((0, 0) unless cropped)."""
        return (self.bbox[0], self.bbox[1]) if self.cropped else (0, 0)

    def __repr__(self) -> str:
        return f"RenderResult(bbox={self.bbox}, image_size={self.image_size}, cropped={self.cropped})"


def _matrix(value, shape, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64) if not isinstance(value, np.ndarray) else value
    if arr.shape != shape:
        raise ValueError(f"{name}: expected a {shape[0]}x{shape[1]} matrix, got shape {arr.shape}")
    if arr.dtype.kind not in "fiu":
        raise ValueError(f"{name}: expected a numeric array, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _size(size) -> Tuple[int, int]:
    try:
        width, height = size
    except (TypeError, ValueError):
        raise ValueError(f"size: expected (width, height), got {size!r}") from None
    if int(width) != width or int(height) != height or width <= 0 or height <= 0:
        raise ValueError(f"size: expected positive integers (width, height), got {size!r}")
    return int(width), int(height)


def _culling(cull_back) -> Tuple[bool, bool]:
    if cull_back == "auto":
        return False, True
    if isinstance(cull_back, (bool, np.bool_)):
        return bool(cull_back), False
    raise ValueError(f"cull_back: expected True, False or 'auto', got {cull_back!r}")


def _mesh(mesh) -> Mesh:
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh: expected a posemotion.Mesh, got {type(mesh).__name__}")
    return mesh


def render(
    mesh: Mesh,
    T_cam_obj,
    K,
    size: Sequence[int] = (640, 480),
    *,
    znear: float = 0.01,
    crop: bool = False,
    cull_back: Union[bool, str] = False,
    shade: bool = True,
    normals: bool = True,
    color: bool = True,
) -> RenderResult:
    """Render ``mesh`` at pose ``T_cam_obj`` (4x4, metres) with intrinsics ``K`` (3x3) into an
    image of ``size = (width, height)``. ``crop=True`` returns only the mask's bounding box
    (cheaper; see ``RenderResult.offset``). ``normals=False`` / ``color=False`` skip those
    outputs (they are then None)."""
    T = _matrix(T_cam_obj, (4, 4), "T_cam_obj")
    K = _matrix(K, (3, 3), "K")
    cull, auto = _culling(cull_back)
    d = _mesh(mesh).renderer.render(
        T, K, _size(size), float(znear), cull, auto, bool(shade), bool(normals), bool(color)
    )
    return RenderResult(d, bool(crop))


def render_many(
    mesh: Mesh,
    T_cam_obj,
    K,
    size: Sequence[int] = (640, 480),
    *,
    znear: float = 0.01,
    crop: bool = True,
    threads: int = 0,
    cull_back: Union[bool, str] = False,
    shade: bool = True,
    normals: bool = True,
    color: bool = True,
) -> List[RenderResult]:
    """Render every pose of ``T_cam_obj`` ((N, 4, 4)) in C++ on ``threads`` threads (0: all
    cores) with the GIL released. Crops by default (``crop=True``): a full frame of every
    output takes 6.7 MB. Results equal ``render`` bit for bit."""
    T = np.asarray(T_cam_obj, dtype=np.float64)
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise ValueError(f"T_cam_obj: expected an (N, 4, 4) array of poses, got shape {T.shape}")
    if int(threads) != threads or threads < 0:
        raise ValueError(f"threads: expected a non-negative integer, got {threads!r}")
    K = _matrix(K, (3, 3), "K")
    cull, auto = _culling(cull_back)
    out = _mesh(mesh).renderer.render_many(
        np.ascontiguousarray(T),
        K,
        _size(size),
        float(znear),
        cull,
        auto,
        bool(shade),
        bool(normals),
        bool(color),
        int(threads),
    )
    return [RenderResult(d, bool(crop)) for d in out]
