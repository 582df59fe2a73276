"""Inverse kinematics: damped least squares within the joint limits, with random restarts.

Each iteration solves the Levenberg-Marquardt step of Sugihara ("Solvability-unconcerned
inverse kinematics by the Levenberg-Marquardt method", IEEE T-RO 27(5), 2011):

    dq = (J^T J + (E + w) I)^-1 J^T e,   E = 1/2 |e|^2,

with ``e`` the pose error ``log6(H_tool^-1 H_target)`` in the tool frame and ``J`` Pinocchio's
tool Jacobian in that frame. The damping ``E + w`` is large far from the target (a short,
safe step) and vanishes near it (Newton's quadratic convergence). A step that would push a
joint past a limit is solved again with that joint held at the limit (an active set), so
the solver slides along the bound instead of stalling on a clipped step. When an attempt
stalls, it restarts from joint angles drawn uniformly within the limits.

A failure is a result (``success`` false, with the reason and the best pose found), never
an exception; bad arguments raise ValueError naming them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import numpy.typing as npt

from ._checks import as_pose
from ._pin import pin
from .model import ArmModel


@dataclass(frozen=True, eq=False)
class IKResult:
    """Outcome of `solve_ik`: ``q`` (rad) is the best solution found, also when ``success`` is false."""

    success: bool
    q: np.ndarray
    position_error: float  # metres, |p_tool - p_target|
    rotation_error: float  # radians, angle of R_tool^T R_target
    iterations: int  # over all attempts
    restarts: int  # attempts after the first
    reason: str = ""  # why it failed; empty on success

    def __bool__(self) -> bool:
        return self.success


#: Damping added to E (Sugihara's w-bar): keeps the step finite at a singularity.
DAMPING = 1e-6
#: Largest change of one joint in one iteration (rad): keeps far steps inside the linear regime.
MAX_STEP = 0.5


def _errors(M: "pin.SE3", target: "pin.SE3") -> tuple[float, float]:
    dp = float(np.linalg.norm(M.translation - target.translation))
    dr = float(np.linalg.norm(pin.log3(M.rotation.T @ target.rotation)))
    return dp, dr


def _limited_step(J: np.ndarray, e: np.ndarray, q: np.ndarray, lower: np.ndarray, upper: np.ndarray, damping: float):
    """The damped step, re-solved with the joints that would leave their limits held there."""
    n = J.shape[1]
    free = np.ones(n, dtype=bool)
    dq = np.zeros(n)
    for _ in range(n):
        Jf = J[:, free]
        A = Jf.T @ Jf + damping * np.eye(int(free.sum()))
        dq = np.zeros(n)
        dq[free] = np.linalg.solve(A, Jf.T @ e)
        scale = np.max(np.abs(dq)) / MAX_STEP
        if scale > 1.0:
            dq /= scale
        q_new = q + dq
        out = free & ((q_new < lower) | (q_new > upper))
        if not out.any() or free.sum() <= 1:
            break
        free &= ~out
    return np.clip(q + dq, lower, upper)


def solve_ik(
    arm: "ArmModel",
    H_world_tool: np.ndarray,
    q_seed: Optional[npt.ArrayLike] = None,
    *,
    position_tolerance: float = 1e-6,
    rotation_tolerance: float = 1e-6,
    max_iterations: int = 60,
    restarts: int = 30,
    seed: int = 0,
) -> IKResult:
    """Joint angles within the limits that put the tool at ``H_world_tool`` (4x4, world frame, metres).

    ``q_seed``: where the first attempt starts (default: the arm's default posture); the
    others start from random angles (``seed`` makes them repeatable). An attempt ends when the
    position error is at most ``position_tolerance`` (m) and the rotation error at most
    ``rotation_tolerance`` (rad), after ``max_iterations``, or when it stops improving.
    """
    H = as_pose(H_world_tool, "H_world_tool")
    q0 = arm.q_default.copy() if q_seed is None else arm.check_q(q_seed, "q_seed")
    for name, v in (("position_tolerance", position_tolerance), ("rotation_tolerance", rotation_tolerance)):
        if isinstance(v, bool) or not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name}: expected a positive number, got {v!r}")
    for name, k in (("max_iterations", max_iterations), ("restarts", restarts)):
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < (1 if name == "max_iterations" else 0):
            raise ValueError(f"{name}: expected a {'positive' if name == 'max_iterations' else 'non-negative'} integer")
    lo, hi = arm.limits.lower, arm.limits.upper
    q0 = np.clip(q0, lo, hi)
    target = pin.SE3(arm.to_base(H))
    rng = np.random.default_rng(seed)
    best = (np.inf, q0, np.inf, np.inf)
    total = 0
    for attempt in range(restarts + 1):
        q = q0 if attempt == 0 else arm.random_q(rng)
        last_cost, stall = np.inf, 0
        for _ in range(max_iterations):
            total += 1
            J = arm._local_jacobian(q)
            M = arm.data.oMf[arm._tool]
            dp, dr = _errors(M, target)
            cost = dp + dr
            if cost < best[0]:
                best = (cost, q.copy(), dp, dr)
            if dp <= position_tolerance and dr <= rotation_tolerance:
                # one more Newton step costs little and takes the error far below the tolerance
                e = pin.log6(M.actInv(target)).vector
                q_polished = _limited_step(J, e, q, lo, hi, 0.5 * float(e @ e) + DAMPING)
                dp2, dr2 = _errors(arm._tool_in_base(q_polished), target)
                if dp2 + dr2 < dp + dr:
                    q, dp, dr = q_polished, dp2, dr2
                return IKResult(True, q.copy(), dp, dr, total, attempt)
            stall = stall + 1 if cost > 0.999 * last_cost else 0
            if stall >= 5:  # stuck at a joint limit or a local minimum: restart
                break
            last_cost = min(cost, last_cost)
            e = pin.log6(M.actInv(target)).vector
            q = _limited_step(J, e, q, lo, hi, 0.5 * float(e @ e) + DAMPING)
    _, q_best, dp, dr = best
    return IKResult(
        False,
        q_best,
        dp,
        dr,
        total,
        restarts,
        f"no solution within the joint limits after {restarts + 1} attempts: "
        f"best position error {dp:.3g} m, rotation error {dr:.3g} rad",
    )


__all__ = ["IKResult", "solve_ik"]
