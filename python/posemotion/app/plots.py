"""Figures of the demo: the detection on the image, and the set-point profiles against their limits.

matplotlib (the ``plots`` extra) is imported when a figure is drawn, with the Agg
backend (files only, no display needed).
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from ..geometry import project, rotation_angles
from ..io.files import write_atomically
from ..motion.setpoints import SetPoints

PathLike = Union[str, "os.PathLike[str]"]

_AXIS_COLOURS = ("#e41a1c", "#4daf4a", "#377eb8")  # x red, y green, z blue


def _pyplot():
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - the test extra installs it
        raise ImportError("figures need matplotlib: pip install matplotlib (or run without figures)") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def plot_detection(
    path: PathLike,
    color: np.ndarray,
    K: np.ndarray,
    points: np.ndarray,
    T_est: np.ndarray,
    T_gt: Optional[np.ndarray] = None,
    axis_length: float = 0.05,
    title: str = "",
    max_points: int = 1500,
    margin: Optional[int] = None,
) -> Path:
    """The image with the model's points and axes at ``T_est`` (and the points at ``T_gt``).

    ``margin``: show only the estimate's box plus this many pixels (the whole image if None).
    """
    plt = _pyplot()
    H, W = color.shape[:2]
    x_lim, y_lim = (0, W), (H, 0)
    if margin is not None:
        box = project(np.asarray(points, float), T_est, K)
        x0, y0 = np.maximum(np.floor(box.min(axis=0)) - margin, 0).astype(int)
        x1, y1 = np.minimum(np.ceil(box.max(axis=0)) + margin, [W, H]).astype(int)
        if x1 > x0 and y1 > y0:
            x_lim, y_lim = (x0, x1), (y1, y0)
            W, H = x1 - x0, y1 - y0
    idx = np.linspace(0, len(points) - 1, min(max_points, len(points))).round().astype(int)
    X = np.asarray(points, float)[idx]
    fig, ax = plt.subplots(figsize=(max(W, 320) / 100, max(H, 240) / 100), dpi=100)
    ax.imshow(color)
    if T_gt is not None:
        g = project(X, T_gt, K)
        ax.scatter(g[:, 0], g[:, 1], s=1.5, c="#ff00ff", alpha=0.5, linewidths=0, label="ground truth (ArUco)")
    e = project(X, T_est, K)
    ax.scatter(e[:, 0], e[:, 1], s=1.5, c="#ffff33", alpha=0.6, linewidths=0, label="estimate")
    lo, hi = e.min(axis=0), e.max(axis=0)
    ax.add_patch(plt.Rectangle(lo, *(hi - lo), fill=False, ec="#ffff33", lw=1.0))
    axes = project(np.vstack([np.zeros(3), np.eye(3) * axis_length]), T_est, K)
    for k, c in enumerate(_AXIS_COLOURS):
        ax.plot([axes[0, 0], axes[k + 1, 0]], [axes[0, 1], axes[k + 1, 1]], color=c, lw=2.5)
        ax.annotate("xyz"[k], axes[k + 1], color=c, fontsize=9, weight="bold")
    ax.set_xlim(*x_lim)
    ax.set_ylim(*y_lim)
    ax.set_axis_off()
    ax.legend(loc="lower left", fontsize=7, markerscale=6, framealpha=0.7)
    if title:
        ax.set_title(title, fontsize=8)
    fig.subplots_adjust(0, 0, 1, 0.95 if title else 1)
    out = Path(path)
    _save_figure(fig, out, dpi=100)
    plt.close(fig)
    return out


def _limit_lines(ax, steps, attr: str, linear: bool) -> None:
    """A step-wise limit over each motion's time span: a float bounds the norm, 3 values each axis."""
    label_done: set[object] = set()
    for _name, t0, t1, lim in steps:
        v = np.asarray(getattr(lim, attr), float)
        if v.ndim == 0:
            lbl = None if "norm" in label_done else "limit (norm)"
            label_done.add("norm")
            ax.plot([t0, t1], [v, v], color="k", lw=1.0, ls="--", label=lbl)
        else:
            for k in range(3):
                lbl = None if k in label_done else f"limit |{'xyz'[k]}|"
                label_done.add(k)
                ax.plot([t0, t1], [v[k], v[k]], color=_AXIS_COLOURS[k], lw=0.9, ls=":", label=lbl)


