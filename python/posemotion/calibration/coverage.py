"""The part of the view hemisphere that registered template sets cover, and the orientation
error the report's solid-angle model predicts for it (sections 3.4.2-3.4.3).

A registered set stands for the viewing direction (object -> camera, object frame) of its
frame. The covered solid angle is estimated on a dense Fibonacci sampling of the hemisphere
above the board (the object's +z is up): a sample is covered when a registered direction
lies within ``cap_deg`` of it. The predicted error is eq. 3.25 over that solid angle,
``arccos(1 - Omega / (2 pi N))`` (:func:`posemotion.render.solid_angle.accuracy_for_templates`).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..render.solid_angle import HEMISPHERE, accuracy_for_templates
from ..render.views import view_directions

__all__ = ["ViewCoverage", "hemisphere_samples"]

#: Samples of the hemisphere behind the covered solid angle.
SAMPLES = 4000


def hemisphere_samples(n: int = SAMPLES) -> np.ndarray:
    """(n, 3) unit directions spread evenly over the upper hemisphere (z >= 0), a Fibonacci spiral."""
    k = np.arange(n) + 0.5
    z = 1.0 - k / n
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    r = np.sqrt(1.0 - z**2)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)


class ViewCoverage:
    """Viewing directions of registered sets (module doc); ``cap_deg`` is the angular radius
    a set is taken to cover."""

    def __init__(self, cap_deg: float = 10.0):
        if not (0.0 < cap_deg < 90.0):
            raise ValueError(f"cap_deg: expected degrees in (0, 90), got {cap_deg!r}")
        self.cap_deg = float(cap_deg)
        self._dirs: list = []
        self._samples = hemisphere_samples()

    def add(self, T_cam_obj: np.ndarray) -> None:
        """Record the view of a registered set (its T_cam_obj, object z up)."""
        self._dirs.append(view_directions(np.asarray(T_cam_obj, dtype=np.float64)[None])[0])

    @property
    def directions(self) -> np.ndarray:
        """(N, 3) unit viewing directions of the registered sets."""
        return np.array(self._dirs).reshape(-1, 3)

    def __len__(self) -> int:
        return len(self._dirs)

    def covered(self) -> np.ndarray:
        """Boolean mask over :func:`hemisphere_samples` of the covered samples."""
        if not self._dirs:
            return np.zeros(len(self._samples), bool)
        cos = self._samples @ self.directions.T
        return cos.max(axis=1) >= math.cos(math.radians(self.cap_deg))

    @property
    def solid_angle(self) -> float:
        """Covered part of the hemisphere in steradians."""
        return HEMISPHERE * float(self.covered().mean())

    def predicted_error_deg(self, n_sets: Optional[int] = None) -> float:
        """Largest orientation error (degrees) of ``n_sets`` (default: the registered ones)
        spread uniformly over the covered solid angle (eq. 3.25); NaN with nothing covered."""
        n = len(self) if n_sets is None else int(n_sets)
        omega = self.solid_angle
        if n < 1 or omega <= 0.0:
            return float("nan")
        return math.degrees(accuracy_for_templates(n, solid_angle=min(omega, 2.0 * math.pi * n)))
