"""Figure of a joint trajectory against the arm's limits (`posemotion.arm.Arm.follow`).

Each joint is drawn in units of its own limits, so that one line holds all of them: the
position as the fraction of its range (0 and 1 are the limits), velocity and acceleration
as the fraction of their limits (1 is the limit), and the manipulability against its bound.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence, Tuple

import numpy as np

from .plots import PathLike, _pyplot

_JOINT_COLOURS = ("#e41a1c", "#377eb8", "#4daf4a", "#984ea3", "#ff7f00", "#a65628", "#f781bf", "#999999")


def plot_joint_profiles(
    path: PathLike,
    result,
    limits,
    steps: Sequence[Tuple[str, float, float]] = (),
    events: Sequence[Tuple[str, float]] = (),
    stride: int = 10,
    title: str = "",
) -> Path:
    """Joint position, speed, acceleration (each against its limits) and manipulability over time.

    ``result``: a `posemotion.arm.FollowResult`; ``limits``: the arm's `JointLimits`;
    ``steps``: ``(name, t_start, t_end)`` per motion (drawn as lines and labels);
    ``events``: ``(name, time)`` (gripper actions).
    """
    plt = _pyplot()
    s = slice(None, None, max(1, int(stride)))
    traj = result.trajectory
    t = traj.t[s]
    span = limits.upper - limits.lower
    acc_known = np.isfinite(limits.acceleration)
    acc_scale = np.where(acc_known, limits.acceleration, 1.0)
    fig, axs = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    for j, name in enumerate(traj.joint_names):
        c = _JOINT_COLOURS[j % len(_JOINT_COLOURS)]
        axs[0].plot(t, (traj.q[s, j] - limits.lower[j]) / span[j], color=c, lw=1, label=name)
        axs[1].plot(t, np.abs(traj.qd[s, j]) / limits.velocity[j], color=c, lw=1)
        axs[2].plot(t, np.abs(traj.qdd[s, j]) / acc_scale[j], color=c, lw=1)
    for ax, lines in ((axs[0], (0.0, 1.0)), (axs[1], (1.0,)), (axs[2], (1.0,) if acc_known.any() else ())):
        for v in lines:
            ax.axhline(v, color="k", lw=1.2, ls="--")
    axs[0].set_ylabel("position / range\n(0, 1: the limits)")
    axs[1].set_ylabel("|velocity| / limit")
    axs[2].set_ylabel("|acceleration| / limit" if acc_known.all() else "|acceleration| / limit\n(rad/s² if unknown)")
    axs[0].set_ylim(-0.05, 1.05)
    for ax in axs[1:3]:
        top = max(float(ax.get_ylim()[1]), 0.0)
        ax.set_ylim(0.0, max(1.1, top))
    axs[3].plot(t, result.manipulability[s], color="k", lw=1, label="manipulability")
    axs[3].axhline(result.feasibility.bounds["min_manipulability"], color="k", lw=1.2, ls="--", label="bound")
    axs[3].set_ylabel("manipulability\nsqrt(det(J Jᵀ))")
    axs[3].set_ylim(bottom=0.0)
    axs[3].set_xlabel("t [s]")
    for ax in axs:
        for _name, t0, _t1 in steps:
            ax.axvline(t0, color="0.6", lw=0.6)
        for _name, te in events:
            ax.axvline(te, color="#984ea3", lw=0.8, ls="-.")
        ax.grid(alpha=0.3)
    for name, t0, _t1 in steps:
        axs[0].annotate(name, (t0, 1.0), xycoords=("data", "axes fraction"), fontsize=6, rotation=90, va="top",
                        ha="right", color="0.3")  # fmt: skip
    axs[0].legend(fontsize=6, loc="lower right", ncol=4)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


__all__ = ["plot_joint_profiles"]
