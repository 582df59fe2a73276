"""Argument checks shared by the arm's modules."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..geometry import validate_pose


def as_pose(H: npt.ArrayLike, name: str) -> np.ndarray:
    """A 4x4 rigid transform (metres), else ValueError naming ``name``."""
    try:
        A = np.asarray(H, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a 4x4 pose") from None
    if A.shape != (4, 4):
        raise ValueError(f"{name}: expected a 4x4 pose, got shape {A.shape}")
    return validate_pose(A, name)


__all__ = ["as_pose"]
