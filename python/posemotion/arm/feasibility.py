"""`Feasibility`: what `Arm.follow` found along a joint trajectory, and where it first failed.

Each check has one bound: tracking error (position, metres; rotation, radians), the margin of
each joint to its position limits (rad), joint speed and acceleration against their limits,
Yoshikawa's manipulability (a singularity makes it 0) and self-collision. A failure names
the check, the joint or bodies, the value against its bound, and the step of the task (a
motion or the rest after it) and the time where it first happens.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np


@dataclass(frozen=True)
class Failure:
    """The first sample where one check fails."""

    kind: str  # "unreachable", "tracking", "joint limit", "velocity", "acceleration", "singularity", "self-collision"
    step: str  # the task step (motion name, "rest after ...") that contains the sample
    time: float  # seconds, on the set-points' clock
    sample: int  # index into the trajectory
    value: float
    limit: float
    joint: Optional[str] = None
    detail: str = ""

    @property
    def message(self) -> str:
        """One line: step, what, value against bound, time."""
        return f"{self.step}: {self.detail} at t = {self.time:.3f} s"


@dataclass(frozen=True, eq=False)
class Feasibility:
    """The report of `Arm.follow`; ``ok`` when no check failed.

    Per joint (arrays in `joint_names` order): ``limit_margin`` is the least distance to a
    position limit (rad), ``peak_velocity`` and ``peak_acceleration`` the largest magnitudes
    (rad/s, rad/s^2) against ``velocity_limit`` and ``acceleration_limit`` (inf: unchecked).
    """

    joint_names: List[str]
    max_position_error: float
    max_rotation_error: float
    limit_margin: np.ndarray
    limit_margin_time: np.ndarray
    peak_velocity: np.ndarray
    velocity_limit: np.ndarray
    peak_velocity_time: np.ndarray
    peak_acceleration: np.ndarray
    acceleration_limit: np.ndarray
    peak_acceleration_time: np.ndarray
    min_manipulability: float
    min_manipulability_time: float
    collision_samples: int  # how many samples were checked for self-collision
    collision: Optional[Tuple[str, str]]  # the first pair in contact, if any
    bounds: dict  # the bounds used: tolerances, margins, thresholds
    failures: List[Failure] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.failures

    @property
    def first_failure(self) -> Optional[Failure]:
        return min(self.failures, key=lambda f: (f.time, f.sample)) if self.failures else None

    @property
    def message(self) -> str:
        """The first failure in time (step, reason), or a one-line summary when all checks pass."""
        f = self.first_failure
        if f is not None:
            more = len(self.failures) - 1
            return f.message + (
                f" (and {more} more: {', '.join(sorted({g.kind for g in self.failures}))})" if more else ""
            )
        return (
            f"feasible: tracking {self.max_position_error:.2e} m / {self.max_rotation_error:.2e} rad, "
            f"least joint-limit margin {float(self.limit_margin.min()):.3f} rad, "
            f"peak speed {float((self.peak_velocity / self.velocity_limit).max()):.0%} of its limit, "
            f"least manipulability {self.min_manipulability:.4f}"
        )

    def table(self) -> str:
        """Every margin as a text table: one row per joint, then the arm-wide checks."""
        rows = [
            f"{'joint':16s} {'margin rad':>10s} {'at s':>7s} {'|qd| rad/s':>10s} {'limit':>6s} {'use':>5s} "
            f"{'|qdd| rad/s2':>12s} {'limit':>6s} {'use':>5s}"
        ]
        for j, name in enumerate(self.joint_names):
            a_lim = self.acceleration_limit[j]
            a_use = f"{self.peak_acceleration[j] / a_lim:5.0%}" if np.isfinite(a_lim) else "    -"
            rows.append(
                f"{name:16s} {self.limit_margin[j]:10.4f} {self.limit_margin_time[j]:7.3f} "
                f"{self.peak_velocity[j]:10.4f} {self.velocity_limit[j]:6.3f} "
                f"{self.peak_velocity[j] / self.velocity_limit[j]:5.0%} "
                f"{self.peak_acceleration[j]:12.4f} {a_lim:6.2f} {a_use}"
            )
        rows.append(
            f"tracking error: position {self.max_position_error:.3e} m (<= {self.bounds['position_tolerance']:g}), "
            f"rotation {self.max_rotation_error:.3e} rad (<= {self.bounds['rotation_tolerance']:g})"
        )
        rows.append(
            f"least manipulability {self.min_manipulability:.5f} at {self.min_manipulability_time:.3f} s "
            f"(>= {self.bounds['min_manipulability']:g})"
        )
        rows.append(
            f"self-collision: {'none' if self.collision is None else ' / '.join(self.collision)} "
            f"({self.collision_samples} samples checked)"
        )
        rows.append("result: " + ("ok" if self.ok else "; ".join(f.message for f in self.failures)))
        return "\n".join(rows)

    def to_dict(self) -> dict:
        """The report as JSON-ready values."""

        def arr(a: np.ndarray) -> list:
            return [float(v) if np.isfinite(v) else None for v in np.asarray(a, float)]

        return {
            "ok": self.ok,
            "message": self.message,
            "joint_names": list(self.joint_names),
            "max_position_error_m": self.max_position_error,
            "max_rotation_error_rad": self.max_rotation_error,
            "limit_margin_rad": arr(self.limit_margin),
            "peak_velocity_rad_s": arr(self.peak_velocity),
            "velocity_limit_rad_s": arr(self.velocity_limit),
            "peak_acceleration_rad_s2": arr(self.peak_acceleration),
            "acceleration_limit_rad_s2": arr(self.acceleration_limit),
            "min_manipulability": self.min_manipulability,
            "collision": list(self.collision) if self.collision else None,
            "collision_samples": self.collision_samples,
            "bounds": dict(self.bounds),
            "failures": [
                {
                    "kind": f.kind,
                    "step": f.step,
                    "time": f.time,
                    "joint": f.joint,
                    "value": f.value,
                    "limit": f.limit,
                    "message": f.message,
                }
                for f in self.failures
            ],
        }


class StepClock:
    """Names the task step of a time: a motion ``(name, start, end)`` or the rest after one."""

    def __init__(self, steps: Sequence[Tuple[str, float, float]]):
        self.steps = [(str(n), float(a), float(b)) for n, a, b in steps]

    def name(self, t: float) -> str:
        if not self.steps:
            return "set-points"
        if t < self.steps[0][1]:
            return f"before {self.steps[0][0]}"
        for i, (name, t0, t1) in enumerate(self.steps):
            nxt = self.steps[i + 1][1] if i + 1 < len(self.steps) else np.inf
            if t0 <= t <= t1 + 1e-12:
                return name
            if t1 < t < nxt:
                return f"rest after {name}"
        return self.steps[-1][0]


__all__ = ["Failure", "Feasibility", "StepClock"]
