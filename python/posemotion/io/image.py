"""Image files in the library's conventions (thin wrappers of ``posemotion._core``).

Colour is ``HxWx3 uint8`` RGB, depth ``HxW uint16`` millimetres. Every problem (missing
file, not an image, a depth file read as colour or an 8-bit file read as depth, a wrong
array dtype or shape) raises ``ValueError`` naming the file or the argument.
"""

from __future__ import annotations

import os
from typing import Union

import numpy as np

from .. import _core

PathLike = Union[str, "os.PathLike[str]"]

__all__ = ["read_color", "read_depth", "write_png", "read_opencv_yaml_matrix"]


def _path(path: PathLike, name: str = "path") -> str:
    try:
        return os.fspath(path)
    except TypeError:
        raise ValueError(f"{name}: expected a file path, got {type(path).__name__}") from None


def read_color(path: PathLike) -> np.ndarray:
    """An 8-bit image file as ``HxWx3 uint8`` RGB (grey is replicated, alpha dropped)."""
    return _core.read_color(_path(path))


def read_depth(path: PathLike) -> np.ndarray:
    """A single-channel 16-bit image file as ``HxW uint16`` (millimetres for depth maps)."""
    return _core.read_depth(_path(path))


def write_png(path: PathLike, image: np.ndarray) -> None:
    """Write ``HxWx3 uint8`` RGB, ``HxW uint8`` or ``HxW uint16`` as a PNG file."""
    if not isinstance(image, np.ndarray):
        raise ValueError(f"image: expected a numpy array, got {type(image).__name__}")
    _core.write_png(_path(path), image)


def read_opencv_yaml_matrix(path: PathLike, key: str) -> np.ndarray:
    """A numeric entry of an OpenCV FileStorage (YAML/XML/JSON) file as a 2-D float64 array.

    An ``!!opencv-matrix`` keeps its rows x cols, a plain sequence of numbers is ``1 x N``
    and a single number ``1 x 1``.
    """
    if not isinstance(key, str):
        raise ValueError(f"key: expected a string, got {type(key).__name__}")
    return _core.read_opencv_yaml_matrix(_path(path), key)
