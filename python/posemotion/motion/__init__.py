"""Motion set-points for the arm's impedance controller (report chapter 4, appendix A).

The heavy lifting is in C++ (``cpp/geometry``, ``cpp/motion``); this package is its
public face, with :mod:`~posemotion.motion.setpoints` (sampling and files) and
:mod:`~posemotion.motion.tasks` (task sequences). A motion from ``H_start`` to ``H_end``
(4x4 homogeneous matrices, metres, world frame) follows the screw path

    H(s) = exp(s log(H_end H_start^-1)) H_start,   s in [0, 1],

timed by the time-optimal 7-segment jerk-limited profile on its length (linear motion,
metres) or its angle (pure rotation and screw, radians).

Conventions
-----------
* ``twist(t)`` is ``[angular velocity; linear velocity of the set-point origin]``, both in
  the world frame (the report's ``v = r x w + lambda w``), not the spatial twist's velocity
  of the point at the world origin. ``acceleration(t)`` and ``jerk(t)`` are its time
  derivatives.
* Limits (``MotionLimits``): each value is a float (bound on the norm of the world vector)
  or three floats (bound per world axis). Linear limits hold for ``point``, a point fixed to
  the moving frame and given in it (metres; the set-point origin by default, e.g. the tip of
  a tool or the centre of a grasped cup); angular limits for the frame. During a rotation or
  screw that point moves on its own helix about the screw axis, so its velocity
  ``v + w x r``, acceleration ``a + dw x r + w x (w x r)`` and jerk (``r`` the world vector
  from the origin to the point) are what is bounded. Values must be finite and > 0.
* Linear motions and pure rotations are exactly time-optimal under their limits. Screws
  respect the limits including the centripetal terms of the origin's helix through
  worst-case bounds over the whole path, so they are safe but not always time-optimal
  (``Motion.limits_searched`` tells when those bounds were binding).
* Poses are validated: a rotation orthonormal to within ``ORTHONORMAL_TOLERANCE`` is
  projected onto SO(3); anything else raises ``ValueError`` naming the argument.
* Poses that differ by less than ``MOTION_POSITION_TOLERANCE`` (1e-12 m) and
  ``MOTION_ANGLE_TOLERANCE`` (1e-12 rad) are ``kind == "none"`` (duration 0).
* Times outside ``[0, duration]`` (``[start_time, end_time]`` for a sequence) are clamped:
  the pose is held and velocity, acceleration and jerk are zero. A NaN time raises
  ``ValueError``. Every sampling method takes a float or a 1-D array of times; the loop
  over an array runs in C++.
* Re-planning from a moving state stays on one screw path: ``plan_motion(H_now, H_goal,
  limits, twist=..., acceleration=...)`` plans from a state that moves along the path from
  ``H_now`` to ``H_goal`` (the current path continued to a new end, ahead or behind; a state
  off that path raises ``ValueError`` naming ``twist`` or ``acceleration``),
  ``Motion.replan(t, H_goal)`` does it from the motion's own state at ``t`` and
  ``Motion.stop_at(t)`` is the shortest jerk-limited stop from there. Pose, twist and
  acceleration are continuous with the state and every limit holds. Their time 0 is the
  moment re-planned from; before it they give that (moving) state. The 1-DoF profiles
  under them are ``plan_profile_to_rest`` (time-optimal from ``(p0, v0, a0)`` to a target
  at rest) and ``plan_profile_stop``.
* ``se3_log`` picks the axis sign deterministically exactly at pi (largest component of
  the axis positive); it is continuous for angles in [0, pi).
"""

from __future__ import annotations

from .._core import (
    MOTION_ANGLE_TOLERANCE,
    MOTION_POSITION_TOLERANCE,
    JerkProfile,
    Motion,
    MotionLimits,
    MotionSequence,
    ScrewParameters,
    SoftMotionProfile,
    plan_motion,
    plan_profile_stop,
    plan_profile_to_rest,
)
from . import setpoints, tasks

__all__ = [
    "MOTION_ANGLE_TOLERANCE",
    "MOTION_POSITION_TOLERANCE",
    "JerkProfile",
    "Motion",
    "MotionLimits",
    "MotionSequence",
    "ScrewParameters",
    "SoftMotionProfile",
    "plan_motion",
    "plan_profile_stop",
    "plan_profile_to_rest",
    "setpoints",
    "tasks",
]
