"""What a data set yields: frames with ground-truth poses, and object model information."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from ...geometry import rodrigues

__all__ = ["Frame", "GtPose", "ModelInfo"]


@dataclass(frozen=True, eq=False)
class GtPose:
    """One annotated object instance in a frame."""

    obj_id: int
    T_cam_obj: np.ndarray  # 4x4, metres
    bbox_visib: Optional[Tuple[int, int, int, int]] = None  # x, y, width, height (pixels) of the visible part
    visib_fract: Optional[float] = None  # visible fraction of the projected silhouette
    bbox_obj: Optional[Tuple[int, int, int, int]] = None  # box of the whole projected silhouette


@dataclass(frozen=True, eq=False)
class Frame:
    """One image with its intrinsics and ground truth."""

    image_id: int
    color: np.ndarray  # HxWx3 uint8 RGB
    depth: Optional[np.ndarray]  # HxW uint16 millimetres, or None
    K: np.ndarray  # 3x3
    gt: List[GtPose]


@dataclass(frozen=True, eq=False)
class ModelInfo:
    """Size and symmetries of an object model (metres)."""

    obj_id: int
    diameter: float  # largest distance between two model points
    min_corner: Optional[np.ndarray] = None  # (3,) corner of the axis-aligned box
    size: Optional[np.ndarray] = None  # (3,) extent of the box
    symmetries_discrete: List[np.ndarray] = field(default_factory=list)  # 4x4 transforms S with S(X) = X
    symmetries_continuous: List[Tuple[np.ndarray, np.ndarray]] = field(default_factory=list)  # (unit axis, offset)

    @property
    def is_symmetric(self) -> bool:
        return bool(self.symmetries_discrete or self.symmetries_continuous)

    def symmetry_transforms(self, max_step_fraction: float = 0.01) -> np.ndarray:
        """All symmetry transforms as an (M, 4, 4) array, the identity first.

        A continuous symmetry (rotation about ``axis`` through ``offset``) is sampled
        finely enough that no model point moves more than ``max_step_fraction`` of the
        diameter between samples: a point is at most diameter/2 from the axis, so a step of
        2 * max_step_fraction radians suffices. Discrete and continuous symmetries combine
        as all products (as BOP does for objects with both).
        """
        if not (0 < max_step_fraction <= 1):
            raise ValueError(f"max_step_fraction: expected a fraction in (0, 1], got {max_step_fraction}")
        discrete = [np.eye(4)] + list(self.symmetries_discrete)
        continuous = [np.eye(4)]
        for axis, offset in self.symmetries_continuous:
            n = int(math.ceil(2 * math.pi / (2 * max_step_fraction)))
            for k in range(1, n):
                angle = 2 * math.pi * k / n
                R = rodrigues(axis, angle)
                T = np.eye(4)
                T[:3, :3] = R
                T[:3, 3] = offset - R @ offset  # rotation about the line through `offset`
                continuous.append(T)
        return np.stack([C @ D for C in continuous for D in discrete])
