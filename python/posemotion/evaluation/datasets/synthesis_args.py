"""Checks of :func:`~posemotion.evaluation.datasets.synthesize_scenes`' arguments; each
problem raises ``ValueError`` naming the argument."""

from __future__ import annotations

import math
import numbers
from pathlib import Path
from typing import Dict, List, Mapping, Tuple

import numpy as np

from ...io.mesh import Mesh
from .backgrounds import Background, bundled_backgrounds
from .bop import _model_info
from .placement import BOX_AXES


def interval(value, name: str, low: float, high: float, unit: str = "") -> Tuple[float, float]:
    """(lo, hi) from a number (lo = hi) or a pair, with low <= lo <= hi <= high."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        value = (value, value)
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number or a (min, max) pair, got {value!r}") from None
    where = f"[{low:g}, {high:g}]" + (f" {unit}" if unit else "")
    if not (math.isfinite(lo) and math.isfinite(hi) and low <= lo <= hi <= high):
        raise ValueError(f"{name}: expected min <= max within {where}, got {value!r}")
    return lo, hi


def checked_meshes(meshes) -> Dict[int, Mesh]:
    if not isinstance(meshes, Mapping) or not meshes:
        raise ValueError(
            f"meshes: expected a non-empty mapping {{obj_id: posemotion.Mesh}}, got {type(meshes).__name__}"
        )
    out = {}
    for k, m in meshes.items():
        if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1:
            raise ValueError(f"meshes: object ids must be positive integers (BOP), got {k!r}")
        if not isinstance(m, Mesh):
            raise ValueError(f"meshes: object {k} is a {type(m).__name__}, not a posemotion.Mesh")
        if len(m.faces) == 0:
            raise ValueError(f"meshes: object {k} has no faces")
        out[int(k)] = m
    return out


def checked_rest_axes(rest_axes, ids) -> Dict[int, List[np.ndarray]]:
    given = {} if rest_axes is None else rest_axes
    if not isinstance(given, Mapping):
        raise ValueError(f"rest_axes: expected a mapping {{obj_id: [axis, ...]}}, got {type(given).__name__}")
    unknown = sorted(set(given) - set(ids))
    if unknown:
        raise ValueError(f"rest_axes: objects {unknown} are not in meshes")
    out = {}
    for obj_id in ids:
        axes = given.get(obj_id, BOX_AXES)
        try:
            arr = np.asarray(axes, dtype=np.float64).reshape(-1, 3)
        except (TypeError, ValueError):
            raise ValueError(f"rest_axes: object {obj_id}: expected model-frame 3-vectors, got {axes!r}") from None
        norms = np.linalg.norm(arr, axis=1)
        if len(arr) == 0 or not np.all(np.isfinite(arr)) or np.any(norms < 1e-9):
            raise ValueError(f"rest_axes: object {obj_id}: expected finite non-zero 3-vectors, got {axes!r}")
        out[obj_id] = list(arr / norms[:, None])
    return out


def checked_symmetries(symmetries, ids) -> Dict[int, dict]:
    given = {} if symmetries is None else symmetries
    if not isinstance(given, Mapping):
        raise ValueError(f"symmetries: expected a mapping {{obj_id: models_info entry}}, got {type(given).__name__}")
    out = {}
    for obj_id, entry in given.items():
        if obj_id not in ids:
            raise ValueError(f"symmetries: object {obj_id!r} is not in meshes")
        keys = {"symmetries_discrete", "symmetries_continuous"}
        if not isinstance(entry, Mapping) or not set(entry) <= keys:
            raise ValueError(f"symmetries: object {obj_id}: expected only the keys {sorted(keys)} (BOP, millimetres)")
        _model_info(obj_id, {"diameter": 1.0, **entry}, f"symmetries: object {obj_id}")  # checks the numbers
        out[int(obj_id)] = {k: entry[k] for k in sorted(entry)}
    return out


def checked_backgrounds(backgrounds) -> List[Background]:
    items = bundled_backgrounds() if backgrounds is None else list(backgrounds)
    if not items:
        raise ValueError("backgrounds: expected at least one Background")
    for i, b in enumerate(items):
        if not isinstance(b, Background):
            raise ValueError(f"backgrounds[{i}]: expected a Background (see read_backgrounds), got {type(b).__name__}")
    return items


def checked_output(output, overwrite: bool) -> Path:
    try:
        root = Path(output)
    except TypeError:
        raise ValueError(f"output: expected a folder path, got {type(output).__name__}") from None
    if root.exists() and not root.is_dir():
        raise ValueError(f"output: {root} exists and is not a folder")
    if root.is_dir() and any(root.iterdir()) and not overwrite:
        raise ValueError(f"output: {root} is not empty (pass overwrite=True to write into it)")
    return root
