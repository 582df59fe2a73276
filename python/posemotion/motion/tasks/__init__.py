"""Robot task sequences: named tool poses composed into a `posemotion.MotionSequence`.

A task is written in the robot base frame (the report's shoulder frame): the object's
pose comes from the camera (``T_base_obj = T_base_cam @ T_cam_obj``), the grasp from the
object's model (``T_obj_tool``), and every step adds one motion with its own limits
(report chapter 4, appendix A). See `TaskSequence` and `plan_pick_and_place`.
"""

from __future__ import annotations

from .bottle import BOTTLE_LIMITS, BOTTLE_POSES, BOTTLE_WORKSPACE, bottle_pouring_task
from .pick import plan_pick_and_place
from .sequence import ArmCheck, TaskEvent, TaskInfeasibleError, TaskSequence, TaskStep
from .workspace import Workspace, WorkspaceError

__all__ = [
    "BOTTLE_LIMITS",
    "BOTTLE_POSES",
    "BOTTLE_WORKSPACE",
    "ArmCheck",
    "TaskEvent",
    "TaskInfeasibleError",
    "TaskSequence",
    "TaskStep",
    "Workspace",
    "WorkspaceError",
    "bottle_pouring_task",
    "plan_pick_and_place",
]
