"""The report's bottle-pouring example (section 4.4.1): H0 -> H5 as a task, set-points at 1 kHz.

Prints each motion's kind, duration and peak velocities beside the report's numbers
(section 4.4.2), checks that the sequence passes exactly through H0..H5 and that the
sampled velocity, acceleration and jerk respect each motion's limits, and writes
``bottle_setpoints.csv`` and ``bottle_profiles.png`` to the output folder.

    python examples/grasp_bottle.py [--output DIR] [--rate HZ] [--no-figure]
"""

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion.motion import setpoints
from posemotion.motion.tasks import BOTTLE_POSES

# The report's peak velocities (section 4.4.2): motion 1's angular velocity follows from its
# 0.2 m/s linear limit at |r| = 0.65 m; motions 2-5 reach their stated limits.
REPORT_PEAKS = {
    "screw to side": ("|w|", 0.2 / 0.65),
    "screw to pre-grasp": ("|w|", 0.5),
    "linear approach": ("|v|", 0.05),
    "lift": ("|v_z|", 0.02),
    "pour": ("|w_y|", 0.3),
}


def _peak(name, twist):
    quantity = REPORT_PEAKS[name][0]
    if quantity == "|w|":
        return float(np.linalg.norm(twist[:, :3], axis=1).max())
    if quantity == "|v|":
        return float(np.linalg.norm(twist[:, 3:], axis=1).max())
    if quantity == "|v_z|":
        return float(np.abs(twist[:, 5]).max())
    return float(np.abs(twist[:, 1]).max())  # |w_y|


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", default=None, help="folder for the CSV and PNG (default: a temporary folder)")
    ap.add_argument("--rate", type=float, default=1000.0, help="set-points per second")
    ap.add_argument("--no-figure", action="store_true")
    args = ap.parse_args(argv)
    out = Path(args.output or tempfile.mkdtemp(prefix="bottle-"))
    out.mkdir(parents=True, exist_ok=True)

    task = pm.tasks.bottle_pouring_task()
    seq = task.build()
    pts = setpoints.sample(seq, args.rate)
    times = task.step_times(seq)

    print(f"{'motion':20s} {'kind':8s} {'duration':>9s}  {'peak':>6s} {'here':>7s} {'report':>7s}")
    ok = True
    for step, motion in zip(task.steps, seq.motions):
        t0, t1 = times[step.name]
        sel = (pts.t >= t0) & (pts.t <= t1)
        quantity, report = REPORT_PEAKS[step.name]
        here = _peak(step.name, pts.twist[sel])
        print(f"{step.name:20s} {motion.kind:8s} {motion.duration:8.3f}s  {quantity:>6s} {here:7.4f} {report:7.4f}")
        ok &= abs(here - report) <= 1e-3 * max(1.0, report)
        # every sample of this motion within its limits (a float bounds the norm, 3 values each axis)
        lim = step.limits
        for data, lin, ang in [
            (pts.twist, lim.linear_velocity, lim.angular_velocity),
            (pts.acceleration, lim.linear_acceleration, lim.angular_acceleration),
            (pts.jerk, lim.linear_jerk, lim.angular_jerk),
        ]:
            worst = max(setpoints.peak(data[sel, 3:], lin), setpoints.peak(data[sel, :3], ang))
            if worst > 1 + 1e-9:
                print(f"  {step.name}: a sample exceeds its limit by {100 * (worst - 1):.3g} %")
                ok = False
    ends = [seq.start_time] + [t0 + m.duration for t0, m in zip(seq.start_times, seq.motions)]
    for name, t in zip(["H0", "H1", "H2", "H3", "H4", "H5"], ends):
        dev = float(np.abs(seq.pose(t) - pm.validate_pose(BOTTLE_POSES[name], name)).max())
        print(f"  at {name} (t = {t:6.3f} s): max |H(t) - {name}| = {dev:.1e}")
        ok &= dev <= 1e-9
    for e in task.events(seq):
        print(f"  {e.name} at t = {e.time:.3f} s (after {e.after_step})")
    csv = setpoints.write_csv(out / "bottle_setpoints.csv", pts)
    print(f"wrote {csv} ({len(pts)} set-points, {seq.duration:.2f} s)")
    if not args.no_figure:
        from posemotion.app import plots

        png = plots.plot_setpoint_profiles(
            out / "bottle_profiles.png",
            pts,
            [(s.name, *times[s.name], s.limits) for s in task.steps],
            [(e.name, e.time) for e in task.events(seq)],
            title="report section 4.4.1: H0 -> H5 (bottle pouring)",
        )
        print(f"wrote {png}")
    print("all checks passed" if ok else "CHECKS FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
