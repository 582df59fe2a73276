"""`TaskSequence`: build a robot task step by step, then get its `MotionSequence`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Protocol, Sequence

import numpy as np

from ... import _core
from .workspace import Workspace, WorkspaceError


@dataclass(frozen=True)
class TaskStep:
    """One motion of a task: to ``H_base_tool`` under ``limits``, then rest ``rest`` seconds."""

    name: str
    H_base_tool: np.ndarray
    limits: "_core.MotionLimits"
    rest: float


@dataclass(frozen=True)
class TaskEvent:
    """Something the controller does while the set-point rests (close or open the gripper)."""

    name: str
    after_step: str
    time: float  # seconds, on the sequence's clock


class TaskInfeasibleError(ValueError):
    """The arm cannot follow a task's set-points; the message names the step and the reason."""


class ArmCheck(Protocol):
    """What a task needs of an arm model (`posemotion.arm.Arm`): tracking with a feasibility report."""

    def follow(self, target: Any, q0: Any = None, *, steps: Optional[Sequence[str]] = None) -> Any: ...


def _translation(d: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = d
    return T


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    xi = np.zeros(6)
    xi[:3] = axis * angle
    return _core.se3_exp(xi)


class TaskSequence:
    """Tool poses in the robot base frame, composed into a `posemotion.MotionSequence`.

    Every step method appends one motion from the current tool pose and returns ``self``
    so that steps chain. ``limits=None`` uses the sequence's default limits; ``rest=None``
    the default rest (seconds the set-point is held after the motion, appendix A: the
    impedance-controlled arm lags its set-point). Gripper actions (`grasp`, `release`) add
    no motion: they lengthen the rest after the previous step and are reported as events.

    ``arm`` (a `posemotion.arm.Arm`): `build` also tracks the set-points with the arm from
    joint angles ``q_start`` (None: inverse kinematics of the start pose) and raises
    `TaskInfeasibleError` naming the first step that it cannot follow and why; the joint
    trajectory and its report are then `arm_result`.
    """

    def __init__(
        self,
        H_base_tool_start: np.ndarray,
        limits: "_core.MotionLimits",
        *,
        workspace: Workspace | None = Workspace(),
        rest: float = 2.0,
        start_time: float = 0.0,
        arm: Optional[ArmCheck] = None,
        q_start: Any = None,
    ):
        self.H_start = _core.validate_pose(np.asarray(H_base_tool_start, dtype=float), "H_base_tool_start")
        if not isinstance(limits, _core.MotionLimits):
            raise ValueError("limits: expected a posemotion.MotionLimits")
        self._check_rest(rest, "rest")
        self.default_limits = limits
        self.default_rest = float(rest)
        self.start_time = float(start_time)
        self.workspace = workspace
        if arm is not None and not callable(getattr(arm, "follow", None)):
            raise ValueError("arm: expected a posemotion.arm.Arm (an object with a follow method)")
        self.arm = arm
        self.q_start = q_start
        #: the arm's `FollowResult` of the last `build` (None without an arm)
        self.arm_result: Any = None
        self._arm_key: Any = None
        self.steps: list[TaskStep] = []
        self._extra_rest: list[float] = []  # gripper time added to each step's rest
        self._events: list[tuple[str, int]] = []  # (name, index of the step it follows)
        if workspace is not None:
            workspace.check_pose(self.H_start, "start")

    @staticmethod
    def _check_rest(rest: float, name: str) -> None:
        if not (np.isfinite(rest) and rest >= 0):
            raise ValueError(f"{name}: rest must be a finite number of seconds >= 0, got {rest!r}")

    # -- the current pose ---------------------------------------------------------------
    @property
    def current(self) -> np.ndarray:
        """The tool pose at the end of the last step (H_base_tool, metres)."""
        return self.steps[-1].H_base_tool.copy() if self.steps else self.H_start.copy()

    # -- steps ------------------------------------------------------------------------------
    def move_to(self, name: str, H_base_tool: np.ndarray, limits=None, rest: float | None = None) -> "TaskSequence":
        """A motion to an absolute tool pose (screw, linear or pure rotation as it comes)."""
        if not name or any(s.name == name for s in self.steps):
            raise ValueError(f"name: step names must be non-empty and unique, got {name!r}")
        H = _core.validate_pose(np.asarray(H_base_tool, dtype=float), name)
        if self.workspace is not None:
            self.workspace.check_pose(H, name)
        lim = self.default_limits if limits is None else limits
        if not isinstance(lim, _core.MotionLimits):
            raise ValueError(f"{name}: limits must be a posemotion.MotionLimits")
        r = self.default_rest if rest is None else float(rest)
        self._check_rest(r, f"{name}.rest")
        self.steps.append(TaskStep(name, H, lim, r))
        self._extra_rest.append(0.0)
        return self

    def approach(
        self,
        T_base_obj: np.ndarray,
        T_obj_tool: np.ndarray,
        clearance: float = 0.10,
        name: str = "approach",
        limits=None,
        rest: float | None = None,
    ) -> "TaskSequence":
        """To the pre-grasp pose: the grasp pose backed off ``clearance`` metres along the tool's -z."""
        if not (np.isfinite(clearance) and clearance >= 0):
            raise ValueError(f"clearance: must be >= 0 metres, got {clearance!r}")
        H_grasp = self._grasp_pose(T_base_obj, T_obj_tool)
        return self.move_to(name, H_grasp @ _translation(np.array([0.0, 0.0, -clearance])), limits, rest)

    def linear_approach(
        self,
        T_base_obj: np.ndarray,
        T_obj_tool: np.ndarray,
        name: str = "linear approach",
        limits=None,
        rest: float | None = None,
    ) -> "TaskSequence":
        """Straight to the grasp pose, keeping the current orientation if it already matches."""
        H_grasp = self._grasp_pose(T_base_obj, T_obj_tool)
        return self.move_to(name, H_grasp, limits, rest)

    def grasp(self, duration: float = 1.0, name: str = "close gripper") -> "TaskSequence":
        """Hold the set-point ``duration`` seconds more while the gripper closes."""
        return self._gripper_event(name, duration)

    def release(self, duration: float = 1.0, name: str = "open gripper") -> "TaskSequence":
        """Hold the set-point ``duration`` seconds more while the gripper opens."""
        return self._gripper_event(name, duration)

    def lift(self, height: float, name: str = "lift", limits=None, rest: float | None = None) -> "TaskSequence":
        """Straight up (base +z) by ``height`` metres."""
        return self.move_by(np.array([0.0, 0.0, height]), name, limits, rest)

    def move_by(self, offset_base: np.ndarray, name: str, limits=None, rest: float | None = None) -> "TaskSequence":
        """A linear motion by an offset in the base frame (metres), orientation kept."""
        d = np.asarray(offset_base, dtype=float)
        if d.shape != (3,) or not np.all(np.isfinite(d)):
            raise ValueError(f"{name}: offset must be 3 finite numbers (metres)")
        return self.move_to(name, _translation(d) @ self.current, limits, rest)

    def rotate(
        self, axis_base: np.ndarray, angle: float, name: str = "rotate", limits=None, rest: float | None = None
    ) -> "TaskSequence":
        """A pure rotation of the tool about its own origin, about a base-frame axis (radians)."""
        w = np.asarray(axis_base, dtype=float)
        if w.shape != (3,) or not np.all(np.isfinite(w)) or np.linalg.norm(w) == 0:
            raise ValueError(f"{name}: axis must be a non-zero 3-vector")
        if not np.isfinite(angle):
            raise ValueError(f"{name}: angle must be finite (radians)")
        H = self.current
        R = _axis_angle(w / np.linalg.norm(w), float(angle))[:3, :3]
        H_new = H.copy()
        H_new[:3, :3] = R @ H[:3, :3]
        return self.move_to(name, H_new, limits, rest)

    def retreat(
        self, distance: float = 0.10, name: str = "retreat", limits=None, rest: float | None = None
    ) -> "TaskSequence":
        """Back along the tool's -z axis by ``distance`` metres."""
        return self.move_to(name, self.current @ _translation(np.array([0.0, 0.0, -distance])), limits, rest)

    # -- result ------------------------------------------------------------------------------
    def build(self, samples_per_motion: int = 200) -> "_core.MotionSequence":
        """The `MotionSequence` through all steps; raises `WorkspaceError` if any set-point leaves the workspace."""
        if not self.steps:
            raise ValueError("steps: a task needs at least one motion step")
        poses = [self.H_start] + [s.H_base_tool for s in self.steps]
        limits = [s.limits for s in self.steps]
        rests = [s.rest + extra for s, extra in zip(self.steps[:-1], self._extra_rest[:-1])]
        seq = _core.MotionSequence(poses, limits, rest=rests, start_time=self.start_time)
        if self.workspace is not None:
            for step, motion, t0 in zip(self.steps, seq.motions, seq.start_times):
                t = t0 + np.linspace(0.0, motion.duration, samples_per_motion)
                bad = self.workspace.violations(seq.pose(t)[:, :3, 3])
                if bad.any():
                    k = int(np.argmax(bad))
                    raise WorkspaceError(
                        f"{step.name}: the path leaves the workspace at t = {t[k]:.3f} s "
                        f"(tool at {np.round(seq.pose(t[k])[:3, 3], 4).tolist()} m)"
                    )
        if self.arm is not None:
            self._check_arm(seq, rests)
        return seq

    def _check_arm(self, seq: "_core.MotionSequence", rests: list[float]) -> None:
        key = (tuple(s.name for s in self.steps), tuple(rests))
        if self._arm_key != key:  # the same task is tracked once, however often it is built
            self.arm_result = self.arm.follow(seq, self.q_start, steps=[s.name for s in self.steps])  # type: ignore[union-attr]
            self._arm_key = key
        report = self.arm_result.feasibility
        if not report.ok:
            raise TaskInfeasibleError(f"the arm cannot follow the task: {report.message}")

    def events(self, seq: "_core.MotionSequence") -> list[TaskEvent]:
        """Gripper events with their times on ``seq``'s clock (at the start of the held rest)."""
        out = []
        for name, idx in self._events:
            t = seq.start_times[idx] + seq.motions[idx].duration
            out.append(TaskEvent(name, self.steps[idx].name, float(t)))
        return out

    def step_times(self, seq: "_core.MotionSequence") -> dict[str, tuple[float, float]]:
        """Start and end time (seconds) of every step's motion on ``seq``'s clock."""
        return {
            s.name: (float(t0), float(t0 + m.duration)) for s, m, t0 in zip(self.steps, seq.motions, seq.start_times)
        }

    # -- helpers -------------------------------------------------------------------------------
    def _grasp_pose(self, T_base_obj: np.ndarray, T_obj_tool: np.ndarray) -> np.ndarray:
        T_bo = _core.validate_pose(np.asarray(T_base_obj, dtype=float), "T_base_obj")
        T_ot = _core.validate_pose(np.asarray(T_obj_tool, dtype=float), "T_obj_tool")
        return T_bo @ T_ot

    def _gripper_event(self, name: str, duration: float) -> "TaskSequence":
        if not self.steps:
            raise ValueError(f"{name}: a gripper action needs a motion before it")
        self._check_rest(duration, f"{name}.duration")
        self._extra_rest[-1] += float(duration)
        self._events.append((name, len(self.steps) - 1))
        return self


__all__ = ["ArmCheck", "TaskEvent", "TaskInfeasibleError", "TaskSequence", "TaskStep", "WorkspaceError"]
