"""The report's bottle-pouring example (section 4.4.1) as a task.

Motion 1 (H0-H1) is a screw with pitch 0, limited by its linear velocity; motion 2
(H1-H2) a screw limited by its angular velocity; motion 3 (H2-H3) the linear approach to
the bottle; motion 4 (H3-H4) lifts it with per-axis linear limits; motion 5 (H4-H5) pours
it, a pure rotation with per-axis angular limits. The velocity limits are the report's
(section 4.4.2); it gives no acceleration or jerk limits, so the ones here are chosen to
be gentle for a care robot and are stated in `BOTTLE_LIMITS`.

Workspace: all six poses lie within the report's 65 cm reach (H0 exactly on it), but the
screw of motion 2 bulges to 0.661 m from the shoulder on its way (the path, not only its
ends, is checked). The report could not see this; `bottle_pouring_task` therefore uses a
70 cm ball by default, and `bottle_pouring_task(workspace=Workspace(0.65))` is rejected.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from ... import _core
from .sequence import ArmCheck, TaskSequence
from .workspace import Workspace

#: The report's six tool poses H0..H5 (H_world_tool in the robot base (shoulder) frame,
#: metres), as printed in the report: four digits, so H1 is orthonormal only to about 4e-5.
BOTTLE_POSES: dict[str, np.ndarray] = {
    "H0": np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.65], [0, 0, 0, 1]], dtype=float),
    "H1": np.array([[0.2334, 0, -0.9724, 0.632], [0, 1, 0, 0], [0.9724, 0, 0.2334, -0.1517], [0, 0, 0, 1]]),
    "H2": np.array([[1, 0, 0, 0.15], [0, 0, -1, 0.4], [0, 1, 0, -0.32], [0, 0, 0, 1]], dtype=float),
    "H3": np.array([[1, 0, 0, 0.15], [0, 0, -1, 0.46], [0, 1, 0, -0.32], [0, 0, 0, 1]], dtype=float),
    "H4": np.array([[1, 0, 0, 0.15], [0, 0, -1, 0.5], [0, 1, 0, -0.3], [0, 0, 0, 1]], dtype=float),
    "H5": np.array([[0, -1, 0, 0.15], [0, 0, -1, 0.5], [1, 0, 0, -0.3], [0, 0, 0, 1]], dtype=float),
}


def _limits(v, w, a=0.5, j=2.0, alpha=1.0, jerk_w=5.0):
    return _core.MotionLimits(
        linear_velocity=v,
        linear_acceleration=a,
        linear_jerk=j,
        angular_velocity=w,
        angular_acceleration=alpha,
        angular_jerk=jerk_w,
    )


#: Limits per motion: velocities from the report, accelerations and jerks chosen here.
BOTTLE_LIMITS: dict[str, "_core.MotionLimits"] = {
    "screw to side": _limits(v=0.2, w=1.0),  # motion 1: w limited by v to 0.3077
    "screw to pre-grasp": _limits(v=2.0, w=0.5),  # motion 2: w at its 0.5 limit
    "linear approach": _limits(v=0.05, w=0.5, a=0.2, j=1.0),  # motion 3
    "lift": _limits(v=[0.03, 0.06, 0.02], w=0.5, a=0.1, j=0.5),  # motion 4: z at its 0.02 limit
    "pour": _limits(v=0.05, w=[0.2, 0.3, 0.4], alpha=0.5, jerk_w=2.0),  # motion 5: 0.3 rad/s about y
}


#: Reach that admits the report's example: its motion 2 bulges to 0.661 m (see above).
BOTTLE_WORKSPACE = Workspace(radius=0.70)


def bottle_pouring_task(
    rest: float = 2.0,
    workspace: Workspace | None = BOTTLE_WORKSPACE,
    arm: Optional[ArmCheck] = None,
    q_start: Any = None,
) -> TaskSequence:
    """H0 -> H1 -> ... -> H5 with the report's limits and a grasp after the linear approach.

    ``arm``: `TaskSequence.build` also tracks the task in joint space (see `TaskSequence`);
    ``posemotion.arm.BOTTLE_H_WORLD_BASE`` places a Panda where it can.
    """
    P = BOTTLE_POSES
    names = list(BOTTLE_LIMITS)
    task = TaskSequence(P["H0"], BOTTLE_LIMITS[names[0]], workspace=workspace, rest=rest, arm=arm, q_start=q_start)
    for name, key in zip(names, ["H1", "H2", "H3", "H4", "H5"]):
        task.move_to(name, P[key], limits=BOTTLE_LIMITS[name])
        if name == "linear approach":
            task.grasp()
    return task
