"""Joint-space checks of set-points on a real arm model (Pinocchio): IK and tracking.

`load` builds one of the arms that ``example-robot-data`` ships (the 7-joint Franka Panda,
the 6-joint Kinova Jaco and UR5) and `Arm.from_urdf` any other; `Arm.ik` solves inverse
kinematics within the joint limits; `Arm.follow` tracks a `posemotion.MotionSequence` (or
sampled `SetPoints`) at the set-point rate and returns the joint trajectory with a
`Feasibility` report: tracking error, joint-limit margins, joint speed and acceleration
against their limits, manipulability and self-collision, each failure with the step and
time where it first happens.

Needs the optional extra: ``pip install 'posemotion[arm]'`` (PyPI ``pin`` and
``example-robot-data``); without it, importing this package raises ImportError saying so.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ._pin import INSTALL_HINT, pin
from .arm import Arm
from .feasibility import Failure, Feasibility
from .follow import FollowResult, JointTrajectory, follow
from .ik import IKResult, solve_ik
from .limits import JointLimits
from .model import ArmModel
from .placement import BOTTLE_H_WORLD_BASE, PANDA_SHOULDER_HEIGHT, T_TCP_REPORT_TOOL, hanging_at_shoulder
from .robots import ROBOTS, acceleration_limits, robot_files


def load(
    name: str = "panda",
    *,
    H_world_base: Optional[np.ndarray] = None,
    T_frame_tool: Optional[np.ndarray] = None,
) -> Arm:
    """One of the arms of `ROBOTS` (``"panda"``, ``"kinova"``, ``"ur5"``) from example-robot-data.

    ``H_world_base``: where its base stands in the world (task) frame (default: at the world
    origin); ``T_frame_tool``: the tool frame on the robot's flange or gripper frame
    (default: that frame itself, for the Panda the centre between its fingertips).
    """
    files = robot_files(name)
    spec = ROBOTS[name.lower()] if isinstance(name, str) and name.lower() in ROBOTS else None
    if spec is None:
        raise ValueError(f"name: expected one of {', '.join(ROBOTS)}, got {name!r}")
    return Arm.from_urdf(
        files.urdf,
        spec.tool_frame,
        files.srdf,
        package_dirs=[files.package_dir],
        T_frame_tool=T_frame_tool,
        H_world_base=H_world_base,
        acceleration=acceleration_limits(name),
        name=name.lower(),
    )


__all__ = [
    "BOTTLE_H_WORLD_BASE",
    "INSTALL_HINT",
    "PANDA_SHOULDER_HEIGHT",
    "ROBOTS",
    "T_TCP_REPORT_TOOL",
    "Arm",
    "ArmModel",
    "Failure",
    "Feasibility",
    "FollowResult",
    "IKResult",
    "JointLimits",
    "JointTrajectory",
    "follow",
    "hanging_at_shoulder",
    "load",
    "pin",
    "robot_files",
    "solve_ik",
]
