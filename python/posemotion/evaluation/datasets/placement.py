"""Placing objects at rest on a support plane (the scene generator's layout rule).

No physics is simulated. An object rests with one of its ``rest_axes`` (model-frame unit
vectors; by default the six box directions +-x, +-y, +-z) pointing up along the plane's
normal, turned by a uniform angle about the normal, and dropped so that its lowest vertex
touches the plane. That is a stable pose for a box-like object on any face and for an
upright body of revolution; an object rounded on the chosen side could roll away in the
real world, so restrict ``rest_axes`` to the faces an object can stand on.

Footprints: an object occupies the disc on the plane (about its resting point) that holds
its vertices projected onto the plane; the discs of two objects do not overlap, so objects
never intersect. The first object of an image stands at a random plane pixel whose resting
point lies within the distance range of the camera; the others at most ``spread`` from
touching it (their footprint discs' gap), so that they occlude one another.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Mapping, Sequence

import numpy as np

from ...geometry import rodrigues
from ...io.mesh import Mesh

__all__ = ["BOX_AXES", "Placement", "place_objects", "rest_rotation"]

#: The default rest axes: an object may lie on any face of its bounding box.
BOX_AXES = tuple(tuple(float(v) for v in s * np.eye(3)[i]) for i in range(3) for s in (1.0, -1.0))

#: Attempts to find a free footprint for one object before it is left out of the image.
MAX_TRIES = 30


@dataclass(frozen=True)
class Placement:
    """One placed instance: ``T_cam_obj`` (4x4, metres), where it rests on the plane
    (``rest_point``, camera frame, metres) and the radius of its footprint disc."""

    obj_id: int
    T_cam_obj: np.ndarray
    rest_point: np.ndarray
    footprint_radius: float


def rest_rotation(axis_obj: np.ndarray, normal: np.ndarray, spin: float) -> np.ndarray:
    """R_cam_obj turning the model-frame ``axis_obj`` onto the unit ``normal``, then by
    ``spin`` radians about the normal."""
    a = np.asarray(axis_obj, dtype=np.float64)
    a = a / np.linalg.norm(a)
    n = np.asarray(normal, dtype=np.float64)
    k = np.cross(a, n)
    s, c = float(np.linalg.norm(k)), float(np.clip(a @ n, -1.0, 1.0))
    if s > 1e-12:
        R0 = rodrigues(k / s, math.atan2(s, c))
    elif c > 0:
        R0 = np.eye(3)
    else:  # a = -n: half a turn about any axis perpendicular to it
        p = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
        R0 = rodrigues(p / np.linalg.norm(p), math.pi)
    return rodrigues(n, spin) @ R0


def _rest_pose(vertices: np.ndarray, R: np.ndarray, normal: np.ndarray, rest_point: np.ndarray):
    """(T_cam_obj, footprint radius): the model turned by R, centred above ``rest_point``
    with its lowest vertex on the plane through it."""
    V = vertices @ R.T
    height = V @ normal
    centre = V.mean(0)
    centre -= (centre @ normal) * normal  # horizontal centre (in the plane through the origin)
    flat = V - centre - np.outer(height, normal)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = rest_point - centre - height.min() * normal
    return T, float(np.linalg.norm(flat, axis=1).max())


def place_objects(
    meshes: Mapping[int, Mesh],
    obj_ids: Sequence[int],
    normal: np.ndarray,
    rest_points: np.ndarray,
    spread: float,
    rest_axes: Mapping[int, Sequence[Sequence[float]]],
    rng: np.random.Generator,
) -> List[Placement]:
    """Place ``obj_ids`` (in order) at rest on the plane with unit ``normal`` (the module
    doc's rule). ``rest_points`` ((N, 3), metres) are the candidate resting points (plane
    points seen by the camera, within the distance range); an object without a free
    footprint after ``MAX_TRIES`` draws is left out."""
    placed: List[Placement] = []
    to_first = np.zeros(len(rest_points))
    for obj_id in obj_ids:
        axes = rest_axes[obj_id]
        for _ in range(MAX_TRIES):
            axis = np.asarray(axes[int(rng.integers(len(axes)))], dtype=np.float64)
            R = rest_rotation(axis, normal, float(rng.uniform(0.0, 2.0 * math.pi)))
            T, radius = _rest_pose(meshes[obj_id].vertices, R, normal, np.zeros(3))
            if placed:  # within `spread` of touching the first object
                near = np.nonzero(to_first <= placed[0].footprint_radius + radius + spread)[0]
                X = rest_points[near[int(rng.integers(len(near)))]] if len(near) else None
            else:
                X = rest_points[int(rng.integers(len(rest_points)))]
            if X is None or any(np.linalg.norm(X - p.rest_point) < radius + p.footprint_radius for p in placed):
                continue
            T[:3, 3] += X
            placed.append(Placement(int(obj_id), T, X.copy(), radius))
            if len(placed) == 1:
                to_first = np.linalg.norm(rest_points - X, axis=1)
            break
    return placed
