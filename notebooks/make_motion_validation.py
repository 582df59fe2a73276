"""Generates motion_validation.ipynb (run: python notebooks/make_motion_validation.py).

The notebook redraws the report's figures 4.12-4.23 for the validation example of
section 4.4.1 (poses H0..H5) and adds the acceleration and jerk the report could not show.
"""

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

cells = [
    new_markdown_cell(
        "# Motion set-point generator: validation example (report section 4.4)\n\n"
        "Redraws the report's figures 4.12-4.23 for the bottle-pouring poses H0..H5 "
        "(`posemotion.report_example.BOTTLE_POSES`) and adds what the report could not show: "
        "the set-point's linear and angular **acceleration and jerk**, evaluated analytically. "
        "The twist is `[angular velocity; linear velocity of the set-point origin]` in the world "
        "frame. Figures are saved to `notebooks/figures/`."
    ),
    new_code_cell(
        "from pathlib import Path\n"
        "import numpy as np\n"
        "import matplotlib\n"
        "matplotlib.use('Agg')\n"
        "import matplotlib.pyplot as plt\n"
        "import posemotion as pm\n"
        "from posemotion.motion.tasks import BOTTLE_POSES as P\n"
        "import os\n"
        "FIG = Path(os.environ.get('POSEMOTION_FIGURES_DIR', 'figures')); FIG.mkdir(exist_ok=True)\n"
        "def limits(v=0.2, w=1.0, a=0.5, j=2.0, aw=2.0, jw=10.0):\n"
        "    return pm.MotionLimits(linear_velocity=v, linear_acceleration=a, linear_jerk=j,\n"
        "                           angular_velocity=w, angular_acceleration=aw, angular_jerk=jw)"
    ),
    new_markdown_cell(
        "## The five motions and their limits\n"
        "Velocity limits as in the report (motion 1: w_max = 1 rad/s, v_max = 0.2 m/s; motion 2: "
        "w_max = 0.5 rad/s, v_max = 2 m/s; motion 4: per-axis v_max = (0.03, 0.06, 0.02) m/s; "
        "motion 5: per-axis w_max = (0.2, 0.3, 0.4) rad/s). The report gives no acceleration or jerk "
        "limits; the ones below are our choice."
    ),
    new_code_cell(
        "plan = {\n"
        "    1: ('H0', 'H1', limits(v=0.2, w=1.0)),\n"
        "    2: ('H1', 'H2', limits(v=2.0, w=0.5, a=5.0, j=20.0)),\n"
        "    3: ('H2', 'H3', limits(v=0.1)),\n"
        "    4: ('H3', 'H4', limits(v=(0.03, 0.06, 0.02))),\n"
        "    5: ('H4', 'H5', limits(w=(0.2, 0.3, 0.4))),\n"
        "}\n"
        "motions = {k: pm.plan_motion(P[a], P[b], lim) for k, (a, b, lim) in plan.items()}\n"
        "for k, m in motions.items():\n"
        "    s = m.screw\n"
        "    extra = f'  pitch {s.pitch:+.4f} m/rad, |r| {np.linalg.norm(s.r):.4f} m, angle {s.angle:.4f} rad' if m.kind in ('screw', 'rotation') else f'  length {m.length:.4f} m'\n"
        "    print(f'motion {k}: {m.kind:8s} duration {m.duration:7.3f} s' + extra)"
    ),
    new_code_cell(
        "def curves(m, n=2001):\n"
        "    t = np.linspace(0.0, m.duration, n)\n"
        "    H = m.pose(t)\n"
        "    R0 = H[0, :3, :3]\n"
        "    axis_angle = [pm.axis_angle(Hk[:3, :3] @ R0.T) for Hk in H]\n"
        "    axes = np.array([a for a, _ in axis_angle]); angle = np.array([th for _, th in axis_angle])\n"
        "    # The axis is undefined at angle 0 (first sample): show the motion's axis there.\n"
        "    axes[angle == 0] = m.screw.axis if m.kind in ('screw', 'rotation') else np.nan\n"
        "    return t, H[:, :3, 3], axes, angle, m.twist(t), m.acceleration(t), m.jerk(t)\n"
        "\n"
        "def xyz(ax, t, y, ylabel, title, limit=None):\n"
        "    for i, c in enumerate('xyz'):\n"
        "        ax.plot(t, y[:, i], label=c)\n"
        "    ax.plot(t, np.linalg.norm(y, axis=1), 'k--', lw=1, label='norm')\n"
        "    if limit is not None:\n"
        "        for lv in np.atleast_1d(limit):\n"
        "            ax.axhline(lv, color='r', lw=0.8, ls=':'); ax.axhline(-lv, color='r', lw=0.8, ls=':')\n"
        "    ax.set_xlabel('t [s]'); ax.set_ylabel(ylabel); ax.set_title(title); ax.grid(alpha=0.3); ax.legend(fontsize=7)\n"
        "\n"
        "def report_figures(k, numbers):\n"
        "    '''Four report-style figures (position, axis/angle, velocity, rotational velocity).'''\n"
        "    m = motions[k]; lim = plan[k][2]\n"
        "    t, p, axes, angle, tw, acc, jerk = curves(m)\n"
        "    fig, axs = plt.subplots(1, 4, figsize=(17, 3.4))\n"
        "    xyz(axs[0], t, p, 'position [m]', f'fig. {numbers[0]}: positions, motion {k}')\n"
        "    for i, c in enumerate('xyz'):\n"
        "        axs[1].plot(t, axes[:, i], label=f'axis {c}')\n"
        "    axs[1].plot(t, angle, 'k', label='angle [rad]')\n"
        "    axs[1].set_xlabel('t [s]'); axs[1].set_ylabel('unit axis [-], angle [rad]'); axs[1].legend(fontsize=7)\n"
        "    axs[1].set_title(f'fig. {numbers[1]}: axis and angle'); axs[1].grid(alpha=0.3)\n"
        "    xyz(axs[2], t, tw[:, 3:], 'velocity [m/s]', f'fig. {numbers[2]}: velocity', lim.linear_velocity)\n"
        "    xyz(axs[3], t, tw[:, :3], 'angular velocity [rad/s]', f'fig. {numbers[3]}: rotational velocity', lim.angular_velocity)\n"
        "    fig.tight_layout(); fig.savefig(FIG / f'motion{k}_report_figures.png', dpi=80); plt.close(fig)\n"
        "    # What the report could not show: acceleration and jerk, linear and angular.\n"
        "    fig, axs = plt.subplots(1, 4, figsize=(17, 3.4))\n"
        "    xyz(axs[0], t, acc[:, 3:], 'acceleration [m/s$^2$]', f'motion {k}: linear acceleration', lim.linear_acceleration)\n"
        "    xyz(axs[1], t, jerk[:, 3:], 'jerk [m/s$^3$]', f'motion {k}: linear jerk', lim.linear_jerk)\n"
        "    xyz(axs[2], t, acc[:, :3], 'angular acceleration [rad/s$^2$]', f'motion {k}: angular acceleration', lim.angular_acceleration)\n"
        "    xyz(axs[3], t, jerk[:, :3], 'angular jerk [rad/s$^3$]', f'motion {k}: angular jerk', lim.angular_jerk)\n"
        "    fig.tight_layout(); fig.savefig(FIG / f'motion{k}_acceleration_jerk.png', dpi=80); plt.close(fig)\n"
        "    return m, tw"
    ),
    new_markdown_cell("## Motion 1 (figures 4.12-4.15): screw, pitch 0, limited by the linear velocity"),
    new_code_cell(
        "m, tw = report_figures(1, ('4.12', '4.13', '4.14', '4.15'))\n"
        "w_peak = np.linalg.norm(tw[:, :3], axis=1).max(); v_peak = np.linalg.norm(tw[:, 3:], axis=1).max()\n"
        "print(f'peak angular velocity {w_peak:.4f} rad/s (report 0.3077), peak linear {v_peak:.4f} m/s (limit 0.2)')\n"
        "assert abs(w_peak - 0.3077) < 5e-5 and v_peak <= 0.2 * (1 + 1e-12)"
    ),
    new_markdown_cell("## Motion 2 (figures 4.16-4.19): screw, pitch -0.1018, limited by the angular velocity"),
    new_code_cell(
        "m, tw = report_figures(2, ('4.16', '4.17', '4.18', '4.19'))\n"
        "w_peak = np.linalg.norm(tw[:, :3], axis=1).max()\n"
        "print(f'pitch {m.screw.pitch:.4f} (report -0.1018), |r| {np.linalg.norm(m.screw.r):.4f} (report 0.371), peak angular velocity {w_peak:.4f} rad/s (report 0.5)')\n"
        "assert abs(w_peak - 0.5) < 1e-12 and abs(m.screw.pitch + 0.1018) < 5e-5"
    ),
    new_markdown_cell("## Motion 4 (figures 4.20-4.21): linear motion with per-axis velocity limits"),
    new_code_cell(
        "m, tw = report_figures(4, ('4.20', '-', '4.21', '-'))\n"
        "v = tw[:, 3:]\n"
        "print(f'peak speed {np.linalg.norm(v, axis=1).max():.4f} m/s (report 0.0447), peak |v_z| {np.abs(v[:, 2]).max():.4f} (limit 0.02)')\n"
        "assert abs(np.abs(v[:, 2]).max() - 0.02) < 1e-12"
    ),
    new_markdown_cell("## Motion 5 (figures 4.22-4.23): pure rotation with per-axis angular velocity limits"),
    new_code_cell(
        "m, tw = report_figures(5, ('-', '4.22', '-', '4.23'))\n"
        "print(f'peak angular velocity {np.linalg.norm(tw[:, :3], axis=1).max():.4f} rad/s (report 0.3)')\n"
        "assert abs(np.linalg.norm(tw[:, :3], axis=1).max() - 0.3) < 1e-12"
    ),
    new_markdown_cell("## The chained sequence (appendix A, figure 5.1): rests of 2 s, start times by eq. 5.6"),
    new_code_cell(
        "seq = pm.MotionSequence([P[f'H{i}'] for i in range(6)], [plan[k][2] for k in range(1, 6)], rest=2.0)\n"
        "t = np.linspace(seq.start_time - 1, seq.end_time + 1, 4001)\n"
        "H = seq.pose(t)\n"
        "fig, ax = plt.subplots(figsize=(10, 3.4))\n"
        "for (r, c), lab in (((0, 3), 'H[1,4] = x [m]'), ((1, 3), 'H[2,4] = y [m]'), ((2, 3), 'H[3,4] = z [m]'), ((0, 0), 'H[1,1] [-]')):\n"
        "    ax.plot(t, H[:, r, c], label=lab)\n"
        "for ts in seq.start_times:\n"
        "    ax.axvline(ts, color='grey', lw=0.6, ls=':')\n"
        "ax.set_xlabel('t [s]'); ax.set_ylabel('element of H(t)'); ax.set_title('fig. 5.1: coupled paths'); ax.legend(fontsize=7); ax.grid(alpha=0.3)\n"
        "fig.tight_layout(); fig.savefig(FIG / 'sequence_fig_5_1.png', dpi=80); plt.close(fig)\n"
        "print('start times', np.round(seq.start_times, 3), 'total', round(seq.duration, 3), 's')"
    ),
]
nb = new_notebook(
    cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}
)
out = Path(__file__).with_name("motion_validation.ipynb")
nbformat.write(nb, out)
print("wrote", out)
