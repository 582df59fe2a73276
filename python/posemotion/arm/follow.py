"""`follow`: the joint trajectory that tracks a set-point sequence, and its `Feasibility`.

At every set-point (the controller's rate, 1 kHz by default) the joint angles are corrected
onto the set-point by damped least-squares Newton steps in Pinocchio's tool-frame Jacobian
(the minimum-norm correction of differential inverse kinematics; the damping is Sugihara's
``1/2 |e|^2 + w``, negligible while the arm tracks, large where it cannot). A step that
would push a joint past its limit is solved again with that joint held at the limit.

A 7-joint arm has one more joint than the task needs. Its self-motion is spent on margins:
between set-points the joints move along the null space of the Jacobian, ``N = I - J^+ J``,
by the gradient of

    phi(q) = -1/2 sum_i ((q_i - mid_i) / half_range_i)^2 + k_m log w(q),

the joint-limit distance and Yoshikawa's manipulability ``w = sqrt(det(J J^T))`` (gradient
projection, Liegeois, IEEE T-SMC 7(12), 1977; Yoshikawa, IJRR 4(2), 1985). ``grad log w`` is
taken by forward differences of Pinocchio's Jacobian. The self-motion speed is capped and
its change rate-limited, so that it neither adds a jump in joint velocity at the start nor
keeps moving at the end (it fades out over the last `FADE_S` seconds).

Joint velocities and accelerations are the second-order differences of the joint angles on
the set-points' clock, as a joint position controller would see them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ..motion import MotionSequence
from ..motion.setpoints import SetPoints, sample
from ._pin import pin
from .feasibility import Failure, Feasibility, StepClock
from .ik import _errors, solve_ik
from .model import ArmModel

PathLike = Union[str, "os.PathLike[str]"]

#: Seconds before the end of the set-points over which the self-motion is brought to rest.
FADE_S = 0.5
#: Damping added to Sugihara's E in the tracking correction.
TRACK_DAMPING = 1e-12
#: Corrections per set-point; the error after the first is already far below the tolerances.
CORRECTIONS = 3
#: Error (m and rad) below which a set-point counts as reached and no correction is made.
CONVERGED = 1e-10
_EYE6 = np.eye(6)


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Joint angles (rad), velocities (rad/s) and accelerations (rad/s^2) at times ``t`` (s)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    joint_names: List[str]

    def __len__(self) -> int:
        return len(self.t)

    def write_csv(self, path: PathLike) -> Path:
        """CSV with columns ``t``, then ``q_<joint>``, ``qd_<joint>`` and ``qdd_<joint>`` for each joint."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        names = [f"{k}_{j}" for k in ("q", "qd", "qdd") for j in self.joint_names]
        table = np.column_stack([self.t, self.q, self.qd, self.qdd])
        np.savetxt(p, table, delimiter=",", header=",".join(["t", *names]), comments="", fmt="%.9g")
        return p


@dataclass(frozen=True, eq=False)
class FollowResult:
    """The joint trajectory, its `Feasibility`, and the per-sample tracking error and manipulability."""

    trajectory: JointTrajectory
    feasibility: Feasibility
    position_error: np.ndarray  # metres, per sample
    rotation_error: np.ndarray  # radians, per sample
    manipulability: np.ndarray  # per sample

    @property
    def ok(self) -> bool:
        return self.feasibility.ok

    @property
    def t(self) -> np.ndarray:
        return self.trajectory.t

    @property
    def q(self) -> np.ndarray:
        return self.trajectory.q

    @property
    def qd(self) -> np.ndarray:
        return self.trajectory.qd

    @property
    def qdd(self) -> np.ndarray:
        return self.trajectory.qdd