def plot_setpoint_profiles(
    path: PathLike,
    points: SetPoints,
    steps: Sequence[Tuple[str, float, float, object]],
    events: Sequence[Tuple[str, float]] = (),
    stride: int = 20,
    title: str = "",
) -> Path:
    """Position, velocity, acceleration and jerk of the set-point (linear left, angular right).

    ``steps``: ``(name, t_start, t_end, MotionLimits)`` per motion; the limits are drawn
    over each motion's span and the motions' starts are marked. Velocity and higher rows
    show the per-axis absolute values and the norm.
    """
    plt = _pyplot()
    s = slice(None, None, max(1, int(stride)))
    t = points.t[s]
    fig, axs = plt.subplots(4, 2, figsize=(11, 9), sharex=True)
    p = points.H[s, :3, 3]
    # angular "position": rotation angle from the start orientation (the screw's progress)
    angle = np.degrees(rotation_angles(np.ascontiguousarray(points.H[s, :3, :3]), points.H[0, :3, :3]))
    for k in range(3):
        axs[0, 0].plot(t, p[:, k], color=_AXIS_COLOURS[k], lw=1, label="xyz"[k])
    axs[0, 0].set_ylabel("position [m]")
    axs[0, 1].plot(t, angle, color="k", lw=1, label="angle to start")
    axs[0, 1].set_ylabel("rotation [deg]")
    rows = [
        ("velocity", points.twist, "velocity", ("m/s", "rad/s")),
        ("acceleration", points.acceleration, "acceleration", ("m/s²", "rad/s²")),
        ("jerk", points.jerk, "jerk", ("m/s³", "rad/s³")),
    ]
    for r, (label, data, attr, units) in enumerate(rows, start=1):
        d = data[s]
        for col, (part, prefix, unit) in enumerate([(d[:, 3:], "linear", units[0]), (d[:, :3], "angular", units[1])]):
            ax = axs[r, col]
            for k in range(3):
                ax.plot(t, np.abs(part[:, k]), color=_AXIS_COLOURS[k], lw=0.8, alpha=0.8, label=f"|{'xyz'[k]}|")
            norm = np.linalg.norm(part, axis=1)
            ax.plot(t, norm, color="k", lw=1.2, label="norm")
            _limit_lines(ax, steps, f"{prefix}_{attr}", col == 0)
            # limits far above the data (not binding anywhere) would flatten the curves
            top = float(norm.max()) if len(norm) else 0.0
            if top > 0:
                ax.set_ylim(-0.03 * top, 1.3 * top)
            ax.set_ylabel(f"{label} [{unit}]")
    for ax in axs.ravel():
        for _name, t0, _t1, _ in steps:
            ax.axvline(t0, color="0.6", lw=0.6)
        for _name, te in events:
            ax.axvline(te, color="#984ea3", lw=0.8, ls="-.")
        ax.grid(alpha=0.3)
        # autoscaled limits to 12 digits: rounding noise in the samples and times (1e-15) must
        # not move the drawing by a pixel
        ax.set_xlim(*np.round(ax.get_xlim(), 12))
        ax.set_ylim(*np.round(ax.get_ylim(), 12))
    for name, t0, _t1, _ in steps:
        axs[0, 0].annotate(
            name,
            (t0, 1.0),
            xycoords=("data", "axes fraction"),
            fontsize=6,
            rotation=90,
            va="top",
            ha="right",
            color="0.3",
        )
    axs[0, 0].legend(fontsize=7, loc="upper right")
    axs[1, 0].legend(fontsize=6, loc="upper right", ncol=2)
    axs[1, 1].legend(fontsize=6, loc="upper right", ncol=2)
    axs[3, 0].set_xlabel("t [s]")
    axs[3, 1].set_xlabel("t [s]")
    axs[0, 0].set_title("linear (set-point origin, base frame)", fontsize=9)
    axs[0, 1].set_title("angular (base frame)", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = Path(path)
    _save_figure(fig, out, dpi=90)
    plt.close(fig)
    return out


__all__ = ["plot_detection", "plot_setpoint_profiles", "project"]


def _save_figure(fig, path: Path, dpi: int) -> None:
    """``fig`` rendered in the format of ``path``'s suffix, written atomically."""
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=dpi, format=path.suffix.lstrip(".").lower() or "png")
    write_atomically(path, buffer.getvalue())
