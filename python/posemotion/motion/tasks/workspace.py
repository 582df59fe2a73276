"""The arm's reachable workspace, as a check on task sequences.

The report's arm reaches a half sphere of 65 cm about its shoulder (section 3.2.3). The
check is applied to every sampled set-point of a sequence, not only to its end poses: a
screw motion between two reachable poses can bulge outside the sphere.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class WorkspaceError(ValueError):
    """A task sequence leaves the workspace."""


@dataclass(frozen=True)
class Workspace:
    """A ball of ``radius`` metres about ``center`` (base frame), optionally cut below ``min_z``."""

    radius: float = 0.65
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    min_z: float | None = None
    #: metres of slack for poses printed to 4 digits (the report's H0 lies exactly at 0.65 m)
    tolerance: float = 1e-4
    _center: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"radius: must be a positive number of metres, got {self.radius!r}")
        c = np.asarray(self.center, dtype=float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ValueError(f"center: expected 3 finite coordinates, got {self.center!r}")
        object.__setattr__(self, "_center", c)

    def violations(self, positions: np.ndarray) -> np.ndarray:
        """Boolean mask of the (N, 3) positions that are outside."""
        p = np.asarray(positions, dtype=float).reshape(-1, 3)
        out = np.linalg.norm(p - self._center, axis=1) > self.radius + self.tolerance
        if self.min_z is not None:
            out |= p[:, 2] < self.min_z - self.tolerance
        return out

    def check_pose(self, H: np.ndarray, name: str) -> None:
        p = np.asarray(H, dtype=float)[:3, 3]
        if self.violations(p[None])[0]:
            dist = float(np.linalg.norm(p - self._center))
            raise WorkspaceError(
                f"{name}: tool position {np.round(p, 4).tolist()} m is outside the workspace "
                f"(distance {dist:.3f} m from the shoulder, reach {self.radius:.3f} m"
                + (f", floor z >= {self.min_z:.3f} m" if self.min_z is not None else "")
                + ")"
            )
