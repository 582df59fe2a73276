"""Where the Panda stands for the report's tasks, and the report's tool frame on its gripper.

The report's tasks are written in the arm's shoulder frame (x forward, z up) for an arm that
hangs from its shoulder like a human arm: the bottle example starts with the hand 65 cm
below the shoulder. The Panda's shoulder is its second joint, `PANDA_SHOULDER_HEIGHT` above
its base on the first joint's axis. `hanging_at_shoulder` mounts the Panda upside down with
that joint at the shoulder's origin, the base above it and the base's x axis forward, as a
ceiling- or torso-mounted arm is.

Hung at the shoulder, the Panda reaches the demo's task but not the start of the report's
bottle example: H0 and H1 lie 0.65 m from the shoulder with the hand pointing away from it,
and no joint angles within the Panda's limits put its tool there (inverse kinematics ends
0.13 m and 0.07 m off). Over a search of upright and hanging mounts, the bottle task is
followed with every margin by an upright Panda standing 15 cm behind and 40 cm to the left
of the shoulder, its shoulder joint level with the report's and its base x axis facing right
(towards the task): `BOTTLE_H_WORLD_BASE`.

The report's tool frame points its z axis back from the hand towards the wrist (the
approach is along -z: see the bottle example's linear approach), the Panda's TCP frame
points z out of the gripper; `T_TCP_REPORT_TOOL` turns one into the other (a half turn about
x).
"""

from __future__ import annotations

import numpy as np

#: Height of the Panda's second joint (its shoulder) above its base, metres (the URDF's joint1 origin).
PANDA_SHOULDER_HEIGHT = 0.333

#: The report's tool frame on the Panda's TCP frame: a half turn about x (z reversed).
T_TCP_REPORT_TOOL = np.diag([1.0, -1.0, -1.0, 1.0])


#: H_world_base of the Panda for the report's bottle example (see above), metres.
BOTTLE_H_WORLD_BASE = np.array(
    [[0.0, 1.0, 0.0, -0.15], [-1.0, 0.0, 0.0, 0.40], [0.0, 0.0, 1.0, -PANDA_SHOULDER_HEIGHT], [0.0, 0.0, 0.0, 1.0]]
)


def hanging_at_shoulder(shoulder_height: float = PANDA_SHOULDER_HEIGHT) -> np.ndarray:
    """H_world_base of an upside-down Panda whose shoulder joint is at the world origin."""
    H = np.diag([1.0, -1.0, -1.0, 1.0])  # base z down, base x forward
    H[2, 3] = float(shoulder_height)
    return H


__all__ = ["BOTTLE_H_WORLD_BASE", "PANDA_SHOULDER_HEIGHT", "T_TCP_REPORT_TOOL", "hanging_at_shoulder"]
