"""Triangle meshes in metres: loading (PLY, OBJ) with explicit units, validation, size.

``Mesh.load(path, scale=0.001)`` reads a model stored in millimetres (the bundled BOP
and CAD models) into metres, posemotion's unit. Parsing and validation run in C++
(``posemotion._core.Mesh``); corrupt files raise ``ValueError`` naming the file and the
problem.
"""

from __future__ import annotations

import os
from typing import Optional, Tuple

import numpy as np

from .. import _core
from .._util import as_positive

__all__ = ["Mesh"]


def _array(value, name: str, columns: int, kinds: str) -> np.ndarray:
    arr = np.asarray(value)
    if arr.ndim != 2 or arr.shape[1] != columns:
        raise ValueError(f"{name}: expected an (N, {columns}) array, got shape {arr.shape}")
    if arr.dtype.kind not in kinds:
        raise ValueError(f"{name}: expected a numeric array of kind {kinds!r}, got dtype {arr.dtype}")
    if arr.shape[0] > _core.MAX_POINTS:  # before any copy: a zero-stride view holds one row
        raise ValueError(f"{name}: {arr.shape[0]} rows are more than the budget of {_core.MAX_POINTS}")
    return arr


class Mesh:
    """A triangle mesh: ``vertices`` (N, 3) float64 metres, ``faces`` (M, 3) int32,
    ``normals`` (N, 3) float64 unit vectors or None, ``colors`` (N, 3) uint8 RGB or None.

    The arrays are read-only copies; build a new Mesh to change them.
    """

    def __init__(self, vertices, faces, normals=None, colors=None):
        v = _array(vertices, "vertices", 3, "fiu").astype(np.float64)
        f = _array(faces, "faces", 3, "iu")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            raise ValueError(f"faces: indices must lie in [0, {len(v)}), got [{f.min()}, {f.max()}]")
        n = None if normals is None else _array(normals, "normals", 3, "fiu").astype(np.float64)
        c = None
        if colors is not None:
            c = _array(colors, "colors", 3, "iu")
            if c.size and (c.min() < 0 or c.max() > 255):
                raise ValueError("colors: values must lie in [0, 255]")
            c = c.astype(np.uint8)
        self._init_core(_core.Mesh(v, f.astype(np.int32), n, c))

    def _init_core(self, core: "_core.Mesh") -> None:
        self._core = core
        self._renderer: Optional[_core.Renderer] = None
        self._diameter: Optional[float] = None
        self._bounds: Optional[Tuple[np.ndarray, np.ndarray]] = None
        self._vertices = self._frozen(core.vertices)
        self._faces = self._frozen(core.faces)
        self._normals = None if core.normals is None else self._frozen(core.normals)
        self._colors = None if core.colors is None else self._frozen(core.colors)

    @staticmethod
    def _frozen(a: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(a)
        a.setflags(write=False)
        return a

    @classmethod
    def load(cls, path: "str | os.PathLike[str]", scale: float = 1.0) -> "Mesh":
        """Read a ``.ply`` (ascii or binary) or ``.obj`` file and multiply coordinates by
        ``scale`` (``0.001`` converts millimetres to metres)."""
        mesh = cls.__new__(cls)
        mesh._init_core(_core.Mesh.load(os.fspath(path), float(scale)))
        return mesh

    @classmethod
    def from_trimesh(cls, mesh, scale: float = 1.0) -> "Mesh":
        """A Mesh from a ``trimesh.Trimesh``: vertices times ``scale`` (``0.001`` for a model
        in millimetres), faces, the vertex normals trimesh holds and the vertex colours (RGB;
        alpha is dropped) when its visual is per vertex. A ``trimesh.Scene`` is refused: pick
        one geometry or ``scene.to_mesh()`` first."""
        kind = f"{type(mesh).__module__}.{type(mesh).__name__}"
        if not kind.startswith("trimesh.") or not hasattr(mesh, "faces"):
            raise ValueError(f"mesh: expected a trimesh.Trimesh, got {kind}")
        vertices = np.asarray(mesh.vertices, dtype=np.float64) * as_positive(scale, "scale")
        normals = colors = None
        if len(mesh.faces):
            normals = np.asarray(mesh.vertex_normals, dtype=np.float64)
        visual = getattr(mesh, "visual", None)
        if visual is not None and getattr(visual, "kind", None) == "vertex":
            colors = np.asarray(visual.vertex_colors)[:, :3]
        return cls(vertices, np.asarray(mesh.faces), normals=normals, colors=colors)

    def to_trimesh(self, scale: float = 1.0):
        """This mesh as a ``trimesh.Trimesh`` (vertices times ``scale``; ``1000`` gives
        millimetres) with its normals and colours; trimesh's processing (merging, reordering)
        is off, so vertex ``i`` stays vertex ``i``."""
        from .interop import require

        trimesh = require("trimesh", "Mesh.to_trimesh")
        s = as_positive(scale, "scale")
        return trimesh.Trimesh(
            vertices=self._vertices * s,
            faces=self._faces,
            vertex_normals=self._normals,
            vertex_colors=self._colors,
            process=False,
        )

    def simplified(self, cell: float) -> "Mesh":
        """This mesh simplified by vertex clustering: the vertices in each cube of side
        ``cell`` (metres) merge into their mean (mean colour and normal), faces that collapse
        vanish. No vertex moves by more than sqrt(3) ``cell``. Cheap renders for checks that
        only need the silhouette and depth to about a cell (``io/mesh_simplify.hpp``)."""
        mesh = Mesh.__new__(Mesh)
        mesh._init_core(self._core.cluster_vertices(as_positive(cell, "cell")))
        return mesh

    def __reduce__(self):
        # Pickled as its arrays (e.g. to ship it to Dask workers); the renderer is made anew there.
        return (Mesh, (self._vertices, self._faces, self._normals, self._colors))

    def save_ply(self, path: "str | os.PathLike[str]", binary: bool = True, scale: float = 1.0) -> None:
        """Write a PLY file; coordinates are divided by ``scale`` (0.001 writes millimetres)."""
        self._core.save_ply(os.fspath(path), bool(binary), float(scale))

    vertices = property(lambda self: self._vertices, doc="(N, 3) float64, metres")
    faces = property(lambda self: self._faces, doc="(M, 3) int32 vertex indices")
    normals = property(lambda self: self._normals, doc="(N, 3) float64 unit normals or None")
    colors = property(lambda self: self._colors, doc="(N, 3) uint8 RGB or None")

    @property
    def diameter(self) -> float:
        """Largest distance between two vertices, metres (exact; the BOP definition)."""
        if self._diameter is None:
            self._diameter = float(self._core.diameter())
        return self._diameter

    @property
    def is_closed(self) -> bool:
        """Closed and consistently oriented (after welding identical positions): every
        edge borders exactly two faces that traverse it in opposite directions."""
        return bool(self._core.is_closed_oriented())

    @property
    def volume(self) -> float:
        """Signed enclosed volume, cubic metres (meaningful when ``is_closed``; positive
        when the faces wind counter-clockwise seen from outside)."""
        return float(self._core.signed_volume())

    @property
    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """(min, max) corners of the axis-aligned bounding box, metres (read-only arrays;
        computed once: the vertices are frozen)."""
        if self._bounds is None:
            self._bounds = (self._frozen(self._vertices.min(axis=0)), self._frozen(self._vertices.max(axis=0)))
        return self._bounds

    def sample_points(self, n: int, seed: int = 0) -> np.ndarray:
        """``n`` points drawn uniformly (by area) on the surface, (n, 3) metres; seeded."""
        if int(n) != n or n < 0:
            raise ValueError(f"n: expected a non-negative integer, got {n!r}")
        if len(self._faces) == 0:
            raise ValueError("mesh: has no faces to sample points on")
        rng = np.random.default_rng(seed)
        a, b, c = (self._vertices[self._faces[:, k]] for k in range(3))
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
        if not area.sum() > 0:
            raise ValueError("mesh: all faces are degenerate (zero area)")
        face = rng.choice(len(area), size=int(n), p=area / area.sum())
        r1, r2 = rng.random(int(n)), rng.random(int(n))
        s = np.sqrt(r1)
        return (1 - s)[:, None] * a[face] + (s * (1 - r2))[:, None] * b[face] + (s * r2)[:, None] * c[face]

    @property
    def renderer(self) -> "_core.Renderer":
        """The C++ renderer bound to this mesh (created once, thread-safe)."""
        if self._renderer is None:
            self._renderer = _core.Renderer(self._core)
        return self._renderer

    def __repr__(self) -> str:
        return (
            f"Mesh({len(self._vertices)} vertices, {len(self._faces)} faces, "
            f"normals={'yes' if self._normals is not None else 'no'}, "
            f"colors={'yes' if self._colors is not None else 'no'})"
        )