def _positive(value: float, name: str, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{name}: expected a {'non-negative' if allow_zero else 'positive'} number, got {value!r}")
    return v


def _setpoints_and_steps(target, rate: float, steps) -> Tuple[SetPoints, List[Tuple[str, float, float]]]:
    if isinstance(target, MotionSequence):
        pts = sample(target, rate)
        spans = [(t0, t0 + m.duration) for m, t0 in zip(target.motions, target.start_times)]
        if steps is None:
            named = [(f"motion {i + 1}", a, b) for i, (a, b) in enumerate(spans)]
        else:
            names = list(steps)
            if len(names) != len(spans) or not all(isinstance(n, str) for n in names):
                raise ValueError(f"steps: expected {len(spans)} step names (one per motion)")
            named = [(n, a, b) for n, (a, b) in zip(names, spans)]
        return pts, named
    if isinstance(target, SetPoints):
        if len(target) < 1:
            raise ValueError("target: the set-points are empty")
        if len(target) > 1 and not np.all(np.diff(target.t) > 0):
            raise ValueError("target: set-point times must increase")
        named = []
        if steps is not None:
            for s in steps:
                if len(s) != 3 or not isinstance(s[0], str):
                    raise ValueError("steps: for SetPoints, expected (name, start, end) triples")
                named.append((s[0], float(s[1]), float(s[2])))
        return target, named
    raise ValueError(f"target: expected a posemotion.MotionSequence or SetPoints, got {type(target).__name__}")


def _correct(arm: "ArmModel", q: np.ndarray, target: "pin.SE3", lo: np.ndarray, hi: np.ndarray):
    """Newton-correct ``q`` onto ``target``; returns q, its local Jacobian and its errors (m, rad)."""
    n = len(q)
    for it in range(CORRECTIONS + 1):
        J = arm._local_jacobian(q)
        M = arm.data.oMf[arm._tool]
        d = M.translation - target.translation
        e = pin.log6(M.actInv(target)).vector
        dp, dr = float(np.sqrt(d @ d)), float(np.sqrt(e[3:] @ e[3:]))  # log6's angular part is the angle
        if (dp < CONVERGED and dr < CONVERGED) or it == CORRECTIONS:
            return q, J, dp, dr
        lam = 0.5 * float(e @ e) + TRACK_DAMPING
        dq = J.T @ np.linalg.solve(J @ J.T + lam * _EYE6, e)
        q_new = q + dq
        out = (q_new < lo) | (q_new > hi)
        if out.any():  # hold the joints that would leave their limits, solve with the others
            free = ~out
            for _ in range(n):
                Jf = J[:, free]
                dq = np.zeros(n)
                dq[free] = Jf.T @ np.linalg.solve(Jf @ Jf.T + lam * _EYE6, e)
                out = free & ((q + dq < lo) | (q + dq > hi))
                if not out.any() or free.sum() <= 1:
                    break
                free &= ~out
            q_new = np.clip(q + dq, lo, hi)
        q = q_new
    raise AssertionError("unreachable")  # pragma: no cover


def _log_manipulability_gradient(arm: "ArmModel", q: np.ndarray, J: np.ndarray, h: float = 1e-6) -> np.ndarray:
    base = np.linalg.slogdet(J @ J.T)[1]
    g = np.empty(len(q))
    for i in range(len(q)):
        dq = q.copy()
        dq[i] += h
        Ji = arm._local_jacobian(dq)
        g[i] = 0.5 * (np.linalg.slogdet(Ji @ Ji.T)[1] - base) / h
    return g


def follow(
    arm: "ArmModel",
    target: "MotionSequence | SetPoints",
    q0: Optional[npt.ArrayLike] = None,
    *,
    rate: float = 1000.0,
    steps: Optional[Sequence] = None,
    position_tolerance: float = 1e-5,
    rotation_tolerance: float = 1e-5,
    min_limit_margin: float = 0.0,
    min_manipulability: float = 0.01,
    collision_stride: int = 10,
    null_space_gain: float = 1.0,
    manipulability_weight: float = 0.2,
    null_space_speed: float = 0.2,
    null_space_update: int = 10,
) -> FollowResult:
    """Track ``target`` (a `MotionSequence`, sampled at ``rate`` Hz, or `SetPoints`) with ``arm``.

    ``q0``: the joint angles at the first set-point (rad); None solves `solve_ik` for it from the
    default posture. ``steps``: names of the sequence's motions (default ``motion 1``, ...), or
    for SetPoints ``(name, start, end)`` triples, used to say where a failure happens.
    Bounds: tracking error at most ``position_tolerance`` (m) and ``rotation_tolerance`` (rad),
    every joint more than ``min_limit_margin`` (rad) from its limits, manipulability at least
    ``min_manipulability``, joint velocities and accelerations within the arm's limits, no
    self-collision (checked every ``collision_stride`` set-points and at the last).
    Self-motion: ``null_space_gain`` (1/s) on the gradient of phi, ``manipulability_weight``
    k_m, speed at most ``null_space_speed`` (rad/s), the gradient refreshed every
    ``null_space_update`` set-points. Failures are reported in the result, not raised.
    """
    for name, v in (("rate", rate), ("position_tolerance", position_tolerance)):
        _positive(v, name)
    _positive(rotation_tolerance, "rotation_tolerance")
    _positive(min_limit_margin, "min_limit_margin", allow_zero=True)
    _positive(min_manipulability, "min_manipulability", allow_zero=True)
    _positive(null_space_gain, "null_space_gain", allow_zero=True)
    _positive(manipulability_weight, "manipulability_weight", allow_zero=True)
    _positive(null_space_speed, "null_space_speed", allow_zero=True)
    for name, k in (("collision_stride", collision_stride), ("null_space_update", null_space_update)):
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"{name}: expected a positive integer, got {k!r}")
    pts, named_steps = _setpoints_and_steps(target, rate, steps)
    clock = StepClock(named_steps)
    t = np.asarray(pts.t, float)
    H_base = np.einsum("ij,njk->nik", arm._H_base_world, np.asarray(pts.H, float))
    n, count = arm.dof, len(t)
    lim = arm.limits
    lo, hi = lim.lower, lim.upper
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    failures: List[Failure] = []

    # -- the start ---------------------------------------------------------------------------
    if q0 is None:
        res = solve_ik(arm, pts.H[0])
        q = res.q.copy()
        if not res.success:
            failures.append(
                Failure("unreachable", clock.name(t[0]), float(t[0]), 0, res.position_error, position_tolerance,
                        detail=f"the first set-point is out of reach ({res.reason})")
            )  # fmt: skip
    else:
        q = arm.check_q(q0, "q0")
        M0 = arm._tool_in_base(q)
        dp, dr = _errors(M0, pin.SE3(H_base[0]))
        if dp > position_tolerance or dr > rotation_tolerance:
            raise ValueError(
                f"q0: puts the tool {dp:.3g} m and {dr:.3g} rad from the first set-point "
                "(find joint angles for it with Arm.ik, or pass q0=None)"
            )
        if np.any(q < lo) or np.any(q > hi):
            raise ValueError("q0: outside the joint limits")

    # -- tracking with self-motion -------------------------------------------------------------
    Q = np.empty((count, n))
    pos_err, rot_err, manip = np.empty(count), np.empty(count), np.empty(count)
    z_filtered = np.zeros(n)
    z_target = np.zeros(n)
    qd_null = np.zeros(n)
    finite_acc = lim.acceleration[np.isfinite(lim.acceleration)]
    acc_null = 0.1 * float(finite_acc.min()) if finite_acc.size else 1.0  # rad/s^2 of the self-motion
    speed_null = min(null_space_speed, 0.1 * float(lim.velocity.min()))
    t_fade = t[-1] - FADE_S
    for k in range(count):
        dt = t[k] - t[k - 1] if k else 0.0
        if dt:
            q = np.clip(q + qd_null * dt, lo, hi)
        q, J, dp, dr = _correct(arm, q, pin.SE3(H_base[k]), lo, hi)
        Q[k], pos_err[k], rot_err[k] = q, dp, dr
        JJt = J @ J.T
        manip[k] = np.sqrt(max(np.linalg.det(JJt), 0.0))
        if speed_null > 0 and null_space_gain > 0 and k + 1 < count:
            if t[k] >= t_fade:
                z_target = np.zeros(n)
            elif k % null_space_update == 0:
                grad = -(q - mid) / half**2
                if manipulability_weight > 0 and manip[k] > 0:
                    grad = grad + manipulability_weight * _log_manipulability_gradient(arm, q, J)
                z_target = null_space_gain * grad
                s = np.max(np.abs(z_target)) / speed_null
                if s > 1:
                    z_target /= s
            step = acc_null * (t[k + 1] - t[k])
            z_filtered = z_filtered + np.clip(z_target - z_filtered, -step, step)
            # N z = z - J^+ J z with J^+ = J^T (J J^T)^-1 (J has full row rank away from singularities)
            qd_null = z_filtered - J.T @ np.linalg.lstsq(JJt, J @ z_filtered, rcond=1e-12)[0]

    qd: np.ndarray = np.asarray(np.gradient(Q, t, axis=0)) if count > 1 else np.zeros_like(Q)
    qdd: np.ndarray = np.asarray(np.gradient(qd, t, axis=0)) if count > 1 else np.zeros_like(Q)
    traj = JointTrajectory(t, Q, qd, qdd, arm.joint_names)

    # -- the checks ----------------------------------------------------------------------------
    names = arm.joint_names

    def first(mask: np.ndarray) -> int:
        return int(np.argmax(mask))

    bad = (pos_err > position_tolerance) | (rot_err > rotation_tolerance)
    if bad.any():
        k = first(bad)
        failures.append(
            Failure("tracking", clock.name(t[k]), float(t[k]), k, float(pos_err[k]), position_tolerance,
                    detail=f"the tool misses the set-point by {pos_err[k]:.3g} m and {rot_err[k]:.3g} rad "
                    f"(bounds {position_tolerance:g} m, {rotation_tolerance:g} rad): out of reach")
        )  # fmt: skip
    margins = lim.margin(Q)
    abs_qd, abs_qdd = np.abs(qd), np.abs(qdd)
    for j, name in enumerate(names):
        hit = margins[:, j] <= min_limit_margin
        if hit.any():
            k = first(hit)
            side = "lower" if Q[k, j] - lo[j] <= hi[j] - Q[k, j] else "upper"
            failures.append(
                Failure("joint limit", clock.name(t[k]), float(t[k]), k, float(margins[k, j]), min_limit_margin, name,
                        f"{name} reaches its {side} limit ({margins[k, j]:.4f} rad from it, "
                        f"bound {min_limit_margin:g})")
            )  # fmt: skip
        fast = abs_qd[:, j] > lim.velocity[j] * (1 + 1e-9)
        if fast.any():
            k = first(fast)
            failures.append(
                Failure("velocity", clock.name(t[k]), float(t[k]), k, float(abs_qd[k, j]), float(lim.velocity[j]),
                        name, f"{name} needs {abs_qd[k, j]:.3f} rad/s, over its limit {lim.velocity[j]:.3f} rad/s")
            )  # fmt: skip
        if np.isfinite(lim.acceleration[j]):
            hard = abs_qdd[:, j] > lim.acceleration[j] * (1 + 1e-9)
            if hard.any():
                k = first(hard)
                failures.append(
                    Failure("acceleration", clock.name(t[k]), float(t[k]), k, float(abs_qdd[k, j]),
                            float(lim.acceleration[j]), name,
                            f"{name} needs {abs_qdd[k, j]:.2f} rad/s^2, "
                            f"over its limit {lim.acceleration[j]:.2f} rad/s^2")
                )  # fmt: skip
    low = manip < min_manipulability
    if low.any():
        k = first(low)
        failures.append(
            Failure("singularity", clock.name(t[k]), float(t[k]), k, float(manip[k]), min_manipulability,
                    detail=f"manipulability {manip[k]:.4g} is below {min_manipulability:g} (near a singularity)")
        )  # fmt: skip
    checked = sorted(set(range(0, count, collision_stride)) | {count - 1})
    collision = None
    for k in checked:
        pairs = arm.collisions(Q[k])
        if pairs:
            collision = pairs[0]
            failures.append(
                Failure("self-collision", clock.name(t[k]), float(t[k]), k, 0.0, 0.0,
                        detail=f"{pairs[0][0]} touches {pairs[0][1]}")
            )  # fmt: skip
            break
    failures.sort(key=lambda f: (f.time, f.sample))
    km = int(np.argmin(manip))
    report = Feasibility(
        joint_names=names,
        max_position_error=float(pos_err.max()),
        max_rotation_error=float(rot_err.max()),
        limit_margin=margins.min(axis=0),
        limit_margin_time=t[np.argmin(margins, axis=0)],
        peak_velocity=abs_qd.max(axis=0),
        velocity_limit=lim.velocity.copy(),
        peak_velocity_time=t[np.argmax(abs_qd, axis=0)],
        peak_acceleration=abs_qdd.max(axis=0),
        acceleration_limit=lim.acceleration.copy(),
        peak_acceleration_time=t[np.argmax(abs_qdd, axis=0)],
        min_manipulability=float(manip[km]),
        min_manipulability_time=float(t[km]),
        collision_samples=len(checked),
        collision=collision,
        bounds={
            "position_tolerance": position_tolerance,
            "rotation_tolerance": rotation_tolerance,
            "min_limit_margin": min_limit_margin,
            "min_manipulability": min_manipulability,
            "collision_stride": int(collision_stride),
        },
        failures=failures,
    )
    return FollowResult(traj, report, pos_err, rot_err, manip)


__all__ = ["FADE_S", "FollowResult", "JointTrajectory", "follow"]
