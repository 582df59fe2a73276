"""A standard pick-and-place task from a camera detection (report chapter 1 goals 3-4)."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from ... import _core
from .sequence import ArmCheck, TaskSequence
from .workspace import Workspace


def plan_pick_and_place(
    T_base_cam: np.ndarray,
    T_cam_obj: np.ndarray,
    T_obj_tool: np.ndarray,
    H_base_tool_start: np.ndarray,
    *,
    place_offset_base: npt.ArrayLike = (0.0, 0.10, 0.0),
    clearance: float = 0.10,
    lift_height: float = 0.05,
    limits: "_core.MotionLimits",
    slow_limits: "_core.MotionLimits | None" = None,
    workspace: Workspace | None = Workspace(),
    rest: float = 2.0,
    arm: Optional[ArmCheck] = None,
    q_start: Any = None,
) -> TaskSequence:
    """Approach, grasp, lift, move and set down an object seen by the camera.

    ``T_base_cam`` is the camera's pose in the robot base frame (extrinsics),
    ``T_cam_obj`` the estimated object pose, ``T_obj_tool`` the grasp (the tool's pose in the
    object frame, tool z pointing into the object). ``limits`` govern the free motions,
    ``slow_limits`` (default: ``limits``) the motions near and with the object.
    ``arm`` (a `posemotion.arm.Arm`, with joint angles ``q_start`` at the start pose or None
    for inverse kinematics): every step is tracked in joint space now, and a step the arm
    cannot follow raises `TaskInfeasibleError` naming it and the reason.
    """
    T_base_obj = _core.validate_pose(np.asarray(T_base_cam, float), "T_base_cam") @ _core.validate_pose(
        np.asarray(T_cam_obj, float), "T_cam_obj"
    )
    slow = limits if slow_limits is None else slow_limits
    place = np.asarray(place_offset_base, dtype=float)
    task = TaskSequence(H_base_tool_start, limits, workspace=workspace, rest=rest, arm=arm, q_start=q_start)
    task.approach(T_base_obj, T_obj_tool, clearance=clearance)
    task.linear_approach(T_base_obj, T_obj_tool, limits=slow)
    task.grasp()
    task.lift(lift_height, limits=slow)
    task.move_by(place, "move", limits=slow)
    task.lift(-lift_height, name="set down", limits=slow)
    task.release()
    task.retreat(clearance, limits=slow)
    if arm is not None:
        task.build()  # tracks every step with the arm; raises TaskInfeasibleError
    return task
