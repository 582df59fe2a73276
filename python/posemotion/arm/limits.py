"""Joint limits of an arm: position (rad or m), velocity and acceleration, one value per joint."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional

import numpy as np
import numpy.typing as npt


def _vector(value: npt.ArrayLike, n: int, name: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {n} numbers") from None
    if v.ndim == 0:
        v = np.full(n, float(v))
    if v.shape != (n,) or np.isnan(v).any():
        raise ValueError(f"{name}: expected {n} numbers (one per joint), got shape {v.shape}")
    return v.copy()


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Per-joint bounds: ``lower`` < ``upper`` (rad), ``velocity`` and ``acceleration`` > 0.

    ``acceleration`` is ``inf`` for a joint whose limit is unknown (URDF carries none); such a
    joint's acceleration is reported but never counted as a failure.
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def __post_init__(self) -> None:
        n = len(np.atleast_1d(self.lower))
        for name in ("lower", "upper", "velocity", "acceleration"):
            object.__setattr__(self, name, _vector(getattr(self, name), n, name))
        if not np.all(self.lower < self.upper):
            raise ValueError(
                f"lower, upper: every lower limit must be below its upper limit, got {self.lower}, {self.upper}"
            )
        for name in ("velocity", "acceleration"):
            if not np.all(getattr(self, name) > 0):
                raise ValueError(f"{name}: limits must be > 0, got {getattr(self, name)}")

    def __len__(self) -> int:
        return len(self.lower)

    def overridden(
        self,
        *,
        lower: Optional[npt.ArrayLike] = None,
        upper: Optional[npt.ArrayLike] = None,
        velocity: Optional[npt.ArrayLike] = None,
        acceleration: Optional[npt.ArrayLike] = None,
    ) -> "JointLimits":
        """A copy with the given bounds replaced (a number applies to every joint)."""
        n = len(self)
        changes = {
            k: _vector(v, n, k)
            for k, v in (("lower", lower), ("upper", upper), ("velocity", velocity), ("acceleration", acceleration))
            if v is not None
        }
        return replace(self, **changes)

    def margin(self, q: np.ndarray) -> np.ndarray:
        """Distance of each joint of ``q`` ((..., n)) to its nearer position limit (negative outside)."""
        q = np.asarray(q, dtype=float)
        return np.minimum(q - self.lower, self.upper - q)


__all__ = ["JointLimits"]
