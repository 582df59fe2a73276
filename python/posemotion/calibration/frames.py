"""A folder of RGB-D frames for registration.

Layout (as a BOP scene): ``rgb/`` (or ``color/``) holds the colour images (PNG or JPEG),
``depth/`` the depth images (16-bit PNG, millimetres) with the same file stems. Frames are
taken in the order of their names; ``depth/`` may be missing (then every depth is None).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator, List, Optional, Tuple, Union

import numpy as np

from ..io import read_color, read_depth

__all__ = ["FrameFolder"]

COLOR_SUFFIXES = (".png", ".jpg", ".jpeg")


class FrameFolder:
    """The frames of a folder (module doc) as ``(name, color, depth or None)``, read lazily."""

    def __init__(self, path: Union[str, "os.PathLike[str]"]):
        root = Path(path)
        if not root.is_dir():
            raise ValueError(f"{root}: no such folder of frames")
        color_dir = next((root / d for d in ("rgb", "color") if (root / d).is_dir()), None)
        if color_dir is None:
            raise ValueError(f"{root}: expected a rgb/ (or color/) folder of colour images")
        self.root = root
        self.colors: List[Path] = sorted(p for p in color_dir.iterdir() if p.suffix.lower() in COLOR_SUFFIXES)
        if not self.colors:
            raise ValueError(f"{color_dir}: no colour images (.png, .jpg)")
        depth_dir = root / "depth"
        self.depths: List[Optional[Path]] = []
        for c in self.colors:
            d = depth_dir / f"{c.stem}.png"
            self.depths.append(d if d.is_file() else None)

    @property
    def has_depth(self) -> bool:
        return all(d is not None for d in self.depths)

    def __len__(self) -> int:
        return len(self.colors)

    def __iter__(self) -> Iterator[Tuple[str, np.ndarray, Optional[np.ndarray]]]:
        for c, d in zip(self.colors, self.depths):
            yield c.stem, read_color(c), (read_depth(d) if d is not None else None)
