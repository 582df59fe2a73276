"""Checked reading of the numbers in data-set annotation files (errors name the file and the entry)."""

from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from ... import _core


def required(entry: dict, key: str, where: str):
    if not isinstance(entry, dict) or key not in entry:
        raise ValueError(f"{where}: missing '{key}'")
    return entry[key]


def finite_numbers(value, count: int, where: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"{where}: expected {count} numbers") from None
    if arr.size != count or not np.all(np.isfinite(arr)):
        raise ValueError(f"{where}: expected {count} finite numbers, got {np.asarray(value).size}")
    return arr


def camera_matrix(cam: dict, where: str) -> np.ndarray:
    fx, fy, cx, cy = (float(required(cam, k, where)) for k in ("fx", "fy", "cx", "cy"))
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


# LINEMOD-Occluded's annotations are orthonormal only to about 9.4e-3 (object 5 in the
# sample; the median is 2.4e-4), beyond validate_pose's 1e-3 for hand-typed poses. Ground
# truth this close is projected onto SO(3) here; anything further off is an error.
ANNOTATION_ORTHONORMAL_TOLERANCE = 0.02


def annotation_rotation(R: np.ndarray, where: str) -> np.ndarray:
    deviation = float(np.abs(R.T @ R - np.eye(3)).max())
    if deviation > ANNOTATION_ORTHONORMAL_TOLERANCE:
        raise ValueError(f"{where}: not a rotation (max |R^T R - I| = {deviation:.3g})")
    if np.linalg.det(R) < 0:
        raise ValueError(f"{where}: a reflection, not a rotation")
    return _core.project_to_so3(R)  # nearest rotation in the Frobenius norm


def pixel_box(value, where: str) -> Optional[Tuple[int, int, int, int]]:
    if value is None:
        return None
    b = finite_numbers(value, 4, where)
    return (int(b[0]), int(b[1]), int(b[2]), int(b[3]))
