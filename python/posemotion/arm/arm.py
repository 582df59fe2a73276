"""`Arm`: an `ArmModel` with inverse kinematics (`solve_ik`) and set-point tracking (`follow`)."""

from __future__ import annotations

from typing import Optional

import numpy as np
import numpy.typing as npt

from .follow import FollowResult, follow
from .ik import IKResult, solve_ik
from .model import ArmModel


class Arm(ArmModel):
    """A serial arm from URDF through Pinocchio (see `ArmModel`) that solves IK and tracks set-points."""

    def ik(self, H_world_tool: np.ndarray, q_seed: Optional[npt.ArrayLike] = None, **options) -> IKResult:
        """Joint angles that put the tool at ``H_world_tool``: see `posemotion.arm.ik.solve_ik`."""
        return solve_ik(self, H_world_tool, q_seed, **options)

    def follow(self, target, q0: Optional[npt.ArrayLike] = None, **options) -> FollowResult:
        """Track set-points in joint space: see `posemotion.arm.follow.follow`."""
        return follow(self, target, q0, **options)


__all__ = ["Arm"]
